"""The benchmark's training runs and evaluations: which runs are shipped, which are missing, training the missing
ones, and running the evaluations.

A *contender* is a policy as a table row: a classical one (``frontier``), a learned network trained on one domain
with one seed (``s-ans@procedural-small#0``), or an explorer with the gain predictor of one architecture trained
with one seed (``frontier-gain[p4-unet#0]``, its predictor from ``<explorers.predictors>/<arch>/seed<k>/``). A
learned one is evaluated with the weights shipped in the checkpoint layout,
``<checkpoints>/<recipe>/<domain>/<policy>/seed<k>/`` (docs/training.md, "Imitation"), whose SHA-256
``symnav reproduce`` checks against the benchmark's ``weights.json``. A missing run trains stage by stage through
:func:`symnav.rl.trainer.train_stage`, each stage's algorithm from the registry (resumable; a finished stage only
re-exports) into ``<train_dir>/<domain>/<policy>/seed<k>/<algorithm>``, and its export is then shipped into the
layout. Evaluation goes through :func:`symnav.eval.evaluate.evaluate` (resumable per episode); an evaluation
that a results folder of ``reuse`` holds with the same identity is copied from there instead.
"""

from __future__ import annotations

import json
import math
import os
import shutil
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

from symnav.errors import SymnavError
from symnav.eval.evaluate import EvalConfig, comparable, eval_identity, evaluate
from symnav.experiments.spec import BenchmarkSpec, OrderingSpec
from symnav.io import sha256_file
from symnav.policy import LEARNED, WEIGHTS_OPTIONS
from symnav.policy.checkpoint import CONFIG, WEIGHTS
from symnav.policy.learned import checkpoint_folder
from symnav.rl.algorithm import LEGACY_ALGORITHM


@dataclass(frozen=True)
class Contender:
    """A row of the tables: ``policy``, and for a learned one its training domain and seed, or for an explorer its
    ``predictor``'s architecture and that predictor's training seed."""

    policy: str
    domain: str | None = None
    seed: int | None = None
    predictor: str | None = None

    @property
    def label(self) -> str:
        if self.predictor is not None:
            return f"{self.policy}[{self.predictor}#{self.seed}]"
        return self.policy if self.domain is None else f"{self.policy}@{self.domain}#{self.seed}"

    @property
    def folder_name(self) -> str:
        """The label as a folder name (``s-ans-procedural-small-seed0``, ``frontier-gain-p4-unet-seed0``)."""
        if self.predictor is not None:
            return f"{self.policy}-{self.predictor}-seed{self.seed}"
        return self.label.replace("#", "-seed").replace("@", "-")

    def options(self, spec: BenchmarkSpec) -> dict:
        """The policy's options: an explorer's names its predictor's folder."""
        if self.predictor is None:
            return {}
        return {WEIGHTS_OPTIONS[self.policy]: str(spec.explorers.folder(self.predictor, self.seed))}

    def shipped(self, spec: BenchmarkSpec) -> Path | None:
        """The folder of the run's shipped weights in the checkpoint layout (None for a classical policy)."""
        if self.domain is None:
            return None
        t = spec.training
        return checkpoint_folder(t.recipe_name, self.domain, self.policy, self.seed, t.checkpoints)

    def run_folder(self, spec: BenchmarkSpec) -> Path:
        """The training folder of the run, ``<train_dir>/<domain>/<policy>/seed<k>``."""
        return Path(spec.training.train_dir) / str(self.domain) / self.policy / f"seed{self.seed}"

    def stage_folder(self, spec: BenchmarkSpec, stage: str) -> Path:
        """The training folder of one stage of the run, named after its algorithm (``imitation``, ``ppo``)."""
        return self.run_folder(spec) / stage

    def checkpoint(self, spec: BenchmarkSpec) -> str | None:
        """The weights-only export the evaluation loads (None for a classical policy)."""
        folder = self.shipped(spec)
        return None if folder is None else str(folder)


def contenders(spec: BenchmarkSpec, policy: str, domain: str, all_seeds: bool = False) -> list[Contender]:
    """``policy`` as table rows: itself if classical, else its first (or every) training seed on ``domain``."""
    if policy not in LEARNED:
        return [Contender(policy)]
    seeds = spec.trained(policy, domain)
    return [Contender(policy, domain, s) for s in (seeds if all_seeds else seeds[:1])]


