"""Training a gain predictor on a built dataset: supervised, dense, resumable, and data-parallel under
``torchrun`` (docs/training.md, "Gain predictor").

The loss is the binary cross-entropy between the predicted logit of every coarse cell and its target: the fraction
of it that the label marks, or (target ``cast``) its exact gain over :data:`~symnav.policy.unseen.CAST_M2`, only at
the cells that have one (a block with an explored free cell; the others carry NaN and no loss). A fixed
``val_fraction`` of the dataset's episodes (drawn with ``split_seed``, the same for every training seed; training
floors, never a test or validation split) is held out to watch the fit. Every epoch ends in a checkpoint (weights,
Adam state and counters as safetensors and JSON, no pickle) from which a killed run resumes; the output folder is::

    run.json            the run's identity (config and the dataset's header)
    checkpoint/         the latest epoch: model.safetensors + config.json, optimizer.safetensors, state.json
    tb/                 TensorBoard logs (training and validation loss)
    model.safetensors, config.json   the export (what the explorer's --option predictor=DIR reads)

Under ``torchrun`` with N ranks each rank takes its share of every batch and the ranks average their gradients
(one all-reduce per step, as in PPO), so N ranks equal one process on the union batch.
"""

from __future__ import annotations

import json
import math
import shutil
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import torch
import torch.nn.functional as F
from safetensors.torch import load_file, save_file
from tqdm import tqdm

from symnav.errors import SymnavError
from symnav.io import atomic_write, atomic_write_json, ensure_writable_dir
from symnav.policy.predictor import Arch, GainUNet, Output, PredictorConfig, load_predictor, save_predictor
from symnav.policy.unseen import coarsen
from symnav.predict.dataset import GainDataset, load_dataset
from symnav.rl.checkpoint import join_optimizer, split_optimizer
from symnav.rl.distributed import Ranks, close_ranks, init_ranks


@dataclass(frozen=True)
class TrainConfig:
    """A training run of one predictor with one seed."""

    arch: Arch = "p4-unet"
    dataset: str = ""
    target: Output = "visible"
    width: int = 8
    factor: int = 8
    seed: int = 0
    epochs: int = 8
    batch: int = 16
    lr: float = 2e-3
    val_fraction: float = 0.05
    split_seed: int = 0  # draws the held-out episodes: the same for every training seed, so their losses compare

    @property
    def predictor(self) -> PredictorConfig:
        return PredictorConfig(self.arch, self.width, self.factor, self.target)


