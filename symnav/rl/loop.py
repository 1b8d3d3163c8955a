"""The one training loop: episode rounds, checkpoints, resume, ``torchrun``, logs (docs/design.md, "Training").

An :class:`~symnav.rl.algorithm.Algorithm` (PPO, or imitation by DAgger) plugs into it. Every episode has the
same ``episode_steps / decision_period`` decisions (40), so all environments of all ranks end together and the run
proceeds in *episode rounds*: reset every environment, then the algorithm's round (PPO: ``40 / rollout``
rollouts each followed by one update; DAgger: one collection with the teacher mixed in, then its minibatches),
then a checkpoint. At the start of round ``e`` the environments, the torch generator (action sampling) and the
numpy generator (minibatch plans) of rank ``r`` are re-seeded from ``SeedSequence([seed, r, e])``. A run killed at
any moment therefore resumes from its last checkpoint and repeats, bit for bit, what the run left alone does (same
machine, same thread count: the loop fixes the torch threads and asks for deterministic algorithms), and a
checkpoint needs only the round counter to restore every random state; it records the derived seeds, and resuming
checks that they derive again. A run may start from the weights of an exported policy (``init``, e.g. PPO
fine-tuning after imitation); its SHA-256 is part of the run's identity.
"""

from __future__ import annotations

import contextlib
import math
import time
from collections.abc import Callable, Iterator
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import gymnasium as gym
import numpy as np
import torch
from torch import nn
from torch.utils.tensorboard import SummaryWriter
from tqdm import tqdm

from symnav.config import to_dict
from symnav.errors import SymnavError
from symnav.policy.checkpoint import load_policy, save_policy, weights_digest
from symnav.policy.networks import NetConfig, build_global_policy
from symnav.rl.algorithm import LEGACY_ALGORITHM, Algorithm, make_algorithm
from symnav.rl.checkpoint import (
    Checkpoint,
    TrainingState,
    check_run_folder,
    latest_checkpoint,
    load_checkpoint,
    save_checkpoint,
)
from symnav.rl.curve import write_curve
from symnav.rl.distributed import Ranks, close_ranks, init_ranks
from symnav.rl.sampler import RolloutSampler

if TYPE_CHECKING:
    from symnav.env import EnvConfig


@dataclass(frozen=True)
class TrainRun:
    """What defines a training run besides its length: recorded in ``run.json`` and checked on resume."""

    policy: str  # a network of symnav.policy.networks
    env: EnvConfig
    net: NetConfig | None = None  # None: the network's default preset
    envs: int = 4  # environments per rank
    seed: int = 0
    algorithm: Algorithm = field(default_factory=lambda: make_algorithm(LEGACY_ALGORITHM))  # PPO's defaults
    init: str | None = None  # start from this exported policy's weights (same architecture)

    @property
    def decisions_per_episode(self) -> int:
        return self.env.episode_steps // self.env.decision_period


@dataclass(frozen=True)
class EpisodeSeeds:
    """The seeds of one rank's episode round: action sampling, minibatch plans, and each environment."""

    torch: int
    numpy: int
    envs: list[int]


def episode_seeds(seed: int, rank: int, episode: int, num_envs: int) -> EpisodeSeeds:
    """Seeds of round ``episode`` on ``rank``, from ``numpy.random.SeedSequence([seed, rank, episode])``."""
    words = np.random.SeedSequence([seed, rank, episode]).generate_state(num_envs + 2, dtype=np.uint32)
    return EpisodeSeeds(torch=int(words[0]), numpy=int(words[1]), envs=[int(w) for w in words[2:]])


@dataclass
class TrainResult:
    """The trained model, the run's final counters and curve, and where this call spent its time (s)."""

    model: nn.Module
    state: TrainingState
    out: Path
    seconds: dict[str, float]  # collect (reset and rollouts), update (the algorithm's), checkpoint (rank 0)


def run_training(
    out: str | Path,
    run: TrainRun,
    steps: int,
    make_envs: Callable[[int], gym.vector.VectorEnv],
    *,
    progress: bool = True,
    threads: int = 1,
    device: str = "auto",
) -> TrainResult:
    """Train network ``run.policy`` with ``run.algorithm`` on ``make_envs(run.envs)`` until ``steps`` low-level
    steps.

    ``steps`` counts all ranks and is rounded up to whole episode rounds (ranks x envs x episode_steps).
    Under ``torchrun`` each rank joins the process group (see :mod:`symnav.rl.distributed`). Rank 0 writes
    ``out``: ``run.json``, ``checkpoints/``, TensorBoard logs in ``tb/``, and at the end ``curve.csv`` and
    ``policy/`` (``save_policy``'s weights-only export). Calling it again with the same arguments resumes from
    the last checkpoint; ``threads`` torch threads per rank (bit-exact resume needs the same count).
    """
    _validate(run, steps)
    saved_threads, saved_deterministic = torch.get_num_threads(), torch.are_deterministic_algorithms_enabled()
    torch.set_num_threads(threads)
    ranks = init_ranks(device)
    torch.use_deterministic_algorithms(True, warn_only=ranks.device.type == "cuda")
    try:
        return RoundLoop(Path(out), run, steps, ranks, make_envs, progress).run()
    finally:
        close_ranks(ranks)
        torch.use_deterministic_algorithms(saved_deterministic)
        torch.set_num_threads(saved_threads)