def explorer_rows(spec: BenchmarkSpec) -> list[tuple[str, list[Contender]]]:
    """The explorer with each predictor architecture of ``explorers.runs``, as rows ``(arch, contenders)``: one
    contender per predictor training seed."""
    e = spec.explorers
    return [(run.arch, [Contender(e.policy, seed=s, predictor=run.arch) for s in run.seeds]) for run in e.runs]


def baseline(spec: BenchmarkSpec) -> Contender:
    """The contender the explorers are judged against (``explorers.baseline``, classical)."""
    return Contender(spec.explorers.baseline)


def evaluations(spec: BenchmarkSpec) -> list[tuple[Contender, str]]:
    """Every (contender, test split) pair the tables and figures need, without repeats, in a stable order."""
    t2, ab, ap = spec.table2, spec.ablation, spec.appendix
    pairs = [(c, test) for p in t2.policies for test in t2.tests for c in contenders(spec, p, t2.trained_on, True)]
    if spec.explorers.runs:
        pairs += [(c, test) for test in t2.tests for c in [baseline(spec)] + [
            c for _, group in explorer_rows(spec) for c in group]]
    pairs += [(c, test) for p in ab.policies for test in t2.tests for c in contenders(spec, p, t2.trained_on)]
    for domain in (ap.trained_on, t2.trained_on):
        pairs += [(c, test) for p in ap.policies for test in ap.tests for c in contenders(spec, p, domain)]
    pairs += [(c, test) for o in spec.orderings for test in o.tests for _, group in ordering_rows(spec, o)
              for c in group]
    return list(dict.fromkeys(pairs))


def ordering_rows(spec: BenchmarkSpec, ordering: OrderingSpec) -> list[tuple[str, list[Contender]]]:
    """The members of ``ordering`` as rows ``(name, contenders)``, every training seed of a learned one."""
    return [(p if domain == spec.table2.trained_on else f"{p}@{domain}", contenders(spec, p, domain, all_seeds=True))
            for p, domain in ordering.members(spec.table2.trained_on)]


def training_runs(spec: BenchmarkSpec) -> list[tuple[Contender, str]]:
    """Every training run of the benchmark file, with its train split."""
    return [(Contender(run.policy, run.domain, s), run.train_scenes) for run in spec.training.runs for s in run.seeds]


def is_shipped(spec: BenchmarkSpec, contender: Contender) -> bool:
    """Whether ``contender`` is ready to evaluate: classical, an explorer (whose predictors ``reproduce`` checks
    first), or its weights are in the checkpoint layout."""
    folder = contender.shipped(spec)
    return folder is None or (folder / CONFIG).is_file()


def export_stages(folder: Path) -> list[dict]:
    """The stages of the policy export in ``folder``, first stage first: each the ``extra`` of a config.json
    (recipe, steps, budget, wall time and the run's settings), the stage it started from being its ``init``."""
    def chain(extra: dict) -> list[dict]:
        init = extra.get("run", {}).get("init")
        return [*(chain(init) if init else []), extra]

    return chain(json.loads((folder / CONFIG).read_text())["extra"])


def _matches(spec: BenchmarkSpec, stages: list[dict]) -> bool:
    """Whether the stages of an export are the benchmark's recipe: its algorithms in order, each finished with its
    budget (rounded up to the run's whole rounds) and its settings (:meth:`Algorithm.recorded_as`)."""
    t = spec.training
    if len(stages) != len(t.recipe_stages):
        return False
    for stage, wanted, algorithm in zip(stages, t.recipe_stages, t.algorithms(), strict=True):
        run = stage["run"]
        rounds = run["envs"] * run.get("ranks", 1) * run["env"]["episode_steps"]
        budget = math.ceil(wanted.steps / rounds) * rounds
        if run.get("algorithm", LEGACY_ALGORITHM) != wanted.algorithm:
            return False
        if not stage["steps"] >= stage["budget_steps"] == budget or not algorithm.recorded_as(run, budget):
            return False
    return True


