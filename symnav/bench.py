"""``symnav bench``: speed figures measured on this machine (docs/design.md, "Performance").

The loop figure is the low-level step rate of the whole agent stack (simulate + map + plan + control) under the
FBE policy with noise on, on one core (torch and numba limited to one thread), as the median of three
1000-step episodes after a warm-up that compiles the numba kernels.
"""

from __future__ import annotations

import json
import statistics
import time

import numpy as np

LOOP_SCENES = ("procedural:small:0", "procedural:small:1", "procedural:small:2")


def _one_core() -> None:
    import numba
    import torch

    torch.set_num_threads(1)
    numba.set_num_threads(1)


def bench_loop(steps: int = 1000, scenes: tuple[str, ...] = LOOP_SCENES) -> dict:
    """Steps per second of the full low-level loop, and the share of each stage."""
    from symnav.env import AgentConfig, Explorer, run_episode
    from symnav.policy import make_policy
    from symnav.world import episodes, load_scene

    _one_core()
    cfg = AgentConfig()
    warm = episodes(scenes[0])[0]
    run_episode(Explorer(load_scene(warm.scene), warm, cfg, 0), make_policy("fbe"), np.random.default_rng(0), 50)
    rates, cpu_rates, shares = [], [], []
    for k, spec in enumerate(scenes):
        episode = episodes(spec)[0]
        explorer = Explorer(load_scene(episode.scene), episode, cfg, k)
        t0, c0 = time.perf_counter(), time.process_time()
        run_episode(explorer, make_policy("fbe"), np.random.default_rng(k), steps)
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        rates.append(steps / wall)
        cpu_rates.append(steps / cpu)
        shares.append({name: s / wall for name, s in explorer.seconds.items()})
    return {
        "loop_steps_per_s": statistics.median(rates),
        "loop_steps_per_s_runs": rates,
        # steps per second of this process's own CPU time: what one idle core gives, less sensitive to other load
        "loop_steps_per_cpu_s": statistics.median(cpu_rates),
        "loop_share": {name: statistics.median(s[name] for s in shares) for name in shares[0]},
        "loop_scenes": list(scenes),
    }


def run(nets: bool = False, train: bool = False, steps: int = 1000) -> dict:
    """All requested figures as one JSON-ready dict."""
    from symnav.robot.bench import bench_agent

    figures = bench_loop(steps)
    figures["agent"] = bench_agent(steps)
    if nets:
        from symnav.policy.bench import bench_nets

        figures["nets"] = bench_nets()
    if train:
        from symnav.rl.bench import benchmark_training

        figures["training"] = {name: benchmark_training(name) for name in ("ans", "s-ans")}
    return figures


def format_table(figures: dict) -> str:
    lines = [f"loop: {figures['loop_steps_per_s']:.0f} steps/s on one core (median of "
             f"{len(figures['loop_steps_per_s_runs'])} episodes; {figures['loop_steps_per_cpu_s']:.0f} per CPU second)"]
    lines += [f"  {name}: {share:.0%} of the wall time" for name, share in figures["loop_share"].items()]
    if "agent" in figures:
        from symnav.robot.bench import format_agent

        lines.append(format_agent(figures["agent"]))
    if "nets" in figures:
        from symnav.policy.bench import format_nets

        lines.append(format_nets(figures["nets"]))
    if "training" in figures:
        lines.append("training: " + json.dumps(figures["training"], indent=1))
    return "\n".join(lines)
