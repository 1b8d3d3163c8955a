"""Speed of the ``frontier-gain`` explorer (behind ``symnav bench --gain``): the predictor's forward pass on the CPU
at batch 1, the cost of a choice and where it goes, and the explorer's episode time against ``frontier``'s on the
same episodes, as a ratio measured in one run (the order frontier, gain, gain, frontier; medians)."""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable

import torch

from symnav.eval.evaluate import EvalConfig, replay
from symnav.policy import make_policy
from symnav.policy.gain import GainFrontierPolicy
from symnav.policy.predictor import GainUNet
from symnav.task import task_value
from symnav.timing import median_seconds

EPISODES = (("procedural-small/val", 0), ("mp3d/val", 0))  # mp3d/val is skipped when the floors are not fetched
FORWARD_SIDE = 96  # coarse cells of the timed forward pass: a 38.4 m square at 40 cm


def _timed(method: Callable, seconds: list[float]) -> Callable:
    def run(*args, **kwargs):
        t0 = time.process_time()
        try:
            return method(*args, **kwargs)
        finally:
            seconds.append(time.process_time() - t0)

    return run


def bench_gain(predictor: str | None = None, steps: int | None = None, episodes=EPISODES) -> dict:
    """The figures of the module docstring (CPU seconds, one torch thread, as evaluation workers run), on episodes
    of ``steps`` (default: the task's T)."""
    from symnav.world.gibson import data_status

    torch.set_num_threads(1)
    steps = task_value("episode_steps", steps)
    policy = make_policy("frontier-gain", predictor=predictor)
    model: GainUNet = policy.source.model
    x = torch.zeros(1, 2, FORWARD_SIDE, FORWARD_SIDE)

    def forward() -> None:
        with torch.no_grad():
            model(x)

    forward()
    forward_ms = 1000 * median_seconds([forward] * 5)
    fetched = data_status().cached > 0
    chosen = [(split, index) for split, index in episodes if fetched or not split.startswith("mp3d")]
    episode_s: dict[str, list[float]] = {"frontier": [], "frontier-gain": []}
    choose_s: list[float] = []
    predict_s: list[float] = []
    for name in ("frontier", "frontier-gain", "frontier-gain", "frontier"):
        total = 0.0
        for split, index in chosen:
            run_policy = make_policy(name, predictor=predictor) if name == "frontier-gain" else make_policy(name)
            if isinstance(run_policy, GainFrontierPolicy):
                run_policy._choose = _timed(run_policy._choose, choose_s)
                run_policy.source.gain = _timed(run_policy.source.gain, predict_s)
            t0 = time.process_time()
            replay(EvalConfig(policy=name, scenes=split, seeds=1, steps=steps), 0, index, run_policy)
            total += time.process_time() - t0
        episode_s[name].append(total / len(chosen))
    frontier, gain = (statistics.median(episode_s[n]) for n in ("frontier", "frontier-gain"))
    return {
        "gain_episodes": ", ".join(f"{s} #{i}" for s, i in chosen) + f", {steps} steps",
        "gain_forward_ms": forward_ms, "gain_forward_side": FORWARD_SIDE,
        "gain_choose_ms": 1000 * statistics.median(choose_s), "gain_choices": len(choose_s) // 2,
        "gain_predict_share": sum(predict_s) / sum(choose_s),
        "gain_episode_cpu_s": gain, "frontier_episode_cpu_s": frontier, "gain_episode_ratio": gain / frontier,
    }


def format_gain(figures: dict) -> str:
    return (f"frontier-gain ({figures['gain_episodes']}): predictor forward {figures['gain_forward_ms']:.1f} ms at "
            f"batch 1 ({figures['gain_forward_side']}^2 coarse cells); a choice {figures['gain_choose_ms']:.1f} ms "
            f"({figures['gain_predict_share']:.0%} predicting, {figures['gain_choices']} choices); an episode "
            f"{figures['gain_episode_cpu_s']:.2f} CPU s against frontier's {figures['frontier_episode_cpu_s']:.2f}: "
            f"{figures['gain_episode_ratio']:.2f}x")
