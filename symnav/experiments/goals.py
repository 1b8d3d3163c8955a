"""What each actor learned to choose: its goal distributions over evaluation states (docs/training.md, "Settings").

The paper's argument for S-ANS is that an equivariant actor learns where to go from less data (Sec. 1, 3.3). These
figures say whether a trained actor has learned the first thing an explorer needs, not to send the agent where it
has already been, and whether its choice depends on the state at all. For goal distributions ``pi(s_i)`` on the
16 x 16 grid over ``N`` states:

- ``entropy``: mean entropy in nats (uniform: ``ln 256 = 5.55``);
- ``mass_explored``: mean probability on goal cells whose window pixels are more than half explored, beside
  ``share_explored``, the mean share of such cells (what a uniform actor would put there);
- ``state_tv``: mean total-variation distance between the distributions of two different states (0: the same
  goals whatever the state);
- ``favourite``: mean probability of the cell that is most likely on average (a fixed preference, whatever the
  state, shows as a large value).
"""

from __future__ import annotations

from collections.abc import Mapping

import torch

from symnav.errors import SymnavError
from symnav.policy.base import GRID
from symnav.policy.networks import GlobalPolicyNet

EXPLORED_CHANNEL = 1  # the local explored map (docs/design.md, "Global policy")


def cell_fraction(channel: torch.Tensor) -> torch.Tensor:
    """Mean of a local map ``(N, G, G)`` over each goal cell of the 16 x 16 grid: ``(N, 256)``, row-major."""
    n, size = channel.shape[0], channel.shape[-1]
    cell = size // GRID
    return channel.reshape(n, GRID, cell, GRID, cell).mean((2, 4)).reshape(n, GRID * GRID)


@torch.no_grad()
def goal_statistics(model: GlobalPolicyNet, states: torch.Tensor,
                    frontiers: torch.Tensor | None = None) -> dict[str, float]:
    """The figures of the module doc for ``model`` on ``states`` ``(N, 8, G, G)`` (and the frontier masks
    ``(N, G, G)`` that ``fbe-rl`` reads)."""
    if len(states) < 2:
        raise SymnavError(f"goal statistics need at least 2 states, got {len(states)}; sample more states.")
    logits, _ = model.eval()(states, frontiers if model.masks_frontiers else None)
    p = torch.softmax(logits.double(), dim=1)
    explored = cell_fraction(states[:, EXPLORED_CHANNEL].double()) > 0.5
    entropy = -(p * torch.log(p.clamp_min(1e-300))).sum(1)
    tv = 0.5 * torch.cdist(p, p, p=1)
    n = len(p)
    return {
        "entropy": entropy.mean().item(),
        "mass_explored": (p * explored).sum(1).mean().item(),
        "share_explored": explored.double().mean().item(),
        "state_tv": (tv.sum() / (n * (n - 1))).item(),
        "favourite": p[:, p.mean(0).argmax()].mean().item(),
    }


def goal_table(models: Mapping[str, GlobalPolicyNet], states: torch.Tensor,
               frontiers: torch.Tensor | None = None) -> dict[str, dict[str, float]]:
    """``{name: goal_statistics(model, states, frontiers)}`` for every network of ``models``, on the same states."""
    return {name: goal_statistics(model, states, frontiers) for name, model in models.items()}