def tensors(data: GainDataset, cfg: TrainConfig, index: np.ndarray) -> tuple[torch.Tensor, torch.Tensor]:
    """The inputs (N, 2, n, n) and targets (N, 1, n, n) of states ``index``, coarsened by ``cfg.factor``
    (module docstring: NaN where a cell has no target)."""
    inputs, targets = [], []
    for chunk in np.array_split(index, max(1, len(index) // 256)):
        planes = data.planes(chunk)
        inputs.append(coarsen(planes[:, :2], cfg.factor))
        targets.append(data.targets(chunk, cfg.target, cfg.factor, planes))
    return torch.from_numpy(np.concatenate(inputs)), torch.from_numpy(np.concatenate(targets))


def split_states(data: GainDataset, cfg: TrainConfig) -> tuple[np.ndarray, np.ndarray]:
    """The training and held-out state indices: whole episodes held out, drawn with ``split_seed``."""
    per_episode = [n for entry in data.header["shards"] for n in entry["counts"]]
    starts = np.concatenate([[0], np.cumsum(per_episode)]).astype(np.int64)
    held = np.random.default_rng(cfg.split_seed).random(len(per_episode)) < cfg.val_fraction
    parts = {flag: [np.arange(starts[e], starts[e + 1]) for e in range(len(per_episode)) if held[e] == flag]
             for flag in (False, True)}
    return tuple(np.concatenate(parts[flag] or [np.zeros(0, np.int64)]) for flag in (False, True))


def train_predictor(cfg: TrainConfig, out: str | Path, progress: bool = True) -> dict:
    """Train (or resume) ``cfg`` into ``out``; returns the final state (epoch, updates, losses)."""
    ranks = init_ranks("cpu")
    try:
        return _train(cfg, Path(out), ranks, progress and ranks.is_main)
    finally:
        close_ranks(ranks)


def _train(cfg: TrainConfig, out: Path, ranks: Ranks, progress: bool) -> dict:
    data = load_dataset(cfg.dataset, cfg.target, factor=cfg.factor)
    identity = {"config": asdict(cfg), "ranks": ranks.world_size,
                "dataset": {k: v for k, v in data.header.items() if k != "shards"},
                "dataset_states": len(data.states)}
    out = ensure_writable_dir(out)
    run = out / "run.json"
    if run.exists() and json.loads(run.read_text()) != identity:
        raise SymnavError(f"output folder '{out}' holds another predictor training run (its run.json differs); "
                          "choose another output folder or delete that one.")
    if ranks.is_main and not run.exists():
        atomic_write_json(run, identity)
    torch.manual_seed(cfg.seed)
    model = GainUNet(cfg.predictor)
    optimizer = torch.optim.Adam(model.parameters(), lr=cfg.lr)
    state = {"epoch": 0, "updates": 0, "train_loss": math.nan, "val_loss": math.nan, "wall_s": 0.0}
    if (out / "checkpoint" / "state.json").exists():
        state = {**state, **_resume(out / "checkpoint", model, optimizer)}
    train_index, val_index = split_states(data, cfg)
    x, y = tensors(data, cfg, train_index)
    vx, vy = tensors(data, cfg, val_index)
    writer = _writer(out) if ranks.is_main else None
    bar = tqdm(total=cfg.epochs, initial=state["epoch"], disable=not progress, unit="epoch", desc=cfg.arch)
    while state["epoch"] < cfg.epochs:
        start_s = time.perf_counter()
        order = torch.randperm(len(x), generator=torch.Generator().manual_seed(cfg.seed * 1000 + state["epoch"]))
        losses = []
        for start in range(0, len(order) - cfg.batch + 1, cfg.batch):
            batch = order[start : start + cfg.batch]
            mine = batch[ranks.rank :: ranks.world_size]
            losses.append(update(model, optimizer, x[mine], y[mine], ranks))
            state["updates"] += 1
        state["epoch"] += 1
        state["train_loss"] = float(np.mean(losses)) if losses else math.nan
        state["val_loss"] = held_out_loss(model, vx, vy)
        state["wall_s"] += time.perf_counter() - start_s
        if ranks.is_main:
            writer.add_scalar("loss/train", state["train_loss"], state["epoch"])
            writer.add_scalar("loss/val", state["val_loss"], state["epoch"])
            _checkpoint(out, model, optimizer, state)
        bar.update()
        bar.set_postfix(train=f"{state['train_loss']:.4f}", val=f"{state['val_loss']:.4f}")
    bar.close()
    if ranks.is_main:
        writer.close()
        save_predictor(out, model, extra={"epochs": state["epoch"], "updates": state["updates"],
                                          "val_loss": state["val_loss"], "seed": cfg.seed,
                                          "wall_s": round(state["wall_s"], 1)})
    return state


def masked_bce(logits: torch.Tensor, y: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """The cross-entropy summed over the cells with a target (not NaN), and their count."""
    mask = torch.isfinite(y)
    loss = F.binary_cross_entropy_with_logits(logits, torch.where(mask, y, 0.0), weight=mask.to(logits.dtype),
                                              reduction="sum")
    return loss, mask.sum().to(torch.float64)


def update(model: torch.nn.Module, optimizer: torch.optim.Optimizer, x: torch.Tensor, y: torch.Tensor,
           ranks: Ranks) -> float:
    """One step on this rank's share ``x, y`` of a batch; the ranks average their gradients, so the step is the
    one of the union batch's mean loss per cell with a target. Returns that mean."""
    optimizer.zero_grad()
    loss, count = masked_bce(model(x.float()), y.float())
    cells = max(ranks.all_reduce_sum(count).item(), 1.0)
    (loss * ranks.world_size / cells).backward()
    ranks.average_gradients(list(model.parameters()))
    optimizer.step()
    return ranks.all_reduce_sum(loss.detach().clone()).item() / cells


def held_out_loss(model: GainUNet, x: torch.Tensor, y: torch.Tensor, batch: int = 64) -> float:
    """The mean cross-entropy per cell with a target over held-out states (nan if none)."""
    total, cells = 0.0, 0.0
    with torch.no_grad():
        for start in range(0, len(x), batch):
            loss, count = masked_bce(model(x[start : start + batch].float()), y[start : start + batch].float())
            total, cells = total + loss.item(), cells + count.item()
    return total / cells if cells else math.nan


def _writer(out: Path):
    from torch.utils.tensorboard import SummaryWriter

    return SummaryWriter(str(out / "tb"))


def _checkpoint(out: Path, model: GainUNet, optimizer: torch.optim.Optimizer, state: dict) -> None:
    """The latest epoch's checkpoint, written beside the old one and renamed over it in one step."""
    tmp = out / ".checkpoint-new"
    shutil.rmtree(tmp, ignore_errors=True)
    save_predictor(tmp, model)
    tensors_, meta = split_optimizer(optimizer.state_dict())
    atomic_write(tmp / "optimizer.safetensors", lambda p: save_file(tensors_, str(p)))
    atomic_write_json(tmp / "optimizer.json", meta)
    atomic_write_json(tmp / "state.json", state)
    old = out / "checkpoint"
    if old.exists():
        old.rename(out / ".checkpoint-old")
    tmp.rename(old)
    shutil.rmtree(out / ".checkpoint-old", ignore_errors=True)


def _resume(path: Path, model: GainUNet, optimizer: torch.optim.Optimizer) -> dict:
    saved, _ = load_predictor(path)
    model.load_state_dict(saved.state_dict())
    model.train()
    meta = json.loads((path / "optimizer.json").read_text())
    optimizer.load_state_dict(join_optimizer(load_file(str(path / "optimizer.safetensors")), meta))
    return json.loads((path / "state.json").read_text())
