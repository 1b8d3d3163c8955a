"""Speed of the simulator stage (docs/design.md, "Performance"): steps per second of :meth:`Simulator.step`
(motion, noise, collision, 128 x 128 render, seen update) on one core, measured, never asserted."""

from __future__ import annotations

import time

import numpy as np

from symnav.sim.actions import Action
from symnav.sim.simulator import SimConfig, Simulator
from symnav.world.scene import Scene


def cluttered_room(seed: int = 0, size_m: tuple[float, float] = (8.0, 10.0), blocks: int = 25) -> Scene:
    """A walled room of ``size_m`` (height, width) metres with ``blocks`` random furniture blocks (0.1-0.6 m)."""
    rng = np.random.default_rng(seed)
    h, w = (round(s / 0.05) for s in size_m)
    obstacle = np.zeros((h, w), dtype=bool)
    obstacle[[0, -1], :] = obstacle[:, [0, -1]] = True
    for _ in range(blocks):
        bh, bw = rng.integers(2, 13, size=2)
        i, j = rng.integers(1, h - bh), rng.integers(1, w - bw)
        obstacle[i : i + bh, j : j + bw] = True
    return Scene(f"cluttered-room-{seed}", "benchmark", obstacle)


def bench_sim(n_steps: int = 2000, cfg: SimConfig | None = None, scene: Scene | None = None, seed: int = 0):
    """Run ``n_steps`` steps of a bump-and-turn walk (forward until a collision, then a few turns) and print and
    return the figures: steps per second, microseconds per step, first-call time (reset and one step: the numba
    cache load, or the compile on a cold cache)."""
    scene = scene or cluttered_room(seed)
    rng = np.random.default_rng(seed)
    sim = Simulator(scene, cfg or SimConfig(), seed)
    start = time.perf_counter()
    sim.reset(np.array(scene.sample_start(rng)))
    sim.step(Action.TURN_LEFT)
    first_call_s = time.perf_counter() - start
    turns, turn_action = 0, Action.TURN_LEFT
    start = time.perf_counter()
    for _ in range(n_steps):
        if turns > 0:
            obs = sim.step(turn_action)
            turns -= 1
        else:
            obs = sim.step(Action.FORWARD)
            if obs.collided:
                turns, turn_action = int(rng.integers(3, 18)), Action(int(rng.integers(1, 3)))
    elapsed = time.perf_counter() - start
    result = {
        "steps": n_steps,
        "steps_per_s": n_steps / elapsed,
        "us_per_step": 1e6 * elapsed / n_steps,
        "first_call_s": first_call_s,
        "area_seen_m2": sim.area_seen_m2(),
    }
    print(
        f"sim: {result['steps_per_s']:.0f} steps/s ({result['us_per_step']:.0f} us/step, {n_steps} steps, "
        f"first call {first_call_s:.2f} s, seen {result['area_seen_m2']:.1f} m2 in '{scene.name}')"
    )
    return result