def shipped_digests(spec: BenchmarkSpec) -> dict[str, str]:
    """The SHA-256 of the weights file of every shipped run, by label. SymnavError for a shipped run of another
    recipe, budget, settings or teacher than the benchmark's, which its tables would mix with the others."""
    t = spec.training
    wanted = " then ".join(f"{stage.steps:,} {stage.algorithm} steps" for stage in t.recipe_stages)
    digests = {}
    for run, _ in training_runs(spec):
        folder = run.shipped(spec)
        if not is_shipped(spec, run):
            continue
        stages = export_stages(folder)
        if not _matches(spec, stages):
            had = " then ".join(f"{stage['steps']:,} {stage['run'].get('algorithm', LEGACY_ALGORITHM)} steps"
                                for stage in stages)
            raise SymnavError(f"shipped run '{folder}' was trained with {had}, or with other settings, where "
                              f"benchmark '{spec.name}' trains {wanted} (recipe {t.recipe_name}, its training "
                              f"section); ship a run of the benchmark's recipe there, or move that folder away to "
                              f"train one.")
        digests[run.label] = sha256_file(folder / WEIGHTS)
    return digests


def _seconds_per_step(spec: BenchmarkSpec) -> dict[tuple[str, str], float]:
    """Measured training seconds per step of every (policy, algorithm) among the shipped exports of any recipe."""
    rates: dict[tuple[str, str], list[float]] = {}
    for config in Path(spec.training.checkpoints).glob(f"*/*/*/seed*/{CONFIG}"):
        policy = json.loads(config.read_text())["policy"]
        for stage in export_stages(config.parent):
            if stage.get("wall_s") and stage.get("steps"):
                key = (policy, stage["run"].get("algorithm", LEGACY_ALGORITHM))
                rates.setdefault(key, []).append(stage["wall_s"] / stage["steps"])
    return {key: sum(v) / len(v) for key, v in rates.items()}


def training_hours(spec: BenchmarkSpec, policy: str) -> float | None:
    """The estimated wall time of one run of ``policy`` with the benchmark's recipe and budget, from the shipped
    runs' wall time per step here (the slowest network's rate for a stage this policy never ran; None if no shipped
    run ran the stage)."""
    rates = _seconds_per_step(spec)
    total = 0.0
    for stage in spec.training.recipe_stages:
        known = [r for (p, a), r in rates.items() if a == stage.algorithm]
        rate = rates.get((policy, stage.algorithm), max(known, default=None))
        if rate is None:
            return None
        total += rate * stage.steps
    return total / 3600


def missing_sentence(spec: BenchmarkSpec, missing: list[Contender]) -> str:
    """The runs whose weights are not shipped, each with its estimated training time, and what to do."""
    def about(hours: float) -> str:
        return f"about {hours * 60:.0f} min" if hours < 1 else f"about {hours:.1f} h"

    hours = {run.label: training_hours(spec, run.policy) for run in missing}
    named = ", ".join(f"{label} ({about(h) if h is not None else 'time unknown'})" for label, h in hours.items())
    known = [h for h in hours.values() if h is not None]
    total = (f"{about(sum(known))} of training here in all (the shipped runs' wall time per step)" if known
             else "no shipped run of the recipe to time them by")
    t = spec.training
    return (f"benchmark '{spec.name}' evaluates {len(missing)} training runs whose weights are not shipped in "
            f"{Path(t.checkpoints) / t.recipe_name}/: {named}, {total}; pass --train-missing to train only those "
            f"(resumable, into {t.train_dir}/), or ship their policy/ exports as <domain>/<policy>/seed<k>/ there")


def train_runs(spec: BenchmarkSpec, runs: list[tuple[Contender, str]], progress: bool = True) -> None:
    """Train (or finish) ``runs`` stage by stage with the benchmark's recipe, each stage from the export of the
    one before (:func:`symnav.rl.trainer.train_stage`), then ship each final export into the checkpoint layout."""
    from symnav.rl.trainer import train_stage

    t = spec.training
    for run, scenes in runs:
        print(f"training {run.label} on {scenes} ({t.recipe_name}) into {run.run_folder(spec)}")
        init = None
        for stage, algorithm in zip(t.recipe_stages, t.algorithms(), strict=True):
            folder = run.stage_folder(spec, stage.algorithm)
            train_stage(algorithm, run.policy, scenes, stage.steps, envs=t.envs, seed=run.seed, out=folder,
                        env=t.env, init=init, progress=progress)
            init = folder / "policy"
        _copy_whole(init, run.shipped(spec))


