"""The paper's Table 1 as numbers: how far each actor is from equivariant and each critic from invariant (Sec. 3.3).

Table 1 ticks the symmetries of the ideal global policy: the actor's goal map equivariant to translation and
rotation of the state, the critic's value invariant to rotation and not to translation. Sec. 3.4 and 3.5 build
S-ANS to have them (p4 convolutions, blur pooling, SGPP). Here they are measured on evaluation states ``s_i``
(``i = 1 .. N``, each ``(8, G, G)``) for a transform ``g`` that acts on the state and on the 16 x 16 goal grid:

- actor change: ``1/N sum_i TV(pi(g s_i), g pi(s_i))`` with the total-variation distance
  ``TV(p, q) = 1/2 sum_cells |p - q|`` between goal distributions (softmax of the logits on the 16 x 16 grid),
  ``g pi(s)`` renormalised to sum 1 after the transform. 0: equivariant on these states; 1: disjoint supports.
- critic change: ``(1/N sum_i |V(g s_i) - V(s_i)|) / (1/N sum_i |V(s_i)|)``. 0: invariant.

The transforms (``TRANSFORMS``), the same for the state, the frontier mask of ``fbe-rl`` and the goal grid:

- ``rot90``: ``torch.rot90`` by a quarter turn of the last two dims (``symnav.nn.rotate_planar``, the convention
  the p4 layers are exact for). The ideal actor has actor change 0, the ideal critic critic change 0.
- ``rotate``: rotation by ``degrees`` about the centre, resampled bilinearly with zeros outside (the convention
  of ``symnav.eval.invariance.rotate_states``; the frontier mask nearest-neighbour); the goal distribution is
  resampled the same way as a 16 x 16 image, so the mass rotated out of the grid is lost before renormalising.
  At 90 degrees it equals ``rot90`` up to round-off. The ideal figures are as for ``rot90``.
- ``shift``: translation by one goal cell (``G / 16`` pixels, one cell of the goal grid) along ``+x`` (toward
  larger column indices), zeros shifted in (not circular), the goal distribution renormalised. The ideal actor
  has actor change 0 (up to the border); the ideal critic a critic change well above 0 (not invariant).

For ``rotate`` and ``shift``, ``g pi(s)`` is zero on the cells that come in from outside, so even an actor that is
equivariant inside the grid scores the mass ``pi(g s)`` puts there (about 1/16 under ``shift`` for a near-uniform
policy): compare networks with each other rather than with 0.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Mapping, Sequence

import torch
import torch.nn.functional as F

from symnav.errors import SymnavError
from symnav.policy.base import GRID as GOAL_GRID
from symnav.policy.networks import GlobalPolicyNet

TRANSFORMS = ("rot90", "rotate", "shift")


def transform_maps(x: torch.Tensor, transform: str, degrees: float = 30.0, mode: str = "bilinear") -> torch.Tensor:
    """Apply ``transform`` (module doc) to float maps ``(B, C, H, W)``; ``mode`` of the ``rotate`` resampling.

    The shift is ``W / 16`` pixels, one goal cell for a state and one cell for the 16 x 16 goal grid itself.
    """
    if transform == "rot90":
        return torch.rot90(x, 1, dims=(-2, -1))
    if transform == "rotate":
        angle = math.radians(degrees)
        cos, sin = math.cos(angle), math.sin(angle)
        # as in rotate_states: affine_grid maps output (x, y) to the input point theta @ (x, y, 1), turning as rot90
        theta = torch.tensor([[[cos, -sin, 0.0], [sin, cos, 0.0]]], dtype=x.dtype, device=x.device)
        grid = F.affine_grid(theta.expand(len(x), 2, 3), list(x.shape), align_corners=False)
        return F.grid_sample(x, grid, mode=mode, padding_mode="zeros", align_corners=False)
    if transform == "shift":
        cells = x.shape[-1] // GOAL_GRID
        return F.pad(x[..., :-cells], (cells, 0))
    raise SymnavError(f"symmetry transform '{transform}' is unknown; use one of {TRANSFORMS}.")


@torch.no_grad()
def symmetry_changes(model: GlobalPolicyNet, states: torch.Tensor, frontiers: torch.Tensor | None = None,
                     transforms: Sequence[str] = TRANSFORMS, degrees: float = 30.0, float64: bool = False,
                     batch_size: int = 32) -> dict[str, dict[str, float]]:
    """Actor and critic change of ``model`` under each transform (module doc; the paper's Table 1, Sec. 3.3).

    ``states``: ``(N, 8, G, G)``; ``frontiers``: the local frontier masks ``(N, G, G)`` that ``fbe-rl`` needs
    (transformed with the states, rotated nearest-neighbour); ``degrees``: the angle of ``rotate``. Runs a copy
    of the model (in float64 if ``float64``) on its device in batches of ``batch_size`` states. Returns
    ``{transform: {"actor_change": float, "critic_change": float}}``.
    """
    if len(states) == 0 or (frontiers is not None and frontiers.shape != (len(states), *states.shape[-2:])):
        raise SymnavError(f"symmetry analysis needs N >= 1 states (N, 8, G, G) and frontiers (N, G, G), got "
                          f"{tuple(states.shape)} and {None if frontiers is None else tuple(frontiers.shape)}.")
    model = copy.deepcopy(model).eval()
    if float64:
        model.double()
    weight = next(model.parameters())
    tv_sum = {name: 0.0 for name in transforms}
    value_change_sum = {name: 0.0 for name in transforms}
    value_sum = 0.0
    for start in range(0, len(states), batch_size):
        state = states[start:start + batch_size].to(weight)
        frontier = None if frontiers is None else frontiers[start:start + batch_size].to(weight)
        logits, value = model(state, frontier)
        goals = torch.softmax(logits, dim=1).reshape(-1, 1, GOAL_GRID, GOAL_GRID)
        value_sum += value.abs().sum().item()
        for name in transforms:
            moved_frontier = (None if frontier is None
                              else transform_maps(frontier[:, None], name, degrees, "nearest")[:, 0])
            moved_logits, moved_value = model(transform_maps(state, name, degrees), moved_frontier)
            moved_goals = transform_maps(goals, name, degrees).flatten(1)
            moved_goals = moved_goals / moved_goals.sum(dim=1, keepdim=True)
            tv_sum[name] += 0.5 * (torch.softmax(moved_logits, dim=1) - moved_goals).abs().sum().item()
            value_change_sum[name] += (moved_value - value).abs().sum().item()
    return {name: {"actor_change": tv_sum[name] / len(states), "critic_change": value_change_sum[name] / value_sum}
            for name in transforms}


def symmetry_table(models: Mapping[str, GlobalPolicyNet], states: torch.Tensor, frontiers: torch.Tensor | None = None,
                   transforms: Sequence[str] = TRANSFORMS, degrees: float = 30.0, float64: bool = False,
                   batch_size: int = 32) -> dict[str, dict[str, dict[str, float]]]:
    """Table 1 as numbers: ``{name: symmetry_changes(model, ...)}`` for every network of ``models``, on the same
    states (and frontiers, which only ``fbe-rl`` reads)."""
    return {name: symmetry_changes(model, states, frontiers, transforms, degrees, float64, batch_size)
            for name, model in models.items()}