def _validate(run: TrainRun, steps: int) -> None:
    if steps < 1:
        raise SymnavError(f"steps = {steps} is not a positive number of environment steps; give 1 or more.")
    if run.envs < 1:
        raise SymnavError(f"envs = {run.envs} is not a positive number of environments; give 1 or more.")
    if run.seed < 0:
        raise SymnavError(f"seed = {run.seed} is negative; give a seed of 0 or more.")
    if run.env.episode_steps % run.env.decision_period:
        raise SymnavError(
            f"episode_steps {run.env.episode_steps} is not a whole number of decisions of "
            f"{run.env.decision_period} steps; pass a multiple of decision_period."
        )
    run.algorithm.validate(run.decisions_per_episode, run.envs)


class RoundLoop:
    """One rank's side of :func:`run_training`: what an algorithm's round uses (``model``, ``optimizer``,
    ``sampler``, ``ranks``, ``state``, ``timed``, ``on_decision``, ``count_update``)."""

    def __init__(
        self,
        out: Path,
        run: TrainRun,
        steps: int,
        ranks: Ranks,
        make_envs: Callable[[int], gym.vector.VectorEnv],
        progress: bool,
    ):
        self.out, self.run_spec, self.ranks, self.make_envs, self.progress = out, run, ranks, make_envs, progress
        self.algorithm = run.algorithm
        self.round_steps = ranks.world_size * run.envs * run.env.episode_steps
        self.rounds = math.ceil(steps / self.round_steps)
        self.budget_steps = self.rounds * self.round_steps
        torch.manual_seed(run.seed)
        self.model = build_global_policy(run.policy, run.net).to(ranks.device)
        init = self._init_weights() if run.init else {}
        self.optimizer = torch.optim.Adam(
            self.model.parameters(), lr=self.algorithm.lr, eps=self.algorithm.adam_eps
        )
        self.state = TrainingState()
        self.seconds = {"collect": 0.0, "update": 0.0, "checkpoint": 0.0}
        self.identity = {
            "policy": run.policy,
            "net": self.model.cfg.to_dict(),
            "env": to_dict(run.env),
            "algorithm": self.algorithm.name,
            **self.algorithm.identity(self.budget_steps),
            **init,
            "envs": run.envs,
            "seed": run.seed,
            "ranks": ranks.world_size,
        }
        self.sampler: RolloutSampler | None = None
        self.writer: SummaryWriter | None = None
        self.bar: tqdm | None = None

    def _init_weights(self) -> dict:
        """Load ``run.init`` into the model: the same network and sizes, or one sentence."""
        spec = self.run_spec
        model, cfg, extra = load_policy(spec.init, expected_name=spec.policy)
        if cfg != self.model.cfg:
            raise SymnavError(
                f"policy '{spec.init}' has other network sizes than this run's {spec.policy}; start from a "
                "policy of the same architecture and preset."
            )
        self.model.load_state_dict(model.state_dict())
        keep = ("recipe", "steps", "budget_steps", "wall_s", "run")
        return {"init": {"path": str(spec.init), "weights_sha256": weights_digest(spec.init),
                         **{key: extra.get(key) for key in keep}}}

    def _recipe(self) -> str:
        """The training recipe the export stands for: its stages' algorithm names joined by ``-``, the init's
        recipe first (``imitation-ppo``); a stage that continues a run of its own algorithm alone (PPO from a PPO
        export) is that algorithm's recipe still. An init recorded without a recipe was PPO's."""
        init = self.identity.get("init")
        if init is None:
            return self.algorithm.name
        before = init.get("recipe") or LEGACY_ALGORITHM
        return before if before == self.algorithm.name else f"{before}-{self.algorithm.name}"

    def _open_folder(self) -> Checkpoint | None:
        """Rank 0 checks ``out`` and reads its last checkpoint; every rank gets the outcome."""
        outcome: Checkpoint | SymnavError | None = None
        if self.ranks.is_main:
            try:
                check_run_folder(self.out, self.identity)
                path = latest_checkpoint(self.out)
                outcome = load_checkpoint(path, self.run_spec.policy) if path else None
            except SymnavError as err:
                outcome = err
        outcome = self.ranks.broadcast(outcome)
        if isinstance(outcome, SymnavError):
            raise outcome
        return outcome

    def _resume(self, ckpt: Checkpoint) -> None:
        self.model.load_state_dict(ckpt.model)
        self.optimizer.load_state_dict(ckpt.optimizer)
        self.state = ckpt.state
        if ckpt.seeds != self._seeds_of_all_ranks(self.state.episode):
            raise SymnavError(
                f"checkpoint in '{self.out}' was written by a symnav that seeds episodes differently; resume "
                "it with that version or choose a new output folder."
            )
        self.algorithm.resume(self)

    def _seeds_of_all_ranks(self, episode: int) -> list[dict]:
        spec = self.run_spec
        return [asdict(episode_seeds(spec.seed, r, episode, spec.envs)) for r in range(self.ranks.world_size)]

    def run(self) -> TrainResult:
        """Start the environments (so that a bad env setting fails before ``out`` is touched), take over the
        output folder, resume from its checkpoint if any, train the remaining rounds, then export."""
        envs = self.make_envs(self.run_spec.envs)
        try:
            self.algorithm.start(self)
            ckpt = self._open_folder()
            if ckpt is not None:
                self._resume(ckpt)
            self._train(envs)
        finally:
            envs.close()
        if self.ranks.is_main:
            spec = self.run_spec
            title = f"{spec.policy} on {spec.env.scenes}, seed {spec.seed} ({self.algorithm.name})"
            extra = {"recipe": self._recipe(), "steps": self.state.steps, "budget_steps": self.budget_steps,
                     "wall_s": round(self.state.wall_s, 1), "run": self.identity}
            policy = save_policy(self.out / "policy", self.model, self.model.cfg, extra)
            write_curve(self.state.curve, title, self.out, policy)
        return TrainResult(self.model, self.state, self.out, self.seconds)

    def _train(self, envs: gym.vector.VectorEnv) -> None:
        spec, ranks = self.run_spec, self.ranks
        # purge_step hides what a killed attempt logged after its last checkpoint.
        self.writer = SummaryWriter(self.out / "tb", purge_step=self.state.steps) if ranks.is_main else None
        self.bar = tqdm(
            total=self.budget_steps,
            initial=self.state.steps,
            unit="step",
            unit_scale=True,
            dynamic_ncols=True,
            disable=not (self.progress and ranks.is_main),
        )
        horizon = self.algorithm.horizon(spec.decisions_per_episode)
        self.sampler = RolloutSampler(envs, self.model, horizon, ranks.device)
        started, wall_before, steps_before = time.perf_counter(), self.state.wall_s, self.state.steps
        try:
            while self.state.episode < self.rounds:
                area = self._episode_round()
                self.state.episode += 1
                elapsed = time.perf_counter() - started
                self.state.wall_s = wall_before + elapsed
                self.state.curve.append([self.state.steps, area, self.state.wall_s])
                self.algorithm.save(self)
                if ranks.is_main:
                    self.writer.add_scalar("episode/area_m2", area, self.state.steps)
                    self.writer.add_scalar("perf/steps_per_s", (self.state.steps - steps_before) / elapsed,
                                           self.state.steps)
                    with self.timed("checkpoint"):
                        save_checkpoint(self.out, self.model, self._checkpoint())
        finally:
            self.bar.close()
            if self.writer is not None:
                self.writer.close()

    @contextlib.contextmanager
    def timed(self, name: str) -> Iterator[None]:
        start = time.perf_counter()
        yield
        self.seconds[name] += time.perf_counter() - start

    def on_decision(self) -> None:
        """After each decision of a collection: the progress bar's steps, area seen and, when labelled, the
        student's agreement with its teacher."""
        spec, sampler = self.run_spec, self.sampler
        postfix = {"area": f"{sampler.area_m2.mean():.1f} m2"}
        agree, total = sampler.agreement
        if total:
            postfix["agree"] = f"{agree / total:.2f}"
        self.bar.set_postfix(postfix, refresh=False)
        self.bar.update(self.ranks.world_size * spec.envs * spec.env.decision_period)

    def count_update(self, steps: int, stats: dict[str, float]) -> None:
        """An update of the algorithm after ``steps`` more environment steps (all ranks): count and log it."""
        self.state.updates += 1
        self.state.steps += steps
        if self.writer is not None:
            for name, value in stats.items():
                self.writer.add_scalar(f"{self.algorithm.name}/{name}", value, self.state.steps)

    def _episode_round(self) -> float:
        """One episode in every environment (re-seed, reset, the algorithm's round); returns the mean area seen
        at its end over all environments of all ranks."""
        spec = self.run_spec
        seeds = episode_seeds(spec.seed, self.ranks.rank, self.state.episode, spec.envs)
        torch.manual_seed(seeds.torch)
        rng = np.random.default_rng(seeds.numpy)
        with self.timed("collect"):
            self.sampler.reset(seeds.envs)
        self.algorithm.round(self, rng)
        area = torch.tensor(self.sampler.area_m2.mean(), dtype=torch.float64, device=self.ranks.device)
        return self.ranks.all_reduce_mean(area).item()

    def _checkpoint(self) -> Checkpoint:
        return Checkpoint(
            model=self.model.state_dict(),
            optimizer=self.optimizer.state_dict(),
            state=self.state,
            seeds=self._seeds_of_all_ranks(self.state.episode),
        )