@contextmanager
def claimed(spec: BenchmarkSpec, run: Contender) -> Iterator[bool]:
    """Claim training run ``run`` for this process while the block runs: True if it was free, False if another
    live process on this machine holds it. The claim is the file ``<run folder>/claim.pid`` made atomically with
    this process's id; a file whose process is gone (a killed lane) is taken over. Lanes that share a machine
    (``scripts/train_missing.py``, one per core) so never train one run twice at once."""
    path = run.run_folder(spec) / "claim.pid"
    path.parent.mkdir(parents=True, exist_ok=True)
    for _ in range(2):
        try:
            fd = os.open(path, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
        except FileExistsError:
            try:
                holder = int(path.read_text() or 0)
                os.kill(holder, 0)
            except (ValueError, ProcessLookupError, FileNotFoundError):
                path.unlink(missing_ok=True)  # its process is gone: take it over
                continue
            except PermissionError:  # alive, another user's
                pass
            yield False
            return
        with os.fdopen(fd, "w") as claim:
            claim.write(str(os.getpid()))
        try:
            yield True
        finally:
            path.unlink(missing_ok=True)
        return
    yield False


def _copy_whole(source: Path, folder: Path) -> None:
    """Copy folder ``source`` (a policy export, an evaluation) to ``folder``, replacing what was there only once
    the copy is whole."""
    partial = folder.with_name(folder.name + ".partial")
    shutil.rmtree(partial, ignore_errors=True)
    shutil.copytree(source, partial)
    shutil.rmtree(folder, ignore_errors=True)
    partial.rename(folder)


def eval_config(spec: BenchmarkSpec, contender: Contender, test: str) -> EvalConfig:
    return EvalConfig(policy=contender.policy, scenes=test, seeds=spec.seeds, steps=spec.steps,
                      checkpoint=contender.checkpoint(spec), options=contender.options(spec), agent=spec.agent)


def eval_folder(out: Path, contender: Contender, test: str | None = None) -> Path:
    """The folder of ``contender``'s evaluation on ``test`` (without ``test``: of all its evaluations)."""
    folder = out / "eval" / contender.folder_name
    return folder if test is None else folder / test.replace(":", "_")


def reuse_evaluations(spec: BenchmarkSpec, out: Path) -> list[tuple[Contender, str, Path]]:
    """Copy into ``out`` every evaluation of a ready contender that ``out`` lacks and a results folder of
    ``reuse`` holds with the identity this benchmark would write (compared as ``evaluate`` compares them,
    :func:`~symnav.eval.evaluate.comparable`: the same episodes, seeds, agent and weights); the first such
    folder's, copied whole before it takes the evaluation's name. Returns ``(contender, test, source)`` of each."""
    copied = []
    for c, test in evaluations(spec):
        folder = eval_folder(out, c, test)
        if folder.exists() or not spec.reuse or not is_shipped(spec, c):
            continue
        wanted = comparable(eval_identity(eval_config(spec, c, test)))
        for results in map(Path, spec.reuse):
            source = eval_folder(results, c, test)
            config = source / "config.json"
            if config.is_file() and comparable(json.loads(config.read_text())) == wanted:
                folder.parent.mkdir(parents=True, exist_ok=True)
                _copy_whole(source, folder)
                copied.append((c, test, results))
                break
    return copied


def evaluate_all(spec: BenchmarkSpec, out: Path, workers: int | None = None, progress: bool = True,
                 ready_only: bool = False) -> dict[tuple[Contender, str], dict]:
    """Run (or finish, or just read) every evaluation, or with ``ready_only`` those of shipped runs and classical
    policies; ``{(contender, test): results}``."""
    return {
        (c, test): evaluate(eval_config(spec, c, test), eval_folder(out, c, test), workers=workers,
                            progress=progress)
        for c, test in evaluations(spec) if not ready_only or is_shipped(spec, c)
    }
