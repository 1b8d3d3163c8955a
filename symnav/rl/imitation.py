"""Imitation of a teacher by DAgger (Ross, Gordon and Bagnell 2011), as a training algorithm of the one loop
(:mod:`symnav.rl.loop`; docs/training.md, "Imitation").

Every episode round, each environment's decision is the teacher's label with probability ``beta`` and the
student's own draw otherwise; ``beta`` falls linearly from 1 in the first round to 0 in the last round of
``beta_steps`` (default: the run's budget), so that the late rounds visit the states the student itself reaches.
The teacher labels every visited state (the labels come from the environment in ``info``). The labelled states are
aggregated over the whole run (:class:`LabelledStates`), and after each round ``updates`` minibatches of
``batch`` samples drawn uniformly from the aggregate take one Adam step each on

    cross-entropy(softmax(teacher logits), actor)  +  value_coef * 0.5 (return - value)^2,

the soft label (every output cell gets a target from every sample; ``soft_labels=False`` takes the hard label;
with ``augment`` each sample is first carried by a random one of the 8 symmetries of the square, which the task
has: a turned or mirrored state is the state of the turned or mirrored building, up to one cell of the window),
and the critic regressed on the discounted return the episode actually received from that decision on, so that
PPO fine-tuning (``symnav train --init``) starts from a critic that means something. Under ``torchrun`` each rank
draws its minibatches from its own aggregate and the gradients are averaged, so R ranks take the steps of one
process on the union of their minibatches (as :func:`symnav.rl.ppo.ppo_update`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import ClassVar

import numpy as np
import torch
from safetensors import SafetensorError
from safetensors.numpy import load_file, save_file
from torch import nn

from symnav.config import from_dict, to_dict
from symnav.errors import SymnavError
from symnav.io import atomic_write
from symnav.policy.base import GRID
from symnav.policy.networks import GlobalPolicyNet, frontier_cells
from symnav.policy.teachers import make_teacher
from symnav.rl.algorithm import Algorithm
from symnav.rl.distributed import Ranks
from symnav.rl.rollout import Rollout, check_episode_end, compute_gae

DATASET = "dataset"
STAT_NAMES = ("imitation_loss", "value_loss", "accuracy", "grad_norm")


@dataclass(frozen=True)
class ImitationConfig:
    """DAgger settings (docs/training.md, "Imitation", says what was measured)."""

    lr: float = 5e-4
    adam_eps: float = 1e-5
    batch: int = 64  # samples per minibatch and rank
    updates: int = 16  # minibatches (Adam steps) after each episode round
    value_coef: float = 0.5
    max_grad_norm: float = 1.0
    gamma: float = 0.99  # of the critic's returns, as PPO's
    soft_labels: bool = True
    beta_steps: int | None = None  # beta reaches 0 at the round that starts here; None: the run's budget
    max_dataset_mb: float = 4096.0  # the aggregate's size bound in memory and on disk, checked before the run
    augment: bool = True  # carry each minibatch sample by a random symmetry of the square (docs/training.md)

    def __post_init__(self) -> None:
        for name in ("batch", "updates"):
            if getattr(self, name) < 1:
                raise SymnavError(f"imitation.{name} is {getattr(self, name)}; pass a positive whole number.")
        for name in ("lr", "adam_eps", "max_grad_norm", "max_dataset_mb"):
            if not getattr(self, name) > 0:
                raise SymnavError(f"imitation.{name} is {getattr(self, name)}; pass a positive number.")
        if not 0 <= self.gamma <= 1:
            raise SymnavError(f"imitation.gamma is {self.gamma}; pass a number between 0 and 1.")


def beta(round_index: int, rounds: int) -> float:
    """DAgger's mixing coefficient of round ``round_index`` of ``rounds``: 1 in the first, 0 in the last."""
    return 1.0 if rounds <= 1 else max(0.0, 1.0 - round_index / (rounds - 1))


