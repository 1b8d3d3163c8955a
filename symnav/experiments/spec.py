"""The benchmark file of ``symnav reproduce`` (``benchmarks/paper.yaml``): what to train, evaluate and analyse.

Every section is a typed dataclass filled by :func:`symnav.config.load_config`, so a misspelt key or a value of the
wrong type is one clear error before anything runs. Trained policies are named ``POLICY@DOMAIN#SEED`` in tables
(``s-ans@procedural-small#0``). The training section names the recipe and its one budget; a run's weights are read
from the checkpoint layout, ``<checkpoints>/<recipe>/<domain>/<policy>/seed<k>/`` (docs/training.md, "Imitation"),
where shipped runs are; a missing run trains in ``<train_dir>/<domain>/<policy>/seed<k>/<stage>`` (the folders
``scripts/train_imitation_ppo.sh`` writes) and is then shipped there (:mod:`symnav.experiments.runs`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import get_args

from symnav.config import load_config, to_dict
from symnav.env import AgentConfig, EnvConfig
from symnav.errors import SymnavError
from symnav.policy import LEARNED, POLICIES, PRIVILEGED, WEIGHTS_OPTIONS
from symnav.policy.predictor import CONFIG as PREDICTOR_CONFIG
from symnav.policy.predictor import Arch
from symnav.policy.teachers import TEACHERS
from symnav.rl.algorithm import ALGORITHMS, Algorithm, make_algorithm
from symnav.rl.imitation import ImitationConfig
from symnav.rl.ppo import PPOConfig
from symnav.task import task_field
from symnav.world.specs import SPLITS


@dataclass(frozen=True)
class TrainingRun:
    """One learned policy trained on ``domain`` with every seed of ``seeds``, on the split ``scenes`` (empty: the
    domain's train split, ``<domain>/train``)."""

    policy: str
    domain: str = "procedural-small"
    seeds: tuple[int, ...] = (0,)
    scenes: str = ""

    @property
    def train_scenes(self) -> str:
        return self.scenes or f"{self.domain}/train"


# How a report names a recipe (the checkpoint layout's name for it); another recipe is named by its own name.
RECIPE_TITLES = {"ppo": "PPO only", "imitation-ppo": "imitation + PPO"}

# The flat form of a training section: each algorithm of ``recipe`` (its name split at ``-``) reads its budget and
# settings from these keys of the section (the benchmark files' ``recipe: imitation-ppo`` form).
FLAT_KEYS = {"ppo": ("steps", "ppo", ()), "imitation": ("imitation_steps", "imitation", ("teacher",))}


@dataclass(frozen=True)
class StageSpec:
    """One stage of a recipe: ``algorithm`` (a name of :data:`symnav.rl.algorithm.ALGORITHMS`) for ``steps``
    environment steps with ``settings`` (its config's fields; imitation's also ``teacher``), starting from the
    export of the stage before it."""

    algorithm: str
    steps: int
    settings: dict = field(default_factory=dict)


@dataclass(frozen=True)
class TrainingSpec:
    """The recipe and the budgets of every run, and where runs train and where their weights are shipped.

    The recipe is a list of stages (:class:`StageSpec`): given as ``stages``, or in the flat form by its name,
    ``recipe``, whose algorithms read their budgets and settings from the keys of :data:`FLAT_KEYS`: ``ppo``, PPO
    for ``steps`` with ``ppo``; ``imitation-ppo``, DAgger on ``teacher``'s labels for ``imitation_steps`` with
    ``imitation``, then PPO from its export for ``steps`` with ``ppo`` (the fine-tuning settings). With ``stages``
    the recipe's name is its algorithms' names joined by ``-``."""

    recipe: str = "ppo"
    steps: int = 500_000  # PPO steps
    imitation_steps: int = 0
    teacher: str = "oracle"
    envs: int = 4
    train_dir: str = "runs/train"
    checkpoints: str = "checkpoints"
    runs: tuple[TrainingRun, ...] = ()
    ppo: PPOConfig = field(default_factory=PPOConfig)
    imitation: ImitationConfig = field(default_factory=ImitationConfig)
    env: EnvConfig = field(default_factory=EnvConfig)  # its ``scenes`` is each run's train split
    stages: tuple[StageSpec, ...] = ()

    @property
    def recipe_stages(self) -> tuple[StageSpec, ...]:
        """The recipe's stages in order, each a sub-folder (its algorithm's name) of a run's training folder."""
        if self.stages:
            return self.stages
        stages = []
        for algorithm in self.recipe.split("-"):
            budget, section, extra = FLAT_KEYS.get(algorithm, ("steps", None, ()))
            settings = {} if section is None else to_dict(getattr(self, section))
            stages.append(StageSpec(algorithm, getattr(self, budget),
                                    {**settings, **{key: getattr(self, key) for key in extra}}))
        return tuple(stages)

    @property
    def recipe_name(self) -> str:
        """The recipe's name: the checkpoint layout's folder, ``<checkpoints>/<recipe>/...``."""
        return "-".join(stage.algorithm for stage in self.stages) if self.stages else self.recipe

    def algorithms(self) -> list[Algorithm]:
        """The stages' algorithms with their settings (SymnavError for an unknown one or a bad setting)."""
        return [make_algorithm(stage.algorithm, stage.settings) for stage in self.recipe_stages]

    def check(self, benchmark: str) -> None:
        """SymnavError for a recipe that does not exist or a budget or teacher it cannot run with."""
        where = f"benchmark '{benchmark}'"
        stages = self.recipe_stages
        for stage in stages:
            if stage.algorithm not in ALGORITHMS:
                raise SymnavError(f"{where} names training.recipe '{self.recipe_name}', whose algorithm "
                                  f"'{stage.algorithm}' does not exist; use stages of {list(ALGORITHMS)}.")
        used = {FLAT_KEYS[stage.algorithm][0] for stage in stages if stage.algorithm in FLAT_KEYS}
        for algorithm, (budget, _, _) in FLAT_KEYS.items():
            if self.stages or budget == "steps":
                continue
            if budget in used and getattr(self, budget) < 1:
                raise SymnavError(f"{where}: recipe {self.recipe} needs training.{budget}, the {algorithm} budget "
                                  f"of every run (e.g. 400000).")
            if budget not in used and getattr(self, budget):
                raise SymnavError(f"{where}: training.{budget} {getattr(self, budget)} is for a recipe with "
                                  f"{algorithm}; add {algorithm} to training.recipe or drop {budget}.")
        for stage in stages:
            if stage.steps < 1:
                raise SymnavError(f"{where}: training.steps {stage.steps} must be positive ({stage.algorithm} "
                                  f"steps of every run).")
        if self.teacher not in TEACHERS:
            raise SymnavError(f"{where} names training.teacher '{self.teacher}', which does not exist; use one of "
                              f"{list(TEACHERS)}.")
        self.algorithms()


def recipe_title(training: TrainingSpec) -> str:
    """How a report names the recipe of ``training`` (``imitation + PPO``), else by its name."""
    return RECIPE_TITLES.get(training.recipe_name, training.recipe_name)


@dataclass(frozen=True)
class Table2Spec:
    """The paper's Table 2: policies (learned ones from ``trained_on``, seed 0) on in- and out-of-domain tests;
    the learned ones trained with several seeds also get a row over training seeds."""

    policies: tuple[str, ...] = ("fbe", "fbe-rl", "ans", "s-ans", "s-ans-fc", "frontier", "random")
    trained_on: str = "procedural-small"
    tests: tuple[str, ...] = ("procedural-small/test", "mp3d/test", "s3dis/all")


@dataclass(frozen=True)
class AblationSpec:
    """The paper's ablation figure: area against step for these policies on every Table 2 test set."""

    policies: tuple[str, ...] = ("ans", "s-ans", "e-ans", "g-ans")


@dataclass(frozen=True)
class AppendixSpec:
    """The paper's appendix: the same networks trained on another domain, tested beside the Table 2 ones."""

    policies: tuple[str, ...] = ("ans", "s-ans")
    trained_on: str = "mp3d"
    tests: tuple[str, ...] = ("mp3d/test", "procedural-small/test")


@dataclass(frozen=True)
class AnalysisSpec:
    """Table 3 (critic rotation spread, feature similarity) and Table 1 measured, over evaluation states.

    States are recorded from the evaluation episodes of ``states_from`` (re-run exactly: an evaluation is
    deterministic per seed and episode) on the first ``episodes`` episodes of every Table 2 test set, run 0,
    ``states`` of them evenly spaced; every network is analysed on the same states."""

    critic_policies: tuple[str, ...] = ("ans", "s-ans")
    symmetry_policies: tuple[str, ...] = ("ans", "s-ans", "e-ans", "g-ans", "fbe-rl", "s-ans-fc")
    rotations: int = 24
    angle_deg: float = 30.0
    states_from: str = "fbe"
    episodes: int = 8
    states: int = 64


@dataclass(frozen=True)
class PathsSpec:
    """The path figure: explored map and trajectory of each policy on the same episodes (run 0)."""

    scenes: str = "mp3d/test"
    episodes: tuple[int, ...] = (0, 1, 2, 3)
    policies: tuple[str, ...] = ("ans", "s-ans")
    layouts: tuple[str, ...] = ("procedural-small/train", "procedural-large/test", "mp3d/test", "s3dis/all")
    layouts_per_domain: int = 4


@dataclass(frozen=True)
class OrderingSpec:
    """One of the paper's orderings, highest first (``[s-ans, ans, fbe]``: S-ANS > ANS > FBE), judged on each of
    ``tests``; ``claim`` says where the paper makes it. A learned policy is the network trained on Table 2's domain,
    over all its training seeds, or on another domain as ``POLICY@DOMAIN`` (the appendix's ``s-ans@mp3d``)."""

    chain: tuple[str, ...]
    tests: tuple[str, ...]
    claim: str = ""

    def members(self, trained_on: str) -> list[tuple[str, str]]:
        """``(policy, domain)`` of each member, highest first."""
        return [(m.split("@")[0], m.split("@")[1] if "@" in m else trained_on) for m in self.chain]


@dataclass(frozen=True)
class PredictorRun:
    """The gain predictors of one architecture (a name of :data:`symnav.policy.predictor.Arch`), one per training
    seed of ``seeds``."""

    arch: str = "p4-unet"
    seeds: tuple[int, ...] = (0,)


@dataclass(frozen=True)
class ExplorersSpec:
    """The explorers scoring frontiers with a learned gain predictor: ``policy`` with each shipped predictor of
    ``runs``, read from ``<predictors>/<arch>/seed<k>/`` (the folders ``symnav predictor train`` writes), on every
    Table 2 test set beside ``baseline``. The must-hold rule (docs/experiments.md, "Benchmarking the explorers")
    judges the ``default`` architecture over its seeds: within the sum of the standard deviations of ``baseline``
    or above, and no seed's mean below ``worst_ratio`` of the baseline's."""

    policy: str = "frontier-gain"
    predictors: str = "checkpoints/predictor"
    runs: tuple[PredictorRun, ...] = ()
    default: str = "p4-unet"
    baseline: str = "frontier"
    worst_ratio: float = 0.95

    def folder(self, arch: str, seed: int) -> Path:
        """The folder of the shipped predictor of ``arch`` trained with ``seed``."""
        return Path(self.predictors) / arch / f"seed{seed}"

    def check(self, benchmark: str) -> None:
        """SymnavError for an explorer, baseline or architecture that does not exist, or a default not run."""
        where = f"benchmark '{benchmark}'"
        if self.policy not in WEIGHTS_OPTIONS:
            raise SymnavError(f"{where} names explorers.policy '{self.policy}', which scores with no gain "
                              f"predictor; use one of {sorted(WEIGHTS_OPTIONS)}.")
        if self.baseline not in POLICIES or self.baseline in LEARNED or self.baseline in PRIVILEGED:
            raise SymnavError(f"{where} names explorers.baseline '{self.baseline}', which is not a classical "
                              f"policy that sees only its map; use one such as frontier or fbe.")
        for run in self.runs:
            if run.arch not in get_args(Arch):
                raise SymnavError(f"{where} names explorers run arch '{run.arch}', which is not a predictor "
                                  f"architecture; use one of {list(get_args(Arch))}.")
            if not run.seeds:
                raise SymnavError(f"{where}: explorers run {run.arch} has no seeds; give seeds such as [0, 1, 2].")
        if self.runs and self.default not in {run.arch for run in self.runs}:
            raise SymnavError(f"{where}: explorers.default '{self.default}' is not among the architectures of "
                              f"explorers.runs; name one of {[run.arch for run in self.runs]}.")
        if not 0 < self.worst_ratio <= 1:
            raise SymnavError(f"{where}: explorers.worst_ratio {self.worst_ratio} must be in (0, 1] (e.g. 0.95).")

    def check_shipped(self, benchmark: str) -> None:
        """SymnavError naming the first predictor of ``runs`` that is not shipped, and how to train it."""
        for run in self.runs:
            for seed in run.seeds:
                folder = self.folder(run.arch, seed)
                if not (folder / PREDICTOR_CONFIG).is_file():
                    raise SymnavError(
                        f"benchmark '{benchmark}' evaluates {self.policy} with the predictor {run.arch} seed {seed}, "
                        f"which is not shipped in '{folder}'; train a {run.arch} predictor with seed {seed} into that "
                        f"folder with `symnav predictor train`, or ship its export there.")


@dataclass(frozen=True)
class BenchmarkSpec:
    """A whole ``symnav reproduce`` benchmark; ``steps`` (T), ``seeds`` (runs) and ``agent`` hold everywhere."""

    name: str = "paper"
    steps: int = task_field("episode_steps")  # T
    seeds: int = 5
    agent: AgentConfig = field(default_factory=AgentConfig)
    training: TrainingSpec = field(default_factory=TrainingSpec)
    table2: Table2Spec = field(default_factory=Table2Spec)
    ablation: AblationSpec = field(default_factory=AblationSpec)
    appendix: AppendixSpec = field(default_factory=AppendixSpec)
    analysis: AnalysisSpec = field(default_factory=AnalysisSpec)
    paths: PathsSpec = field(default_factory=PathsSpec)
    orderings: tuple[OrderingSpec, ...] = ()
    explorers: ExplorersSpec = field(default_factory=ExplorersSpec)
    compare: tuple[str, ...] = ()  # results folders of other benchmarks (recipes) the report shows beside this one
    reuse: tuple[str, ...] = ()  # results folders of other benchmarks whose identical evaluations are copied

    def __post_init__(self) -> None:
        self.training.check(self.name)
        self.explorers.check(self.name)
        if self.steps < 1 or self.seeds < 1:
            raise SymnavError(f"benchmark '{self.name}': steps {self.steps} and seeds {self.seeds} must be "
                              f"positive (the paper: steps 1000, seeds 5).")
        if self.analysis.rotations < 2:
            raise SymnavError(f"benchmark '{self.name}': analysis.rotations {self.analysis.rotations} is too few; "
                              f"use at least 2 (the paper: 24).")
        for ordering in self.orderings:
            if len(ordering.chain) < 2 or not ordering.tests:
                raise SymnavError(f"benchmark '{self.name}' has an ordering {list(ordering.chain)} on "
                                  f"{list(ordering.tests)}; give at least two policies, highest first, and a test.")
        ordered = [p for o in self.orderings for p, _ in o.members(self.table2.trained_on)]
        named = (*self.table2.policies, *self.ablation.policies, *self.appendix.policies, *self.paths.policies,
                 *self.analysis.critic_policies, *self.analysis.symmetry_policies, self.analysis.states_from,
                 *(run.policy for run in self.training.runs), *ordered)
        for policy in named:
            if policy not in POLICIES:
                raise SymnavError(f"benchmark '{self.name}' names policy '{policy}', which is unknown; use one of "
                                  f"{sorted(POLICIES)}.")
        splits = (*self.table2.tests, *self.appendix.tests, self.paths.scenes, *self.paths.layouts,
                  *(run.train_scenes for run in self.training.runs), *(t for o in self.orderings for t in o.tests))
        for split in splits:
            if split not in SPLITS and ":" not in split:
                raise SymnavError(f"benchmark '{self.name}' names split '{split}', which does not exist; use one "
                                  f"of {sorted(SPLITS)} or a scene spec such as procedural:small:0.")

    def check_trained(self) -> None:
        """Every learned policy the tables and figures name has a training run (SymnavError otherwise)."""
        t2, ap, a = self.table2, self.appendix, self.analysis
        named = (*t2.policies, *self.ablation.policies, *self.paths.policies, *a.critic_policies,
                 *a.symmetry_policies, a.states_from)
        pairs = [(p, t2.trained_on) for p in named] + [(p, d) for p in ap.policies
                                                       for d in (ap.trained_on, t2.trained_on)]
        for policy, domain in pairs + [member for o in self.orderings for member in o.members(t2.trained_on)]:
            if policy in LEARNED:
                self.trained(policy, domain)

    def trained(self, policy: str, domain: str) -> tuple[int, ...]:
        """The training seeds of learned ``policy`` on ``domain``; SymnavError if the file trains none."""
        seeds = tuple(s for run in self.training.runs if (run.policy, run.domain) == (policy, domain)
                      for s in run.seeds)
        if not seeds:
            raise SymnavError(f"benchmark '{self.name}' evaluates '{policy}' trained on {domain} but its training "
                              f"section has no such run; add '{{policy: {policy}, domain: {domain}}}' to "
                              f"training.runs.")
        return seeds

    def check_folders(self) -> None:
        """SymnavError for a folder the benchmark reads that is missing: a shipped predictor of ``explorers`` or a
        results folder of ``reuse``."""
        self.explorers.check_shipped(self.name)
        for folder in self.reuse:
            if not (Path(folder) / "eval").is_dir():
                raise SymnavError(f"benchmark '{self.name}' reuses evaluations of '{folder}', which holds no eval/ "
                                  f"folder; give the results folder of another benchmark (results/paper-imitation) "
                                  f"or drop it from reuse.")


def load_benchmark(path: str | Path, overrides: list[str] | None = None) -> BenchmarkSpec:
    """The benchmark of YAML file ``path`` (plus ``key.sub=value`` overrides); SymnavError if it is not one."""
    if not Path(path).is_file():
        raise SymnavError(f"benchmark file '{path}' does not exist; pass a YAML file such as "
                          f"benchmarks/paper.yaml.")
    spec = load_config(BenchmarkSpec, path, overrides)
    spec.check_trained()
    return spec


