"""The soak run (docs/reliability.md): many episodes across every split and policy, reporting crashes, the
slowest steps and the step rate by step index (is a late step as fast as an early one?).

    python scripts/soak.py --episodes 5000 --out runs/soak            # the full run (about 9 h on one core)
    python scripts/soak.py --episodes 5000 --minutes 10 --out runs/soak   # a slice; the same command goes on
    python scripts/soak.py --episodes 5000 --workers 2 --out runs/soak    # on two cores
    python scripts/soak.py --episodes 5000 --rerun 881 --out runs/soak    # episode 881 again (after a fix), then on

Episode k runs combination k mod their number, in a fixed shuffled order, of the 8 splits (procedural-large/test,
mp3d and s3dis floors included), every registered policy (12: the learned ones with their shipped weights, the
two oracles among them) and T = 1000, 2000 or 3000 steps, on that split's episode (k * 7919) % size, noise on,
scan-matching poses, seed k: any slice of consecutive episodes mixes them all, and 5000 episodes run each of the
288 combinations 17 or 18 times. Each finished episode is one line of OUT/episodes.jsonl (its step rate in
250-step bins, its five slowest steps, or its crash with the traceback; the log and the worker pool are
``symnav evaluate``'s, symnav.eval.jobs), so a killed run loses only the episode in flight and the same command
resumes after the last one done; ``--rerun`` runs finished episodes again first
and replaces their records. OUT/summary.json and the printed summary give the crashes, the ten slowest steps and
the steps/s of each 250-step bin over all episodes, and per policy, and the steady-speed ratio: steps/s of
steps 1000-3000 over steps 0-1000 of the T=3000 episodes (``frontier`` on procedural-small/val, and each policy on
every split).
"""

import argparse
import collections
import itertools
import json
import time
import traceback
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path

import numpy as np
import torch

from symnav.bench import step_rates
from symnav.env import AgentConfig, Explorer, run_episode
from symnav.eval.evaluate import episode_seed
from symnav.eval.jobs import append_record, read_log, rewrite_log, run_jobs
from symnav.io import atomic_write_json, ensure_writable_dir
from symnav.policy import POLICIES, make_policy
from symnav.world import SPLITS, episodes, load_scene

BIN = 250
LENGTHS = (1000, 2000, 3000)
POLICY_NAMES = sorted(POLICIES)


COMBINATIONS = list(itertools.product(SPLITS, POLICY_NAMES, LENGTHS))
ORDER = np.random.default_rng(19).permutation(len(COMBINATIONS))


def job(k: int) -> dict:
    """What episode ``k`` of the soak run is."""
    split, policy, steps = COMBINATIONS[ORDER[k % len(COMBINATIONS)]]
    index = (k * 7919) % len(episodes(split))
    return {"k": k, "split": split, "index": index, "policy": policy, "steps": steps}


def run_job(spec: dict) -> dict:
    """Run one episode; its step rates by bin, its slowest steps, or its crash."""
    episode = episodes(spec["split"])[spec["index"]]
    record = {**spec, "scene": episode.scene}
    clock = [time.perf_counter()]
    try:
        explorer = Explorer(load_scene(episode.scene), episode, AgentConfig(), episode_seed(spec["k"], spec["index"]))
        clock[0] = time.perf_counter()
        run_episode(explorer, make_policy(spec["policy"]), np.random.default_rng([spec["k"], 1]), spec["steps"],
                    on_step=lambda _: clock.append(time.perf_counter()))
    except Exception as err:  # the finding: kept with its traceback, and the run goes on
        return {**record, "crashed": f"{type(err).__name__}: {err}", "traceback": traceback.format_exc(),
                "steps_done": len(clock) - 1}
    seconds = np.diff(clock)
    slowest = np.argsort(seconds)[::-1][:5]
    return {**record, "crashed": "", "steps_done": spec["steps"], "wall_s": round(clock[-1] - clock[0], 3),
            "bin_steps_per_s": [round(r, 1) for r in step_rates(clock, list(range(0, spec["steps"] + 1, BIN)))],
            "slowest_steps": [[int(t), round(float(seconds[t]), 4)] for t in slowest]}


def _one_thread() -> None:
    torch.set_num_threads(1)  # as the evaluation runs episodes: a decision is one small forward pass


def soak_job(spec: dict) -> dict:
    """:func:`run_job` in a worker process, on one torch thread."""
    _one_thread()
    return run_job(spec)


def in_order(ks: Sequence[int], work: Callable[[dict], dict], workers: int, deadline: float) -> Iterator[dict]:
    """``work(job(k))`` for each k of ``ks``, on ``workers`` processes, yielded in the order of ``ks``; no episode
    starts after ``deadline`` (a ``time.perf_counter`` time), so a slice ends with whole episodes (the worker pool
    of ``symnav evaluate``, symnav.eval.jobs)."""
    return run_jobs(work, (job(k) for k in ks), workers, ordered=True, deadline=deadline)