class LabelledStates:
    """DAgger's aggregate of labelled states on one rank, kept as compactly as exactness allows.

    Every state cell is 0 or 1 and every network starts with the same ``pool`` x ``pool`` max pooling
    (``NetConfig.leading_pool``), so a state is kept max-pooled and bit-packed: 8 x 60 x 60 bits, 3,600 bytes,
    for the default 240 window and pooling 4 (461 KB as uint8). :meth:`batch` gives it back pooled, which the
    network takes in place of the full state (:meth:`GlobalPolicyNet.pool_states`), computing exactly what it
    would on the original state. Per sample also: the target logits (256 float16), the hard label, the return,
    and for FBE-RL the 256 frontier cells of its mask (bit-packed).
    """

    def __init__(self, capacity: int, channels: int, size: int, pool: int, masks_frontiers: bool):
        self.channels, self.size, self.pool, self.masks_frontiers = channels, size, pool, masks_frontiers
        self.pooled = size // pool
        self.n = 0
        self.arrays = {
            "states": np.zeros((capacity, self.state_bytes(channels, size, pool)), dtype=np.uint8),
            "logits": np.zeros((capacity, GRID * GRID), dtype=np.float16),
            "labels": np.zeros(capacity, dtype=np.int16),
            "returns": np.zeros(capacity, dtype=np.float32),
        }
        if masks_frontiers:
            self.arrays["frontier"] = np.zeros((capacity, GRID * GRID // 8), dtype=np.uint8)

    @staticmethod
    def state_bytes(channels: int, size: int, pool: int) -> int:
        return math.ceil(channels * (size // pool) ** 2 / 8)

    @classmethod
    def sample_bytes(cls, channels: int, size: int, pool: int, masks_frontiers: bool) -> int:
        """The bytes one sample takes (the size bound is ``capacity`` times this)."""
        cells = GRID * GRID
        return cls.state_bytes(channels, size, pool) + cells * 2 + 2 + 4 + (cells // 8 if masks_frontiers else 0)

    def add(self, states: torch.Tensor, logits: torch.Tensor, labels: torch.Tensor, returns: torch.Tensor,
            frontier: torch.Tensor | None) -> None:
        """Append N samples: uint8 states (N, C, G, G), the teacher's logits (N, 256) and labels (N,), the
        returns (N,), and for FBE-RL the local frontier maps (N, G, G), to whose cells the targets are masked as
        the network masks its logits (the best cell inside the mask becomes the label)."""
        n = len(labels)
        if self.n + n > len(self.arrays["labels"]):
            raise RuntimeError("the labelled-state aggregate is full; its capacity is the run's decisions")
        p, k = self.pooled, self.pool
        pooled = states.reshape(n, self.channels, p, k, p, k).amax(dim=(3, 5)).numpy()
        rows = slice(self.n, self.n + n)
        self.arrays["states"][rows] = np.packbits(pooled.reshape(n, -1), axis=1)
        if self.masks_frontiers:
            cells = frontier_cells(frontier, self.size)
            cells = cells | ~cells.any(dim=1, keepdim=True)
            masked = logits.masked_fill(~cells, float("-inf"))
            empty = torch.isinf(masked).all(dim=1, keepdim=True)  # the teacher's cells all lie outside the mask
            logits = torch.where(empty, torch.where(cells, 0.0, float("-inf")), masked)
            inside = cells.gather(1, labels[:, None]).squeeze(1)
            labels = torch.where(inside, labels, logits.argmax(dim=1))
            self.arrays["frontier"][rows] = np.packbits(cells.numpy(), axis=1)
        self.arrays["logits"][rows] = logits.numpy().astype(np.float16)
        self.arrays["labels"][rows] = labels.numpy()
        self.arrays["returns"][rows] = returns.numpy()
        self.n += n

    def batch(self, idx: np.ndarray) -> tuple[torch.Tensor, torch.Tensor | None, torch.Tensor, torch.Tensor,
                                              torch.Tensor]:
        """Samples ``idx``: float states, max-pooled (B, C, G / pool, G / pool) as the network's forward takes
        them, frontier maps (B, G, G) or None, target logits (B, 256), labels (B,), returns (B,)."""
        b, p = len(idx), self.pooled
        bits = np.unpackbits(self.arrays["states"][idx], axis=1)[:, : self.channels * p * p]
        states = torch.from_numpy(bits.reshape(b, self.channels, p, p)).float()
        frontier = None
        if self.masks_frontiers:
            cells = np.unpackbits(self.arrays["frontier"][idx], axis=1).astype(bool)
            frontier = torch.zeros(b, self.size, self.size, dtype=torch.uint8)
            step = self.size // GRID
            rows, cols = np.divmod(np.arange(GRID * GRID), GRID)
            for i in range(b):  # one pixel in each frontier cell of the mask: the same mask again
                frontier[i, rows[cells[i]] * step, cols[cells[i]] * step] = 1
        logits = torch.from_numpy(self.arrays["logits"][idx].astype(np.float32))
        labels = torch.from_numpy(self.arrays["labels"][idx].astype(np.int64))
        returns = torch.from_numpy(self.arrays["returns"][idx])
        return states, frontier, logits, labels, returns

    def rows(self, start: int, stop: int) -> dict[str, np.ndarray]:
        return {name: array[start:stop] for name, array in self.arrays.items()}

    def extend(self, rows: dict[str, np.ndarray]) -> None:
        n = len(rows["labels"])
        for name, array in self.arrays.items():
            array[self.n : self.n + n] = rows[name]
        self.n += n


def dihedral(x: torch.Tensor, g: int) -> torch.Tensor:
    """Element ``g`` (0-7) of the symmetries of the square on the last two axes of ``x``: ``g % 4`` quarter turns
    counter-clockwise, then a left-right mirror when ``g >= 4``."""
    x = torch.rot90(x, g % 4, dims=(-2, -1))
    return x.flip(-1) if g >= 4 else x


def augment(
    symmetry: np.ndarray, states: torch.Tensor, frontier: torch.Tensor | None, logits: torch.Tensor,
    labels: torch.Tensor,
) -> tuple[torch.Tensor, torch.Tensor | None, torch.Tensor, torch.Tensor]:
    """Each sample carried by its symmetry of the square (:func:`dihedral`): the state and frontier map about the
    window's centre, the soft label and the label with the 16 x 16 goal grid (exact: goal cell ``r`` sits at
    window pixel ``15 r + 7`` and maps to ``239 - (15 r + 7) = 15 (15 - r) + 7``)."""
    grid = torch.arange(GRID * GRID).reshape(GRID, GRID)
    states, logits, labels = states.clone(), logits.clone(), labels.clone()
    frontier = None if frontier is None else frontier.clone()
    for g in range(1, 8):
        rows = torch.from_numpy(np.flatnonzero(symmetry == g))
        if len(rows) == 0:
            continue
        moved = dihedral(grid, g).flatten()  # moved[new cell] = the old cell that lands there
        states[rows] = dihedral(states[rows], g)
        if frontier is not None:
            frontier[rows] = dihedral(frontier[rows], g)
        logits[rows] = logits[rows][:, moved]
        labels[rows] = torch.argsort(moved)[labels[rows]]
    return states, frontier, logits, labels


def imitation_loss(
    model: GlobalPolicyNet,
    data: LabelledStates,
    idx: np.ndarray,
    cfg: ImitationConfig,
    symmetry: np.ndarray | None = None,
) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor]:
    """The loss of the samples ``idx`` (module docstring), each first carried by its ``symmetry`` (0-7) when
    given, with its cross-entropy, value loss and accuracy."""
    states, frontier, target_logits, labels, returns = data.batch(idx)
    if symmetry is not None:
        states, frontier, target_logits, labels = augment(symmetry, states, frontier, target_logits, labels)
    logits, values = model(states, frontier)
    log_q = torch.log_softmax(logits, dim=-1)
    if cfg.soft_labels:
        p = torch.softmax(target_logits, dim=-1)
        ce = -torch.where(p > 0, p * log_q, 0.0).sum(dim=-1).mean()
    else:
        ce = -log_q.gather(1, labels[:, None]).mean()
    value_loss = 0.5 * (returns - values.squeeze(-1)).square().mean()
    accuracy = (logits.argmax(dim=-1) == labels).float().mean()
    return ce + cfg.value_coef * value_loss, ce, value_loss, accuracy


def imitation_update(
    model: GlobalPolicyNet,
    optimizer: torch.optim.Optimizer,
    data: LabelledStates,
    plan: list[tuple[np.ndarray, np.ndarray | None]],
    cfg: ImitationConfig,
    ranks: Ranks,
) -> dict[str, float]:
    """One Adam step per minibatch of ``plan`` (index arrays into ``data``, with each sample's symmetry or None);
    the means of :data:`STAT_NAMES`."""
    params = [p for p in model.parameters() if p.requires_grad]
    totals = torch.zeros(len(STAT_NAMES), dtype=torch.float64)
    for idx, symmetry in plan:
        loss, ce, value_loss, accuracy = imitation_loss(model, data, idx, cfg, symmetry)
        optimizer.zero_grad(set_to_none=True)
        loss.backward()
        ranks.average_gradients(params)
        grad_norm = nn.utils.clip_grad_norm_(params, cfg.max_grad_norm)
        optimizer.step()
        totals += torch.stack([ce, value_loss, accuracy, grad_norm]).detach().to(torch.float64)
    means = ranks.all_reduce_mean((totals / len(plan)).to(ranks.device)).tolist()
    return dict(zip(STAT_NAMES, means, strict=True))


class DAgger(Algorithm):
    """Imitation by DAgger in the one training loop (module docstring)."""

    name: ClassVar[str] = "imitation"
    config: ClassVar[type] = ImitationConfig

    def __init__(self, teacher: str, cfg: ImitationConfig | None = None):
        super().__init__(cfg)
        self.teacher: str | None = teacher
        self.data: LabelledStates | None = None

    @classmethod
    def from_settings(cls, settings: dict, where: str = "imitation") -> DAgger:
        """``settings``: the teacher (default ``oracle``) and the fields of :class:`ImitationConfig`."""
        teacher = settings.pop("teacher", "oracle")
        make_teacher(teacher)  # an unknown teacher is one sentence, before anything starts
        return cls(teacher, from_dict(ImitationConfig, settings, where))

    def identity(self, budget_steps: int) -> dict:
        settings = {**to_dict(self.cfg), "beta_steps": self._beta_steps(budget_steps)}
        return {"teacher": self.teacher, "imitation": settings}

    def recorded_as(self, run: dict, budget_steps: int) -> bool:
        wanted = replace(self.cfg, beta_steps=self._beta_steps(budget_steps))
        return run["teacher"] == self.teacher and from_dict(ImitationConfig, run["imitation"]) == wanted

    def _beta_steps(self, budget_steps: int) -> int:
        return self.cfg.beta_steps or budget_steps

    def horizon(self, decisions: int) -> int:
        return decisions

    def start(self, loop) -> None:
        """Size the aggregate for the run's decisions on this rank, refusing a run over the size bound."""
        model, run = loop.model, loop.run_spec
        capacity = loop.rounds * run.envs * run.decisions_per_episode
        cfg = model.cfg
        per_sample = LabelledStates.sample_bytes(cfg.in_channels, cfg.input_size, cfg.leading_pool,
                                                 model.masks_frontiers)
        total_mb = capacity * per_sample * loop.ranks.world_size / 2**20
        if total_mb > self.cfg.max_dataset_mb:
            raise SymnavError(
                f"the run's {capacity * loop.ranks.world_size} labelled states would take {total_mb:.0f} MB, over "
                f"imitation.max_dataset_mb={self.cfg.max_dataset_mb:g}; pass fewer steps or a larger bound."
            )
        self.data = LabelledStates(capacity, cfg.in_channels, cfg.input_size, cfg.leading_pool,
                                   model.masks_frontiers)
        self.rounds_for_beta = math.ceil(self._beta_steps(loop.budget_steps) / loop.round_steps)

    def round(self, loop, rng: np.random.Generator) -> None:
        """Collect one episode round with the teacher mixed in, aggregate it, then update."""
        b = beta(loop.state.episode, self.rounds_for_beta)
        with loop.timed("collect"):
            rollout, _ = loop.sampler.collect(loop.on_decision, beta=b)
        decisions = loop.run_spec.decisions_per_episode
        check_episode_end(rollout.dones, ends=True, decisions=decisions)
        if rollout.labels is None:
            raise SymnavError("the environments give no teacher labels; set env.teacher for imitation.")
        with loop.timed("update"):
            self._aggregate(rollout)
            plan = [
                (rng.integers(0, self.data.n, size=self.cfg.batch),
                 rng.integers(0, 8, size=self.cfg.batch) if self.cfg.augment else None)
                for _ in range(self.cfg.updates)
            ]
            stats = imitation_update(loop.model, loop.optimizer, self.data, plan, self.cfg, loop.ranks)
        agree, total = loop.sampler.agreement
        counts = loop.ranks.all_reduce_sum(torch.tensor([agree, total], dtype=torch.float64))
        stats |= {"beta": b, "agreement": (counts[0] / counts[1]).item(), "dataset": float(self.data.n)}
        loop.count_update(loop.round_steps, stats)

    def _aggregate(self, rollout: Rollout) -> None:
        zeros = torch.zeros_like(rollout.rewards)
        returns = compute_gae(rollout.rewards, zeros, rollout.dones, zeros[0], self.cfg.gamma, 1.0)[0]
        self.data.add(
            rollout.states.flatten(0, 1), rollout.label_logits.flatten(0, 1), rollout.labels.flatten(),
            returns.flatten(), None if rollout.frontiers is None else rollout.frontiers.flatten(0, 1),
        )  # fmt: skip

    def save(self, loop) -> None:
        """Rank 0 writes the round just aggregated by every rank as ``dataset/round-NNNNNN.safetensors``."""
        per_round = loop.run_spec.envs * loop.run_spec.decisions_per_episode
        mine = self.data.rows(self.data.n - per_round, self.data.n)
        everyone = loop.ranks.gather(mine)
        if loop.ranks.is_main:
            folder = loop.out / DATASET
            folder.mkdir(exist_ok=True)
            tensors = {f"{r}.{name}": np.ascontiguousarray(a) for r, rows in enumerate(everyone)
                       for name, a in rows.items()}
            path = folder / f"round-{loop.state.episode - 1:06d}.safetensors"
            atomic_write(path, lambda tmp: save_file(tensors, str(tmp)))

    def resume(self, loop) -> None:
        """Reload the rounds before the checkpoint's (each rank its own rows); later ones are a killed run's."""
        shards = None
        if loop.ranks.is_main:
            shards = []
            for path in sorted((loop.out / DATASET).glob("round-*.safetensors")):
                if int(path.stem.split("-")[1]) >= loop.state.episode:
                    path.unlink()
                    continue
                try:
                    shards.append(load_file(str(path)))
                except (OSError, SafetensorError) as exc:
                    shards = SymnavError(f"imitation dataset '{path}' cannot be read ({exc}); delete the run's "
                                         "folder to start again.")
                    break
        shards = loop.ranks.broadcast(shards)
        if isinstance(shards, SymnavError):
            raise shards
        if len(shards) != loop.state.episode:
            raise SymnavError(f"run folder '{loop.out}' holds {len(shards)} imitation rounds for a checkpoint "
                              f"after {loop.state.episode}; delete the folder to start again.")
        rank = loop.ranks.rank
        for shard in shards:
            self.data.extend({name: shard[f"{rank}.{name}"] for name in self.data.arrays})

