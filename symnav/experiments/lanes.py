"""The work around ``symnav reproduce`` on a small machine, each part resumable (docs/experiments.md): training
lanes, evaluating what is shipped while runs train, shipping a recipe's stages and validating them beside the
classical policies, and the summary table of a folder of evaluations.

- :func:`train_lane` (``symnav reproduce BENCHMARK --lane``): one lane of training; each lane takes the next run,
  in the benchmark file's order, that is neither shipped nor claimed by another lane
  (:func:`symnav.experiments.runs.claimed`), trains it with the benchmark's recipe and ships it, until none is
  left. Two lanes train two runs at once on two cores.
- :func:`evaluate_ready` (``symnav reproduce BENCHMARK --ready-only``): the benchmark's evaluations of classical
  policies and shipped runs, one worker while runs train, looking again every few minutes for runs shipped since.
- :func:`ship_stages` and :func:`validate` (``symnav validate``): every stage of the benchmark's seed-0 runs on its
  Table 2 domain shipped as the recipe of the stages so far (``imitation``, then ``imitation-ppo``), and evaluated
  on a validation split beside classical policies, sampling the goals and (``argmax``) taking the most likely.
- :func:`summary_table`: the Markdown table of every ``results.json`` under a folder.
"""

from __future__ import annotations

import json
import os
import shutil
import time
from pathlib import Path

from symnav.errors import SymnavError
from symnav.eval.evaluate import EvalConfig, completed, evaluate
from symnav.experiments.reproduce import claim
from symnav.experiments.runs import (
    Contender,
    claimed,
    eval_config,
    eval_folder,
    evaluations,
    is_shipped,
    reuse_evaluations,
    train_runs,
    training_runs,
)
from symnav.experiments.spec import BenchmarkSpec
from symnav.policy import LEARNED
from symnav.policy.checkpoint import CONFIG, WEIGHTS
from symnav.policy.learned import checkpoint_folder
from symnav.task import task_value

MODES = {"sample": "", "argmax": "-argmax"}  # validation modes and the suffix of their folders


def train_lane(spec: BenchmarkSpec, progress: bool = True) -> list[str]:
    """Train and ship the benchmark's missing runs one after another, each claimed first; the labels trained."""
    trained = []
    for run, scenes in training_runs(spec):
        if is_shipped(spec, run):
            continue
        with claimed(spec, run) as mine:
            if mine and not is_shipped(spec, run):
                train_runs(spec, [(run, scenes)], progress=progress)
                print(f"shipped {run.label} into {run.shipped(spec)}", flush=True)
                trained.append(run.label)
    print(f"no run of {spec.name} is left to train here (the others are shipped or claimed by another lane)")
    return trained


def evaluate_ready(spec: BenchmarkSpec, out: str | Path, workers: int = 1, wait_s: float = 300) -> None:
    """Run every evaluation of the benchmark whose policy is ready (classical, or its run shipped), ``workers``
    at a time while runs are missing and one per core once none is, until all are done; the identical ones of the
    ``reuse`` folders are copied instead (:func:`~symnav.experiments.runs.reuse_evaluations`)."""
    spec.check_folders()
    folder = claim(out, spec)
    waiting = evaluations(spec)
    while waiting:
        reuse_evaluations(spec, folder)
        ready = [(c, test) for c, test in waiting if is_shipped(spec, c)]
        for contender, test in ready:
            training = not all(is_shipped(spec, run) for run, _ in training_runs(spec))
            evaluate(eval_config(spec, contender, test), eval_folder(folder, contender, test),
                     workers=workers if training else os.cpu_count(), progress=False)
            print(f"done {contender.label} on {test}", flush=True)
        waiting = [pair for pair in waiting if pair not in ready]
        if waiting and not ready:
            time.sleep(wait_s)


def stage_recipes(spec: BenchmarkSpec) -> list[str]:
    """The recipe of each stage's export: the algorithms of the stages so far joined by ``-``."""
    names = [stage.algorithm for stage in spec.training.recipe_stages]
    return ["-".join(names[: k + 1]) for k in range(len(names))]


def validation_runs(spec: BenchmarkSpec) -> list[Contender]:
    """The benchmark's seed-0 runs on its Table 2 domain."""
    return [run for run, _ in training_runs(spec) if run.seed == 0 and run.domain == spec.table2.trained_on]


