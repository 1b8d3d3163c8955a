"""A label on the goal grid: a target map cell as the goal-grid cell a student should pick (docs/training.md,
"Imitation").

A target inside the local window is labelled with the grid cell that holds it; a target outside it with the
window cell where the planned path to it (the planner's distance field from the agent over the agent's own map)
leaves the window, or, with no such path, where the straight line to it does (:func:`window_action`). The
teachers (:mod:`symnav.policy.teachers`) and the oracle's scores (:mod:`symnav.policy.oracle`) both label so.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from symnav.planning import DistanceField, PlannerConfig, Window, build_costmap, distance_field
from symnav.planning.costmap import LETHAL
from symnav.policy.base import GRID, Cell, DecisionContext, grid_step

FRONTIER_TEMPERATURE = 1.0  # goal-grid cells


@dataclass(frozen=True)
class Label:
    """A teacher's label of one decision: ``action`` (16 row + col) and ``logits`` (256,) float32."""

    action: int
    logits: np.ndarray


def agent_field(
    ctx: DecisionContext, cells: list[Cell], planner: PlannerConfig, limit_m: float = math.inf
) -> DistanceField | None:
    """The planner's distance field from the agent over its own map, on the window around the agent and
    ``cells`` grown by the planner's crop margin, marched no farther than ``limit_m``; None where the agent's own
    cell is walled in."""
    margin = int(round(planner.crop_margin_m / planner.res))
    window = Window.around([ctx.agent_cell, *cells], margin, ctx.maps.shape[1:])
    position = (ctx.pose[1] / planner.res, ctx.pose[0] / planner.res)
    costmap = build_costmap(ctx.maps[0], window, planner, clear_around=position)
    if costmap.classes[window.local(ctx.agent_cell)] == LETHAL:
        return None
    return distance_field(costmap, ctx.agent_cell, limit_m / planner.res)


def window_cell(ctx: DecisionContext, cell: Cell) -> int | None:
    """The goal-grid action whose cell holds map cell ``cell``, or None outside the local window."""
    i, j = cell[0] - ctx.window_origin[0], cell[1] - ctx.window_origin[1]
    if not (0 <= i < ctx.local_size and 0 <= j < ctx.local_size):
        return None
    step = grid_step(ctx.local_size)
    return GRID * min(i // step, GRID - 1) + min(j // step, GRID - 1)


def window_action(
    ctx: DecisionContext, target: Cell, planner: PlannerConfig, field_: DistanceField | None = None
) -> int:
    """The label of ``target`` (map cell): its own grid cell inside the window; outside, the cell where the
    planned path to it (:func:`agent_field`, or ``field_`` where the caller has one holding the window and the
    target) leaves the window, or where the straight line from the agent does."""
    inside = window_cell(ctx, target)
    if inside is not None:
        return inside
    (i0, j0), g = ctx.window_origin, ctx.local_size
    if field_ is None:
        field_ = agent_field(ctx, [target, (max(i0, 0), max(j0, 0)), (i0 + g - 1, j0 + g - 1)], planner)
    path = np.zeros((0, 2), dtype=np.int64) if field_ is None else field_.path_from(target)[::-1]
    for k in range(1, len(path)):
        if window_cell(ctx, (int(path[k, 0]), int(path[k, 1]))) is None:
            return window_cell(ctx, (int(path[k - 1, 0]), int(path[k - 1, 1])))
    return window_cell(ctx, line_exit(ctx.agent_cell, target, ctx.window_origin, ctx.local_size))


def line_exit(agent: Cell, target: Cell, origin: Cell, size: int) -> Cell:
    """The cell where the straight line from ``agent`` to ``target`` leaves the ``size`` x ``size`` window whose
    cell (0, 0) is map cell ``origin`` (the agent inside it), or ``target`` inside it: ``agent + s (target -
    agent)`` floored, ``s`` the largest in [0, 1] that keeps it inside. In exact fractions: in floats ``s (target -
    agent)`` can round past the window's edge (119 / 175 * 175 > 119, the soak run's one crash)."""
    (ai, aj), (di, dj) = agent, (target[0] - agent[0], target[1] - agent[1])

    def reach(a: int, d: int, low: int) -> Fraction:
        return Fraction(low + size - 1 - a, d) if d > 0 else Fraction(low - a, d) if d < 0 else Fraction(1)

    s = min(Fraction(1), reach(ai, di, origin[0]), reach(aj, dj, origin[1]))
    return ai + math.floor(s * di), aj + math.floor(s * dj)


def grid_distance_logits(action: int, temperature: float = FRONTIER_TEMPERATURE) -> np.ndarray:
    """Logits falling off with the grid distance from ``action``: ``-d / temperature``."""
    rows, cols = np.divmod(np.arange(GRID * GRID), GRID)
    row, col = divmod(action, GRID)
    return (-np.hypot(rows - row, cols - col) / temperature).astype(np.float32)
