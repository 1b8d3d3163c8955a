"""``symnav bench``'s agent figure: what one :meth:`~symnav.robot.ExplorationAgent.act` costs on a sensor stream,
against a step of the simulator's episode loop less the simulator (docs/robot.md, "Speed").

Per scene, one FBE episode runs twice on the same seed, step by step in turn (so that the load of the machine
weighs on both alike): the episode loop of :func:`symnav.env.run_episode` (decide, then
:meth:`~symnav.env.Explorer.step`, less its time in the simulator: map + decide + plan) and the public API fed
with a second simulator's frames (the time inside ``act``: input checks + map + decide + plan). The two take the
same steps (tests/robot), so their ratio compares the same work; the figures are medians over the scenes.
"""

from __future__ import annotations

import statistics
import time

import numpy as np

from symnav.env.agent import Explorer
from symnav.policy import make_policy
from symnav.robot.agent import AgentConfig, ExplorationAgent, GoalSchedule
from symnav.sim import Simulator
from symnav.world import episodes, load_scene

AGENT_SCENES = ("procedural:small:0", "procedural:small:1", "procedural:small:2")


def _side_by_side(spec: str, seed: int, steps: int) -> tuple[float, float]:
    """Seconds per step of the episode loop without the simulator, and inside ``act``, on one episode."""
    cfg = AgentConfig()
    episode = episodes(spec)[0]
    scene = load_scene(episode.scene)
    explorer = Explorer(scene, episode, cfg, seed)
    explorer.reset()
    schedule = GoalSchedule(make_policy("fbe"), np.random.default_rng(seed))
    agent = ExplorationAgent.from_config(cfg, make_policy("fbe"), seed=seed)
    sim = Simulator(scene, cfg.sim, seed)
    obs = sim.reset(np.asarray(episode.start, dtype=np.float64))
    agent.reset()
    loop = act = 0.0
    for _ in range(steps):
        t0, simulated = time.perf_counter(), explorer.seconds["simulate"]
        explorer.step(schedule.next_goal(explorer.context(), explorer.status))
        t1 = time.perf_counter()
        action = agent.act(obs.depth, obs.odometry).action
        act += time.perf_counter() - t1
        loop += t1 - t0 - (explorer.seconds["simulate"] - simulated)
        obs = sim.step(action)
    return loop / steps, act / steps


def bench_agent(steps: int = 1000, scenes: tuple[str, ...] = AGENT_SCENES) -> dict:
    """Milliseconds per ``act`` and per loop step without the simulator, and their ratio (median over scenes)."""
    _side_by_side(scenes[0], 0, 30)  # compiles what is not compiled yet
    loop_ms, act_ms, ratios = [], [], []
    for k, spec in enumerate(scenes):
        loop, act = _side_by_side(spec, k, steps)
        loop_ms.append(1e3 * loop)
        act_ms.append(1e3 * act)
        ratios.append(act / loop)
    return {
        "act_ms": statistics.median(act_ms),
        "loop_without_sim_ms": statistics.median(loop_ms),
        "act_over_loop": statistics.median(ratios),
        "act_over_loop_runs": ratios,
        "scenes": list(scenes),
    }


def format_agent(figures: dict) -> str:
    return (f"agent.act: {figures['act_ms']:.2f} ms a step against {figures['loop_without_sim_ms']:.2f} ms for the "
            f"episode loop without the simulator (ratio {figures['act_over_loop']:.2f}, median of "
            f"{len(figures['act_over_loop_runs'])} episodes)")
