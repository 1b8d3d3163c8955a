"""Speed of this tree against a git revision: ``python scripts/compare_speed.py REV [--pairs 5] [--train] [--eval]``.

Checks REV out into a temporary git worktree and runs the benchmark of ``symnav bench`` (symnav/bench.py) on the
old code and on this tree in turn, ``--pairs`` times, each run a fresh process on one core (torch and numba one
thread, the process pinned to one CPU), the order swapped every pair so that a change of the machine's load weighs
on both alike. Both sides run this tree's harness (symnav/bench.py, symnav/rl/bench.py loaded from their files)
over their own library code, so that only the library differs. Prints, per figure, the median over the pairs of the
ratio new / old and the medians of the absolute figures (this machine's); ``--json FILE`` also writes them.

Figures: the loop (FBE, noise on, scan matching; steps per wall and per CPU second), with ``--eval`` one S-ANS
evaluation episode (episodes per wall and CPU second), with ``--train`` PPO training (``ans`` and ``s-ans``
environment steps per second). The ratios of per-second figures above 1 mean the new code is faster.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

# Runs in a fresh process with the library of argv[1] first on sys.path: this tree's harness over that library.
CHILD = r"""
import importlib.util, json, os, sys
tree, harness, what = sys.argv[1], sys.argv[2], sys.argv[3].split(",")
sys.path.insert(0, tree)
os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})

def load(name, path):
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module

bench = load("harness_bench", os.path.join(harness, "symnav", "bench.py"))
out = {}
if "loop" in what:
    loop = bench.bench_loop()
    out["loop_steps_per_s"], out["loop_steps_per_cpu_s"] = loop["loop_steps_per_s"], loop["loop_steps_per_cpu_s"]
if "eval" in what:
    episode = bench.bench_eval()
    out["eval_episodes_per_s"] = 1.0 / episode["eval_episode_s"]
    out["eval_episodes_per_cpu_s"] = 1.0 / episode["eval_episode_cpu_s"]
if "train" in what:
    train = load("harness_train", os.path.join(harness, "symnav", "rl", "bench.py"))
    bench._one_core()
    for name in ("ans", "s-ans"):
        out[f"train_{name}_steps_per_s"] = train.bench_training(name)["steps_per_s"]
print("FIGURES " + json.dumps(out))
"""


def pair_order(pairs: int) -> list[tuple[str, str]]:
    """The run order of each pair: old first in even pairs, new first in odd ones."""
    return [("old", "new") if k % 2 == 0 else ("new", "old") for k in range(pairs)]


def summarise(runs: list[dict[str, dict[str, float]]]) -> dict[str, dict]:
    """Per figure: the median of the per-pair ratios new / old, those ratios and the median old and new figures;
    ``runs`` holds one {"old": figures, "new": figures} per pair."""
    out = {}
    for name in runs[0]["old"]:
        ratios = [run["new"][name] / run["old"][name] for run in runs]
        out[name] = {
            "ratio": statistics.median(ratios),
            "ratios": ratios,
            "old": statistics.median(run["old"][name] for run in runs),
            "new": statistics.median(run["new"][name] for run in runs),
        }
    return out


def run_side(tree: Path, what: str) -> dict[str, float]:
    """The figures of one fresh process over the library in ``tree``."""
    env = {**os.environ, "PYTHONPATH": str(tree)}
    done = subprocess.run([sys.executable, "-c", CHILD, str(tree), str(ROOT), what], env=env, cwd=tree,
                          capture_output=True, text=True, check=False)
    lines = [line for line in done.stdout.splitlines() if line.startswith("FIGURES ")]
    if done.returncode != 0 or not lines:
        sys.exit(f"benchmark of {tree} failed:\n{done.stderr[-3000:]}")
    return json.loads(lines[-1].removeprefix("FIGURES "))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("rev", help="the git revision to compare against, e.g. main or a commit")
    parser.add_argument("--pairs", type=int, default=5, help="old/new pairs of runs (default 5)")
    parser.add_argument("--train", action="store_true", help="also time PPO training (ans, s-ans; minutes a run)")
    parser.add_argument("--eval", action="store_true", help="also time one S-ANS evaluation episode")
    parser.add_argument("--no-loop", action="store_true", help="leave the loop figure out")
    parser.add_argument("--json", metavar="FILE", help="also write the summary as JSON")
    args = parser.parse_args(argv)
    what = ",".join(name for name, on in (("loop", not args.no_loop), ("eval", args.eval), ("train", args.train))
                    if on)
    if not what or args.pairs < 1:
        parser.error("nothing to measure: give at least one pair and one figure")
    with tempfile.TemporaryDirectory(prefix="symnav-compare-") as tmp:
        old = Path(tmp) / "old"
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", "--quiet", str(old), args.rev],
                       check=True)
        try:
            trees = {"old": old, "new": ROOT}
            runs = []
            for k, order in enumerate(pair_order(args.pairs)):
                runs.append({side: run_side(trees[side], what) for side in order})
                print(f"pair {k + 1}/{args.pairs}: " + ", ".join(
                    f"{name} {runs[-1]['new'][name] / runs[-1]['old'][name]:.3f}" for name in runs[-1]["new"]),
                    flush=True)
        finally:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(old)], check=False)
    summary = summarise(runs)
    print(f"new ({ROOT.name}) / old ({args.rev}), median of {args.pairs} alternating pairs, one core each:")
    for name, row in summary.items():
        print(f"  {name}: ratio {row['ratio']:.3f} (old {row['old']:.4g}, new {row['new']:.4g}; pairs "
              + " ".join(f"{r:.3f}" for r in row["ratios"]) + ")")
    if args.json:
        Path(args.json).write_text(json.dumps({"rev": args.rev, "pairs": args.pairs, "figures": summary}, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
