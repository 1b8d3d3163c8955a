"""Mapper timing on recorded frames, and the reactive driver that records them (docs/design.md, "Performance").

:func:`bench_mapper` drives a noisy simulator with :class:`ReactiveDriver`, records the frames, then replays
them through a :class:`~symnav.mapping.Mapper` in each pose mode and prints the update time, so that the
simulator's cost is not in the figures. The driver needs no map: forward until the view ahead is close or the
last forward move fell short (a collision, inferred from the odometry as ANS does), then a run of turns to one side.
"""

from __future__ import annotations

import functools
from collections.abc import Iterator
from dataclasses import dataclass, field, replace

import numpy as np

from symnav.mapping.global_map import Mapper, MapperConfig
from symnav.mapping.pose import POSE_MODES
from symnav.mapping.state import policy_state
from symnav.sim import Action, SimConfig, Simulator
from symnav.sim.motion import relative
from symnav.timing import call_seconds
from symnav.world.scene import Scene


@dataclass
class ReactiveDriver:
    """Map-free exploration by reflex: go forward; turn away from close obstacles and collisions."""

    rng: np.random.Generator
    clearance_m: float = 0.6
    turns: tuple[int, int] = (3, 13)  # a turn run lasts this many steps (numpy half-open range)
    collision_share: float = 0.7  # a forward move shorter than this share of the step is a collision
    forward_m: float = 0.25
    _turning: int = field(default=0, init=False)  # turns left in the current run
    _direction: Action = field(default=Action.TURN_LEFT, init=False)
    _last: Action = field(default=Action.TURN_LEFT, init=False)

    def act(self, depth: np.ndarray, odometry: np.ndarray) -> Action:
        """The next action from the last frame's depth and odometry."""
        rows, cols = depth.shape
        ahead = depth[rows // 2 - 1 : rows // 2 + 1, 3 * cols // 8 : 5 * cols // 8].min()
        collided = self._last == Action.FORWARD and odometry[0] < self.collision_share * self.forward_m
        if self._turning == 0 and (collided or ahead < self.clearance_m):
            self._turning = int(self.rng.integers(*self.turns))
            self._direction = Action.TURN_LEFT if self.rng.random() < 0.5 else Action.TURN_RIGHT
        if self._turning > 0:
            self._turning -= 1
            self._last = self._direction
        else:
            self._last = Action.FORWARD
        return self._last


Frame = tuple[np.ndarray, np.ndarray, np.ndarray]


def drive(sim: Simulator, start: np.ndarray, steps: int, seed: int) -> Iterator[Frame]:
    """Reset ``sim`` at ``start``; yield ``(depth, odometry, true_delta)`` of the reset, then of ``steps`` steps."""
    driver = ReactiveDriver(np.random.default_rng(seed), forward_m=sim.cfg.forward_m)
    obs = sim.reset(start)
    yield obs.depth, obs.odometry, np.zeros(3)
    for _ in range(steps):
        before = sim.pose.copy()
        obs = sim.step(driver.act(obs.depth, obs.odometry))
        yield obs.depth, obs.odometry, relative(before, sim.pose)


def bench_mapper(n: int = 1000, scene: Scene | None = None, seed: int = 0, repeats: int = 3) -> dict[str, float]:
    """Print and return the mean ``Mapper.update`` time (ms) of each pose mode over ``n`` recorded noisy steps on
    ``scene`` (default: ``procedural:small:0``), and the time of one ``policy_state``; each figure is the best of
    ``repeats`` runs (the least disturbed by other processes)."""
    if scene is None:
        from symnav.world import load_scene

        scene = load_scene("procedural:small:0")
    sim_cfg = SimConfig(noise=True)
    sim = Simulator(scene, sim_cfg, seed)
    frames = list(drive(sim, np.array(scene.sample_start(np.random.default_rng(seed))), n, seed))
    timings: dict[str, float] = {}
    for mode in POSE_MODES:
        mapper = Mapper(replace(MapperConfig(), pose_mode=mode), sim_cfg.camera)

        def replay(mapper: Mapper = mapper) -> None:
            for depth, odometry, true_delta in frames[1:]:
                mapper.update(depth, odometry, true_delta)

        best = np.inf
        for _ in range(repeats + 1):  # the first run compiles
            mapper.reset(frames[0][0])
            best = min(best, *call_seconds([replay]))
        timings[f"update_{mode}"] = best / n * 1e3
    calls = call_seconds([functools.partial(policy_state, mapper.maps, mapper.agent_cell)] * (10 * repeats + 1))
    timings["policy_state"] = min(calls[1:]) * 1e3
    for name, ms in timings.items():
        print(f"{name:>18}: {ms:.3f} ms")
    return timings
