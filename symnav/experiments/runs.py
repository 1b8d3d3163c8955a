"""The benchmark's training runs and evaluations: which exist, which are missing, and running the missing ones.

A *contender* is a policy as a table row: a classical one (``frontier``) or a learned network trained on one domain
with one seed (``s-ans@procedural-small#0``). Training goes through :func:`symnav.rl.trainer.train` (resumable; a
finished run is skipped), evaluation through :func:`symnav.eval.evaluate.evaluate` (resumable per episode).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

from symnav.eval.evaluate import EvalConfig, evaluate
from symnav.experiments.spec import BenchmarkSpec
from symnav.policy import LEARNED


@dataclass(frozen=True)
class Contender:
    """A row of the tables: ``policy``, and for a learned one its training domain and seed."""

    policy: str
    domain: str | None = None
    seed: int | None = None

    @property
    def label(self) -> str:
        return self.policy if self.domain is None else f"{self.policy}@{self.domain}#{self.seed}"

    def folder(self, spec: BenchmarkSpec) -> Path | None:
        """The training run's folder (None for a classical policy)."""
        if self.domain is None:
            return None
        return Path(spec.training.train_dir) / self.domain / f"{self.policy}-seed{self.seed}"

    def checkpoint(self, spec: BenchmarkSpec) -> str | None:
        """The weights-only export the evaluation loads (None for a classical policy)."""
        folder = self.folder(spec)
        return None if folder is None else str(folder / "policy")


def contenders(spec: BenchmarkSpec, policy: str, domain: str, all_seeds: bool = False) -> list[Contender]:
    """``policy`` as table rows: itself if classical, else its first (or every) training seed on ``domain``."""
    if policy not in LEARNED:
        return [Contender(policy)]
    seeds = spec.trained(policy, domain)
    return [Contender(policy, domain, s) for s in (seeds if all_seeds else seeds[:1])]


def evaluations(spec: BenchmarkSpec) -> list[tuple[Contender, str]]:
    """Every (contender, test split) pair the tables and figures need, without repeats, in a stable order."""
    t2, ab, ap = spec.table2, spec.ablation, spec.appendix
    pairs = [(c, test) for p in t2.policies for test in t2.tests for c in contenders(spec, p, t2.trained_on, True)]
    pairs += [(c, test) for p in ab.policies for test in t2.tests for c in contenders(spec, p, t2.trained_on)]
    for domain in (ap.trained_on, t2.trained_on):
        pairs += [(c, test) for p in ap.policies for test in ap.tests for c in contenders(spec, p, domain)]
    return list(dict.fromkeys(pairs))


def training_runs(spec: BenchmarkSpec) -> list[tuple[Contender, str]]:
    """Every training run of the benchmark file, with its train split."""
    return [(Contender(run.policy, run.domain, s), run.train_scenes) for run in spec.training.runs for s in run.seeds]


def trained_steps(spec: BenchmarkSpec, run: Contender) -> int:
    """Low-level steps of the run's finished export (0 if it has none yet)."""
    config = run.folder(spec) / "policy" / "config.json"
    if not config.is_file():
        return 0
    return int(json.loads(config.read_text()).get("extra", {}).get("steps", 0))


def is_trained(spec: BenchmarkSpec, contender: Contender) -> bool:
    """Whether ``contender`` is ready to evaluate: classical, or its export holds the whole training budget."""
    return contender.domain is None or trained_steps(spec, contender) >= spec.training.steps


def train_missing(spec: BenchmarkSpec, progress: bool = True) -> None:
    """Train (or finish) every run whose export holds fewer than the budget's steps."""
    from symnav.rl.trainer import train

    t = spec.training
    for run, scenes in training_runs(spec):
        if is_trained(spec, run):
            continue
        print(f"training {run.label} on {scenes} for {t.steps} steps into {run.folder(spec)}")
        train(run.policy, scenes, t.steps, envs=t.envs, seed=run.seed, out=run.folder(spec), ppo=t.ppo, env=t.env,
              progress=progress)


def eval_config(spec: BenchmarkSpec, contender: Contender, test: str) -> EvalConfig:
    return EvalConfig(policy=contender.policy, scenes=test, seeds=spec.seeds, steps=spec.steps,
                      checkpoint=contender.checkpoint(spec), agent=spec.agent)


def eval_folder(out: Path, contender: Contender, test: str | None = None) -> Path:
    """The folder of ``contender``'s evaluation on ``test`` (without ``test``: of all its evaluations)."""
    folder = out / "eval" / contender.label.replace("#", "-seed").replace("@", "-")
    return folder if test is None else folder / test.replace(":", "_")


def evaluate_all(spec: BenchmarkSpec, out: Path, workers: int | None = None,
                 progress: bool = True) -> dict[tuple[Contender, str], dict]:
    """Run (or finish, or just read) every evaluation; ``{(contender, test): results}``."""
    return {
        (c, test): evaluate(eval_config(spec, c, test), eval_folder(out, c, test), workers=workers,
                            progress=progress)
        for c, test in evaluations(spec)
    }