def ship_stages(spec: BenchmarkSpec, val: Path) -> list[Path]:
    """Ship the export of every finished stage of :func:`validation_runs` into the checkpoint layout under its
    stage's recipe; where the weights change, the validation folders of the old ones (``val*/<recipe>*/<policy>``)
    are removed. The folders shipped."""
    shipped = []
    for run in validation_runs(spec):
        for stage, recipe in zip(spec.training.recipe_stages, stage_recipes(spec), strict=True):
            export = run.stage_folder(spec, stage.algorithm) / "policy"
            if not (export / CONFIG).is_file():
                continue
            dest = checkpoint_folder(recipe, run.domain, run.policy, 0, spec.training.checkpoints)
            if (dest / WEIGHTS).is_file() and (dest / WEIGHTS).read_bytes() == (export / WEIGHTS).read_bytes():
                continue
            for suffix in MODES.values():
                for stale in val.parent.glob(f"{val.name}*/{recipe}{suffix}/{run.policy}"):
                    shutil.rmtree(stale)
            partial = dest.with_name(dest.name + ".partial")
            shutil.rmtree(partial, ignore_errors=True)
            shutil.copytree(export, partial)
            shutil.rmtree(dest, ignore_errors=True)
            partial.rename(dest)
            shipped.append(dest)
    return shipped


def validate(scenes: list[str], out: str | Path, policies: list[str], seeds: int = 3, steps: int | None = None,
             spec: BenchmarkSpec | None = None, modes: tuple[str, ...] = ("sample",), workers: int | None = None,
             progress: bool = True) -> dict[Path, dict]:
    """Evaluate ``policies`` (classical ones, or learned ones with their shipped weights) and, with a benchmark
    ``spec``, every network of its seed-0 runs shipped under each stage's recipe (:func:`ship_stages` first) in
    each of ``modes``, on every split of ``scenes``: into ``out/<policy>`` and ``out/<recipe>[-argmax]/<policy>``,
    under ``out/<split>/`` when there are several splits. The results by folder."""
    unknown = [mode for mode in modes if mode not in MODES]
    if unknown:
        raise SymnavError(f"validation mode '{unknown[0]}' is unknown; use sample and/or argmax.")
    out = Path(out)
    if spec is not None:
        ship_stages(spec, out)
    common = {"seeds": seeds, **({} if steps is None else {"steps": steps})}
    jobs: list[tuple[EvalConfig, Path]] = []
    for split in scenes:
        root = out / split if len(scenes) > 1 else out
        jobs += [(EvalConfig(policy=p, scenes=split, **common), root / p) for p in policies]
        for recipe in stage_recipes(spec) if spec is not None else []:
            for run in validation_runs(spec):
                folder = checkpoint_folder(recipe, run.domain, run.policy, 0, spec.training.checkpoints)
                if run.policy not in LEARNED or not (folder / CONFIG).is_file():
                    continue
                for mode in modes:
                    cfg = EvalConfig(policy=run.policy, scenes=split, checkpoint=str(folder),
                                     deterministic=mode == "argmax", **common)
                    jobs.append((cfg, root / f"{recipe}{MODES[mode]}" / run.policy))
    return {folder: evaluate(cfg, folder, workers=workers, progress=progress) for cfg, folder in jobs}


def summary_table(folder: str | Path, against: str | None = None) -> str:
    """A Markdown table of every ``results.json`` under ``folder``: split, policy (its folder under ``folder``),
    the area at T and the coverage ratio as mean +- std over the seeds; with ``against`` a last column says, per
    split, whether each policy's mean exceeds that policy's by more than the sum of both standard deviations.
    Evaluations with failed episodes are left out (named on a line below the table)."""
    folder, rows, skipped = Path(folder), [], []
    for path in sorted(folder.rglob("results.json")):
        res = json.loads(path.read_text())
        cfg, summary = res["config"], res["summary"]
        if not res.get("complete", True):  # an evaluation with failed episodes is never summarised as a result
            skipped.append(f"skipped {path}: {summary['failed']} episodes failed (see failed.jsonl beside it)")
            continue
        ratio = completed(res)["summary"]["coverage"]
        rows.append((cfg["scenes"], str(path.parent.relative_to(folder)), summary["mean"], summary["std"], ratio,
                     len(summary["per_seed_mean"]), len(res["episodes"]),
                     cfg.get("steps", task_value("episode_steps"))))
    base = {split: (mean, std) for split, policy, mean, std, *_ in rows if policy == against}
    steps = rows[0][-1] if rows else task_value("episode_steps")
    lines = [f"| split | policy | area at T={steps} (m2), mean +- std over seeds | coverage ratio (%) | seeds "
             f"| episodes{f' | beats {against} by > sum of stds' if against else ''} |",
             "|---|---|---|---|---|---|" + ("---|" if against else "")]
    for split, policy, mean, std, ratio, seeds, n, _ in rows:
        verdict = ""
        if against and split in base and policy != against:
            margin = mean - base[split][0] - (std + base[split][1])
            verdict = f" | {'yes' if margin > 0 else 'no'} ({margin:+.1f})"
        elif against:
            verdict = " | "
        lines.append(f"| {split} | {policy} | {mean:.1f} +- {std:.1f} | {100 * ratio['mean']:.1f} +- "
                     f"{100 * ratio['std']:.1f} | {seeds} | {n}{verdict} |")
    return "\n".join(lines + skipped)
