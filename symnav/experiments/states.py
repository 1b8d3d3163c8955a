"""Policy states sampled from evaluation episodes, the inputs of the critic and symmetry analyses (docs/design.md,
"Evaluation", Table 3).

An evaluation episode is deterministic given its run and index (:func:`symnav.eval.evaluate.replay`), so re-running
it through :class:`RecordingPolicy` yields exactly the states that policy saw when it was evaluated.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch
from safetensors.torch import load_file, save_file

from symnav.eval.evaluate import EvalConfig, replay
from symnav.io import atomic_write
from symnav.planning import NavStatus
from symnav.policy import GlobalPolicy, make_policy
from symnav.policy.base import Cell, DecisionContext


class RecordingPolicy(GlobalPolicy):
    """``inner`` unchanged, keeping the (8, G, G) state and the local frontier map of every global decision."""

    def __init__(self, inner: GlobalPolicy):
        self.inner, self.name = inner, inner.name
        self.states: list[np.ndarray] = []
        self.frontiers: list[np.ndarray] = []

    def reset(self, rng: np.random.Generator) -> None:
        self.inner.reset(rng)

    def decide(self, ctx: DecisionContext) -> Cell:
        self.states.append(ctx.state.copy())
        self.frontiers.append(ctx.frontier.astype(np.uint8))
        return self.inner.decide(ctx)

    def retarget(self, ctx: DecisionContext, status: NavStatus) -> Cell | None:
        return self.inner.retarget(ctx, status)


def sample_states(cfg: EvalConfig, indices: list[int], count: int) -> dict[str, torch.Tensor]:
    """``count`` decision states (and frontier maps), evenly spaced over the decisions of episodes ``indices`` of
    run 0 of evaluation ``cfg``: ``{"states": (N, 8, G, G) float32, "frontiers": (N, G, G) uint8}``."""
    recorder = RecordingPolicy(make_policy(cfg.policy, checkpoint=cfg.checkpoint))
    for index in indices:
        replay(cfg, 0, index, recorder)
    picks = np.unique(np.linspace(0, len(recorder.states) - 1, count).round().astype(int))
    return {
        "states": torch.from_numpy(np.stack([recorder.states[i] for i in picks])),
        "frontiers": torch.from_numpy(np.stack([recorder.frontiers[i] for i in picks])),
    }


def write_states(path: Path, tensors: dict[str, torch.Tensor]) -> Path:
    """Save :func:`sample_states`' tensors as the safetensors file ``path`` (atomically; what ``symnav
    invariance --states`` reads)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    return atomic_write(path, lambda tmp: save_file(tensors, str(tmp)))


def cached_states(path: Path, cfg: EvalConfig, indices: list[int], count: int) -> dict[str, torch.Tensor]:
    """:func:`sample_states`, kept in the safetensors file ``path`` (computed only if the file is missing)."""
    if not path.is_file():
        write_states(path, sample_states(cfg, indices, count))
    return load_file(str(path))
