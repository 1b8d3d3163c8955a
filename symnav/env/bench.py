"""``symnav bench``'s robot figures (docs/robot.md, "Speed"): what one :meth:`~symnav.robot.ExplorationAgent.act`
costs on a sensor stream, against a step of the simulator's episode loop less the simulator; and with ``--record``,
the peak memory of a short and a long recorded run.

Per scene, one FBE episode runs twice on the same seed, step by step in turn (so that the load of the machine
weighs on both alike): the episode loop of :func:`symnav.env.run_episode` (decide, then
:meth:`~symnav.env.Explorer.step`, less its time in the simulator: map + decide + plan) and the public API fed
with a second simulator's frames (the time inside ``act``: input checks + map + decide + plan). The two take the
same steps (tests/robot), so their ratio compares the same work; the figures are medians over the scenes.

The recording figure runs ``symnav explore --record`` for 1,000 and for 10,000 steps (1% depth noise, so that
the frames do not compress away), each in a process of its own, and reads each process's peak resident memory
from the kernel (``VmHWM``): a recorder that streams its frames to disk holds the same memory however long the
run (the requirement: the long run within 20% of the short one).
"""

from __future__ import annotations

import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from symnav.env.agent import Explorer
from symnav.policy import make_policy
from symnav.robot.agent import AgentConfig, ExplorationAgent, GoalSchedule
from symnav.sim import Simulator
from symnav.task import task_value
from symnav.world import episodes, load_scene

AGENT_SCENES = ("procedural:small:0", "procedural:small:1", "procedural:small:2")
RECORD_STEPS = (1000, 10000)
RECORD_MAX_GROWTH = 0.2
RECORD_NOISE = "sim.camera.depth_noise_std=0.01"  # noisy frames compress as little as a real camera's
RECORD_POLICY = "fbe"  # named, so that the figure is the recorder's and not whatever the default policy loads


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


def bench_agent(steps: int | None = None, scenes: tuple[str, ...] = AGENT_SCENES) -> dict:
    """Milliseconds per ``act`` and per loop step without the simulator over ``steps`` steps (default: the task's
    T), and their ratio (median over scenes)."""
    steps = task_value("episode_steps", steps)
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


#: runs the command line in a fresh process and prints its own peak resident memory (kB) last: VmHWM belongs to
#: the process's memory after exec, where a child's ru_maxrss would also count the bench's forked pages
PEAK_PROBE = """
import sys
from symnav.cli import main
code = main(sys.argv[1:])
print(next(line for line in open("/proc/self/status") if line.startswith("VmHWM")).split()[1])
sys.exit(code)
"""


def _peak_rss_mib(args: list[str]) -> float:
    """The peak resident memory of ``symnav ARGS`` run in a process of its own, in MiB (Linux)."""
    done = subprocess.run([sys.executable, "-c", PEAK_PROBE, *args], capture_output=True, text=True)
    if done.returncode:
        raise RuntimeError(f"symnav {' '.join(args)} failed: {done.stderr[-2000:]}")
    return int(done.stdout.split()[-1]) / 1024


def bench_recording(steps: tuple[int, ...] = RECORD_STEPS, scene: str = "procedural:small:0") -> dict:
    """Peak memory (MiB) and bag size of ``symnav explore --record`` runs of each step count, and the longest
    run's peak over the shortest's."""
    peaks, sizes = [], []
    with tempfile.TemporaryDirectory() as tmp:
        for n in steps:
            bag = Path(tmp) / f"bag-{n}"
            peaks.append(_peak_rss_mib(["explore", "--scene", scene, "--policy", RECORD_POLICY, "--steps", str(n),
                                        "--out", str(Path(tmp) / f"run-{n}"), "--record", str(bag),
                                        "--set", RECORD_NOISE]))
            sizes.append(sum(f.stat().st_size for f in bag.iterdir()) / 2**20)
    return {"steps": list(steps), "peak_mib": peaks, "bag_mib": sizes, "peak_ratio": peaks[-1] / peaks[0],
            "scene": scene}


def format_recording(figures: dict) -> str:
    runs = ", ".join(f"{n} steps: {p:.0f} MiB ({b:.1f} MiB bag)"
                     for n, p, b in zip(figures["steps"], figures["peak_mib"], figures["bag_mib"], strict=True))
    verdict = "ok" if figures["peak_ratio"] <= 1 + RECORD_MAX_GROWTH else f"over the allowed {RECORD_MAX_GROWTH:.0%}"
    return f"recording peak memory: {runs}; ratio {figures['peak_ratio']:.2f} ({verdict})"
