"""``symnav bench``: speed figures measured on this machine (docs/design.md, "Performance").

The loop figure is the low-level step rate of the whole agent stack (simulate + map + plan + control) under the
FBE policy with noise on, on one core (torch and numba limited to one thread), as the median of three
1000-step episodes after a warm-up that compiles the numba kernels.

The steady figure is the rate of late steps against early ones in one long episode (docs/reliability.md: planning
must not slow down as the floor gets explored): ``frontier`` on procedural-small/val episode 3 for 3000 steps, steps
1000-3000 against steps 0-1000, in this process's CPU seconds (what the code costs, whatever else the machine runs)
and in wall seconds. The requirement is a ratio of at least 0.7 (docs/planner.md, "Steady speed").

The evaluation figure is one ``s-ans`` episode of ``mp3d/test`` (1000 steps, shipped weights, one core) as
``symnav evaluate`` runs it: its seconds, wall and CPU, and the share of them spent in the policy's decisions.
With ``--batch``, the batched-evaluation figure: the CPU seconds an episode of ``s-ans`` takes over the first 8
episodes of ``mp3d/test`` as ``symnav evaluate`` runs them one by one and as ``symnav evaluate --batch 8`` steps
them together, deciding for all 8 in one forward pass, each way twice in the order alone, together, together,
alone; and their ratio. ``scripts/compare_speed.py REV`` runs these figures for a git revision and this tree in
alternation and prints the ratios (docs/design.md, "Performance").
"""

from __future__ import annotations

import json
import statistics
import time
from collections.abc import Sequence

import numpy as np

from symnav.task import task_value

LOOP_SCENES = ("procedural:small:0", "procedural:small:1", "procedural:small:2")
STEADY_EPISODE = ("procedural-small/val", 3)
STEADY_MIN_RATIO = 0.7
EVAL_EPISODE = ("mp3d/test", 0, "s-ans")


def _one_core() -> None:
    import numba
    import torch

    torch.set_num_threads(1)
    numba.set_num_threads(1)


def bench_loop(steps: int | None = None, scenes: tuple[str, ...] = LOOP_SCENES) -> dict:
    """Steps per second of the full low-level loop over episodes of ``steps`` (default: the task's T), and the
    share of each stage."""
    from symnav.env import AgentConfig, Explorer, run_episode
    from symnav.policy import make_policy
    from symnav.world import episodes, load_scene

    _one_core()
    steps = task_value("episode_steps", steps)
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


def bench_eval(steps: int | None = None, episode: tuple[str, int, str] = EVAL_EPISODE) -> dict:
    """Seconds of one evaluation episode of ``steps`` (default: the task's T), after a short one that loads and
    compiles, wall and CPU, and the share of its wall time outside planning, simulation and mapping: the policy's
    decisions."""
    from symnav.env import AgentConfig, Explorer, run_episode
    from symnav.policy import make_policy
    from symnav.world import episodes, load_scene

    _one_core()
    steps = task_value("episode_steps", steps)
    split, index, name = episode
    spec = episodes(split)[index]
    scene, cfg, policy = load_scene(spec.scene), AgentConfig(), make_policy(name)
    run_episode(Explorer(scene, spec, cfg, 0), policy, np.random.default_rng(0), 50)
    explorer = Explorer(scene, spec, cfg, 0)
    t0, c0 = time.perf_counter(), time.process_time()
    run_episode(explorer, policy, np.random.default_rng(0), steps)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    return {
        "eval_episode": f"{split} #{index}, {name}, {steps} steps",
        "eval_episode_s": wall,
        "eval_episode_cpu_s": cpu,
        "eval_decide_share": 1.0 - sum(explorer.seconds.values()) / wall,
    }


def step_rates(clock: Sequence[float], edges: Sequence[int]) -> list[float]:
    """Steps per second between consecutive step indices ``edges``, from ``clock[t]``: the time after ``t`` steps
    (``clock[0]`` at the start)."""
    return [(b - a) / (clock[b] - clock[a]) for a, b in zip(edges[:-1], edges[1:], strict=True)]


def bench_steady(steps: int = 3000, split_at: int = 1000, policy: str = "frontier",
                 episode: tuple[str, int] = STEADY_EPISODE) -> dict:
    """Steps per second of steps [0, ``split_at``) and [``split_at``, ``steps``) of one episode, and their ratio
    (late over early), in CPU and in wall seconds."""
    from symnav.env import AgentConfig, Explorer, run_episode
    from symnav.policy import make_policy
    from symnav.world import episodes, load_scene

    if not 0 < split_at < steps:
        raise ValueError(f"split_at {split_at} must lie inside the episode's {steps} steps")
    _one_core()
    spec = episodes(episode[0])[episode[1]]
    scene, cfg = load_scene(spec.scene), AgentConfig()
    run_episode(Explorer(scene, spec, cfg, 0), make_policy(policy), np.random.default_rng(0), 50)  # compile
    explorer = Explorer(scene, spec, cfg, 0)
    cpu, wall = [time.process_time()], [time.perf_counter()]

    def tick(_: Explorer) -> None:
        cpu.append(time.process_time())
        wall.append(time.perf_counter())

    run_episode(explorer, make_policy(policy), np.random.default_rng(0), steps, on_step=tick)
    edges = [0, split_at, steps]
    (early, late), (early_wall, late_wall) = step_rates(cpu, edges), step_rates(wall, edges)
    return {
        "steady_episode": f"{episode[0]} #{episode[1]}, {policy}, {steps} steps",
        "steady_steps_per_cpu_s": [early, late],
        "steady_ratio": late / early,
        "steady_steps_per_s": [early_wall, late_wall],
        "steady_ratio_wall": late_wall / early_wall,
        "steady_split": split_at,
    }


