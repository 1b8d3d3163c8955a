"""Navigator timing on a 961 x 961 map as the agent stack sees it (docs/design.md, "Performance": the planner must
not re-solve the whole map every step).

:func:`bench_planner` drives the noise-free simulator and the oracle-pose mapper through a procedural
building with a new goal at every decision of the task (:mod:`symnav.task`: every 25 steps), a random cell of
the agent's local 240 x 240 window (as the ``random`` policy picks one of its 16 x 16 goal-grid cells), and times
:meth:`Navigator.act` alone: the mean over all steps is the cost amortised over re-planning, reported with the
means of the steps that re-planned and of the others.
"""

from __future__ import annotations

import time

import numpy as np

from symnav.mapping.global_map import Mapper, MapperConfig
from symnav.mapping.state import window_origin
from symnav.planning.config import PlannerConfig
from symnav.planning.navigator import Navigator
from symnav.sim import SimConfig, Simulator
from symnav.sim.motion import relative
from symnav.task import task_value
from symnav.world.scene import Scene


def bench_planner(n: int = 1000, scene: Scene | None = None, seed: int = 0) -> dict[str, float]:
    """Print and return the ``Navigator.act`` time (ms) over ``n`` steps on ``scene`` (default:
    ``procedural:small:0``): per step, per re-planning step, per other step, and the share that re-planned."""
    if scene is None:
        from symnav.world.procedural import generate_scene

        scene = generate_scene("small", 0)
    rng = np.random.default_rng(seed)
    sim_cfg, map_cfg = SimConfig(noise=False), MapperConfig(pose_mode="oracle")
    sim, mapper = Simulator(scene, sim_cfg, seed), Mapper(map_cfg, sim_cfg.camera)
    navigator = Navigator(PlannerConfig(res=map_cfg.res))
    for timed in (False, True):  # the first pass compiles the numba kernels
        obs = sim.reset(np.array(scene.sample_start(rng)))
        mapper.reset(obs.depth)
        navigator.reset()
        seconds, replans, goal = [], [], (0, 0)
        period, window = task_value("decision_period"), task_value("window")
        for step in range(n if timed else 50):
            if step % period == 0:
                i, j = np.array(window_origin(mapper.agent_cell)) + rng.integers(window, size=2)
                goal = (int(i), int(j))
            begin = time.perf_counter()
            action, status = navigator.act(mapper.maps[0], mapper.pose, goal, obs.odometry)
            seconds.append(time.perf_counter() - begin)
            replans.append(status.replanned)
            before = sim.pose.copy()
            obs = sim.step(action)
            mapper.update(obs.depth, obs.odometry, relative(before, sim.pose))
    ms, replanned = np.array(seconds) * 1e3, np.array(replans)
    result = {
        "act_ms": float(ms.mean()),
        "replan_ms": float(ms[replanned].mean()) if replanned.any() else 0.0,
        "follow_ms": float(ms[~replanned].mean()) if (~replanned).any() else 0.0,
        "replan_share": float(replanned.mean()),
    }
    print(
        f"Navigator.act on a {map_cfg.map_size} map, {n} steps: {result['act_ms']:.3f} ms per step; "
        f"{100 * result['replan_share']:.1f}% of steps re-plan at {result['replan_ms']:.2f} ms, "
        f"the others take {result['follow_ms']:.3f} ms"
    )
    return result