def _bin_totals(records: list[dict]) -> tuple[dict[int, float], dict[int, int]]:
    """The summed seconds and steps of each 250-step bin over ``records``."""
    seconds, steps = collections.defaultdict(float), collections.defaultdict(int)
    for r in records:
        for b, rate in enumerate(r["bin_steps_per_s"]):
            seconds[b] += BIN / rate
            steps[b] += BIN
    return seconds, steps


def late_over_early(records: list[dict], split_at: int = 1000) -> dict:
    """The steady-speed figure over the episodes of ``records`` that ran the longest T: steps/s of steps
    [0, ``split_at``) and [``split_at``, T), and their ratio (late over early)."""
    longest = [r for r in records if r["steps_done"] == LENGTHS[-1]]
    seconds, steps = _bin_totals(longest)
    early = [b for b in seconds if b * BIN < split_at]
    late = [b for b in seconds if b * BIN >= split_at]
    if not early or not late:
        return {"episodes": len(longest)}
    rate = {part: sum(steps[b] for b in bins) / sum(seconds[b] for b in bins)
            for part, bins in (("early", early), ("late", late))}
    return {"episodes": len(longest), f"steps_per_s_0-{split_at}": round(rate["early"], 1),
            f"steps_per_s_{split_at}-{LENGTHS[-1]}": round(rate["late"], 1),
            "ratio": round(rate["late"] / rate["early"], 3)}


def summarise(done: list[dict]) -> dict:
    """Crashes, the slowest steps and the steps/s of each bin of step indices (all episodes, and per policy: the
    bin's steps over the summed seconds of the episodes that reached it), and the late-over-early ratio of steps/s
    (``frontier`` on procedural-small/val, and per policy)."""
    ran = [r for r in done if not r["crashed"]]

    def by_bin(records: list[dict]) -> dict[str, float]:
        seconds, steps = _bin_totals(records)
        return {f"{b * BIN}-{(b + 1) * BIN}": round(steps[b] / seconds[b], 1) for b in sorted(seconds)}

    slowest = sorted(((s, t, r["policy"], r["scene"], r["k"]) for r in ran for t, s in r["slowest_steps"]),
                     reverse=True)[:10]
    return {
        "episodes": len(done),
        "steps": sum(r["steps_done"] for r in done),
        "crashes": len(done) - len(ran),
        "crashed": [{"k": r["k"], "policy": r["policy"], "scene": r["scene"], "error": r["crashed"]}
                    for r in done if r["crashed"]],
        "by_split": dict(collections.Counter(r["split"] for r in done)),
        "slowest_steps": [{"seconds": s, "step": t, "policy": p, "scene": sc, "k": k} for s, t, p, sc, k in slowest],
        "steps_per_s_by_step": by_bin(ran),
        "steps_per_s_by_step_per_policy": {p: by_bin([r for r in ran if r["policy"] == p]) for p in POLICY_NAMES},
        "steady_speed": {
            "frontier on procedural-small/val": late_over_early(
                [r for r in ran if r["policy"] == "frontier" and r["split"] == "procedural-small/val"]),
            "per_policy": {p: late_over_early([r for r in ran if r["policy"] == p]) for p in POLICY_NAMES},
        },
    }


def report(record: dict) -> None:
    """Print one finished episode: its number, policy, scene and length, and its wall time or its crash."""
    print(f"{record['k']}: {record['policy']} on {record['scene']}, T={record['steps']}: "
          f"{record['crashed'] or str(record['wall_s']) + ' s'}", flush=True)


def rerun(done: list[dict], ks: list[int], log_path: Path, workers: int, parser: argparse.ArgumentParser) -> None:
    """Run the finished episodes ``ks`` again (after a fix) and put their new records in their places in ``done``
    and the log, rewritten whole after each one."""
    if outside := [k for k in ks if not 0 <= k < len(done)]:
        parser.error(f"--rerun {outside[0]} is not a finished episode of {log_path}; give numbers from 0 to "
                     f"{len(done) - 1}.")
    for record in in_order(ks, soak_job, workers, float("inf")):
        done[record["k"]] = record
        rewrite_log(log_path, done)
        report(record)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=5000)
    parser.add_argument("--minutes", type=float, default=float("inf"), help="start no episode after this long")
    parser.add_argument("--out", default="runs/soak")
    parser.add_argument("--workers", type=int, default=1, help="episodes run at once, one core each")
    parser.add_argument("--rerun", type=int, nargs="+", default=[], metavar="K",
                        help="finished episodes to run again first, their records replaced (after a fix)")
    args = parser.parse_args()
    if args.workers < 1:
        parser.error(f"--workers {args.workers} is not a number of processes; give 1 or more.")
    _one_thread()
    out = ensure_writable_dir(args.out)
    log_path = out / "episodes.jsonl"
    done = read_log(log_path)
    if args.rerun:
        rerun(done, sorted(set(args.rerun)), log_path, args.workers, parser)
    deadline = time.perf_counter() + 60.0 * args.minutes
    with log_path.open("a") as log:
        for record in in_order(range(len(done), args.episodes), soak_job, args.workers, deadline):
            append_record(log, record)
            done.append(record)
            report(record)
    summary = summarise(done)
    atomic_write_json(out / "summary.json", summary)
    print(json.dumps(summary, indent=1))


if __name__ == "__main__":
    main()