def bench_eval_batch(steps: int | None = None, episodes: int = 8,
                     episode: tuple[str, int, str] = EVAL_EPISODE) -> dict:
    """CPU seconds per episode of ``episodes`` evaluation episodes run alone and stepped together (module
    docstring), and alone over together; ``steps`` per episode, by default the task's T."""
    from symnav.config import to_dict
    from symnav.eval.evaluate import EvalConfig, run_group

    _one_core()
    steps = task_value("episode_steps", steps)
    split, _, name = episode
    cfg = to_dict(EvalConfig(policy=name, scenes=split, seeds=1, steps=steps))
    keys = [(0, i) for i in range(episodes)]
    run_group(cfg, [(0, 0)])  # loads and compiles
    seconds: dict[str, list[float]] = {"alone": [], "together": []}
    for way in ("alone", "together", "together", "alone"):
        c0 = time.process_time()
        for group in ([[key] for key in keys] if way == "alone" else [keys]):
            run_group(cfg, group)
        seconds[way].append((time.process_time() - c0) / episodes)
    alone, together = (statistics.median(seconds[w]) for w in ("alone", "together"))
    return {"eval_batch_episodes": f"{split} #0-{episodes - 1}, {name}, {steps} steps", "eval_alone_cpu_s": alone,
            "eval_batched_cpu_s": together, "eval_batch_ratio": alone / together}


def run(nets: bool = False, train: bool = False, steps: int | None = None, batch: bool = False,
        record: bool = False, gain: bool = False) -> dict:
    """All requested figures as one JSON-ready dict; ``steps`` per measured episode, by default the task's T."""
    steps = task_value("episode_steps", steps)
    from symnav.env.bench import bench_agent, bench_recording

    figures = {**bench_loop(steps), **bench_steady(), **bench_eval(steps)}
    figures["agent"] = bench_agent(steps)
    if record:
        figures["recording"] = bench_recording()
    if batch:
        figures.update(bench_eval_batch(steps))
    if gain:
        from symnav.predict.bench import bench_gain

        figures.update(bench_gain(steps=steps))
    if nets:
        from symnav.policy.bench import bench_nets

        figures["nets"] = bench_nets()
    if train:
        from symnav.rl.bench import bench_training

        figures["training"] = {name: bench_training(name) for name in ("ans", "s-ans")}
    return figures


def format_table(figures: dict) -> str:
    lines = [f"loop: {figures['loop_steps_per_s']:.0f} steps/s on one core (median of "
             f"{len(figures['loop_steps_per_s_runs'])} episodes; {figures['loop_steps_per_cpu_s']:.0f} per CPU second)"]
    lines += [f"  {name}: {share:.0%} of the wall time" for name, share in figures["loop_share"].items()]
    if "steady_ratio" in figures:
        (early, late), split = figures["steady_steps_per_cpu_s"], figures["steady_split"]
        verdict = "ok" if figures["steady_ratio"] >= STEADY_MIN_RATIO else f"under the required {STEADY_MIN_RATIO}"
        lines.append(f"steady ({figures['steady_episode']}): {early:.0f} steps per CPU second before step {split}, "
                     f"{late:.0f} after: ratio {figures['steady_ratio']:.2f} ({verdict}; "
                     f"{figures['steady_ratio_wall']:.2f} in wall time)")
    if "eval_episode_s" in figures:
        lines.append(f"evaluation ({figures['eval_episode']}): {figures['eval_episode_s']:.2f} s an episode "
                     f"({figures['eval_episode_cpu_s']:.2f} CPU s), {figures['eval_decide_share']:.0%} of it deciding")
    if "eval_batch_ratio" in figures:
        lines.append(f"batched evaluation ({figures['eval_batch_episodes']}): {figures['eval_alone_cpu_s']:.2f} CPU "
                     f"s an episode alone, {figures['eval_batched_cpu_s']:.2f} stepped together: "
                     f"{figures['eval_batch_ratio']:.2f}x")
    if "gain_episode_ratio" in figures:
        from symnav.predict.bench import format_gain

        lines.append(format_gain(figures))
    if "agent" in figures:
        from symnav.env.bench import format_agent

        lines.append(format_agent(figures["agent"]))
    if "recording" in figures:
        from symnav.env.bench import format_recording

        lines.append(format_recording(figures["recording"]))
    if "nets" in figures:
        from symnav.policy.bench import format_nets

        lines.append(format_nets(figures["nets"]))
    if "training" in figures:
        lines.append("training: " + json.dumps(figures["training"], indent=1))
    return "\n".join(lines)
