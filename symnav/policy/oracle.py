"""The oracle's scores: a privileged goal picker that sees the true floor, the teacher of imitation and an upper
reference row in every table, never a baseline (docs/training.md, "Imitation"; Learning by Cheating, Chen et al. 2019).

It scores each cell of the 16 x 16 goal grid whose centre the agent's own map can reach (the planner's distance
field from the agent, unknown space passable as the navigator plans): the ground-truth area not yet seen that a
full turn at the cell's centre would see, over the path length plus a turn cost,

    score = unseen_m2(viewpoint) / (path_m + turn_cost_m).

The view is :func:`symnav.sim.seen.full_turn_view`: 2-D ray casting on the true floor, ``rays`` rays of a full
turn, each seeing the floor from the camera's nearest floor row (``truth.near_m``, 1.26 m for the default camera)
out to the vision range (3.25 m), and the first wall it hits within that range, as the seen grid counts them.
A full look is 36 turn steps of 10 degrees, the time of 9 m of travel at 0.25 m a step, hence ``turn_cost_m``
9 m: with 1 m it creeps to a neighbouring cell at every decision. A map cell is a place of the world only
through the pose estimate, so each viewpoint is placed where the cell lies relative to the *current* pose
estimate, carried over to the true pose:
the agent will reach the cell through that estimate. The goal is the best cell (ties: the lowest action). When
no cell scores above zero, the fallback target is the nearest navigable cell of the true floor not yet seen.

``scope="map"`` (the ``oracle-map`` teacher and policy; results/val/NOTES.md, "The teachers measured") also scores
viewpoints beyond the window, over the whole agent map: the lattice of the goal grid's spacing (15 cells, 0.75 m)
on which the window's goal-cell centres lie, keeping the points outside the window that the agent's field over
the map reaches and whose carried-over place is navigable true floor. The best of them that beats every window
cell (and scores above zero) is :attr:`OracleScores.beyond`: its label is the window cell where the planned path
to it leaves the window (:func:`~symnav.policy.labels.window_action`), and that cell's score becomes the far
viewpoint's, the other window cells keeping their own. The search is exact but bounded: a full turn sees only
cells within the vision range, so the not-yet-seen cells of the true floor and its walls in the square of that
half-width (an integral image) bound a viewpoint's area; points whose bound over the straight-line distance plus
the turn cost cannot beat the best window cell are dropped before the distance field (which stops at the
farthest cost that could still win), and the rest are ray cast best bound first, in chunks, until no remaining
bound beats the best score found.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal, get_args

import numpy as np
from scipy import ndimage

from symnav.errors import SymnavError
from symnav.planning import DistanceField, PlannerConfig
from symnav.policy.base import GRID, Cell, DecisionContext, GroundTruth, carry, grid_step
from symnav.policy.labels import agent_field, window_action
from symnav.sim.seen import NO_MASK, full_turn_view

Scope = Literal["window", "map"]  # the viewpoints scored: the 256 goal cells, or also a lattice over the whole map
CHUNK = 32  # lattice viewpoints ray cast at a time, best bound first


@dataclass(frozen=True)
class Viewpoint:
    """A lattice viewpoint beyond the window: its map ``cell``, its ``score`` and its label ``action`` (the window
    cell where the planned path to it leaves the window)."""

    cell: Cell
    score: float
    action: int


@dataclass(frozen=True)
class OracleScores:
    """``scores`` (256,) float64: -inf where the cell's centre is unreachable; ``field`` the agent's field;
    ``beyond`` (scope ``map``) the best viewpoint outside the window where it beats every window cell."""

    scores: np.ndarray
    field: DistanceField | None
    beyond: Viewpoint | None = None


@dataclass(eq=False)
class OracleScorer:
    """The oracle's scores of the 256 goal cells at a decision, and with ``scope="map"`` the best viewpoint beyond
    the window (module docstring)."""

    planner: PlannerConfig = field(default_factory=PlannerConfig)
    turn_cost_m: float = 9.0
    rays: int = 360
    scope: Scope = "window"

    def __post_init__(self) -> None:
        if self.scope not in get_args(Scope):
            raise SymnavError(f"unknown oracle scope '{self.scope}'; choose one of: {', '.join(get_args(Scope))}.")

    def score(self, ctx: DecisionContext) -> OracleScores:
        truth = _truth(ctx)
        cells = [ctx.goal_cell(a) for a in range(GRID * GRID)]
        field_ = agent_field(ctx, [cells[0], cells[-1]], self.planner)
        path_m = np.array([math.inf if field_ is None else field_.metres(c) for c in cells])
        reachable = np.isfinite(path_m)
        scores = np.full(GRID * GRID, -np.inf)
        if reachable.any():
            gain = self._gain(truth, self._world(ctx, truth, np.array(cells)[reachable]))
            scores[reachable] = gain / (path_m[reachable] + self.turn_cost_m)
        beyond = None
        if self.scope == "map" and field_ is not None:
            beyond = self._beyond(ctx, truth, max(float(scores.max()), 0.0))
        return OracleScores(scores, field_, beyond)

    def _world(self, ctx: DecisionContext, truth: GroundTruth, cells: np.ndarray) -> np.ndarray:
        """The true-floor places (N, 2) x, y of map cells (N, 2) i, j: their centres carried to the true pose."""
        centres = (cells.astype(np.float64) + 0.5) * self.planner.res
        return carry(centres[:, ::-1], ctx.pose, truth.pose)

    def _gain(self, truth: GroundTruth, world: np.ndarray) -> np.ndarray:
        """The area (m2) not yet seen that a full turn at each place (N, 2) x, y would see."""
        return full_turn_view(
            truth.obstacle, truth.seen, truth.res, world[:, 0].copy(), world[:, 1].copy(),
            truth.near_m, truth.range_m, self.rays, NO_MASK,
        )  # fmt: skip

    def _beyond(self, ctx: DecisionContext, truth: GroundTruth, best: float) -> Viewpoint | None:
        """The best lattice viewpoint outside the window if it scores above ``best`` (module docstring)."""
        lattice = self._lattice(ctx)
        world = self._world(ctx, truth, lattice)
        i, j = np.floor(world[:, 1] / truth.res).astype(np.int64), np.floor(world[:, 0] / truth.res).astype(np.int64)
        h, w = truth.obstacle.shape
        inside = (i >= 0) & (i < h) & (j >= 0) & (j < w)
        on_floor = np.zeros(len(lattice), dtype=bool)
        on_floor[inside] = truth.navigable[i[inside], j[inside]]
        lattice, world, i, j = lattice[on_floor], world[on_floor], i[on_floor], j[on_floor]
        bound = _area_bound(truth, i, j)
        straight_m = np.hypot(*((lattice + 0.5) * self.planner.res - ctx.pose[1::-1]).T)
        keep = bound / (straight_m + self.turn_cost_m) > best
        if not keep.any():
            return None
        lattice, world, bound = lattice[keep], world[keep], bound[keep]
        limit_m = bound.max() / best - self.turn_cost_m if best > 0.0 else math.inf
        (i0, j0), g = ctx.window_origin, ctx.local_size
        corners = [(max(i0, 0), max(j0, 0)), (i0 + g - 1, j0 + g - 1)]
        field_ = agent_field(ctx, [*corners, *map(tuple, lattice)], self.planner, limit_m)
        if field_ is None:
            return None
        path_m = np.array([field_.metres((int(a), int(b))) for a, b in lattice])
        upper = bound / (path_m + self.turn_cost_m)  # 0 where unreachable (inf path)
        order = np.argsort(-upper, kind="stable")
        target = None
        for start in range(0, len(order), CHUNK):
            chunk = order[start : start + CHUNK]
            if upper[chunk[0]] <= best:
                break
            scores = self._gain(truth, world[chunk]) / (path_m[chunk] + self.turn_cost_m)
            k = int(np.argmax(scores))
            if scores[k] > best:
                best, target = float(scores[k]), (int(lattice[chunk[k], 0]), int(lattice[chunk[k], 1]))
        if target is None:
            return None
        return Viewpoint(target, best, window_action(ctx, target, self.planner, field_))

    def _lattice(self, ctx: DecisionContext) -> np.ndarray:
        """The map cells (N, 2) of the goal grid's lattice over the whole map, outside the local window."""
        step, size = grid_step(ctx.local_size), ctx.map_size
        (i0, j0), g = ctx.window_origin, ctx.local_size
        rows = np.arange((i0 + step // 2) % step, size, step)
        cols = np.arange((j0 + step // 2) % step, size, step)
        ii, jj = (a.ravel() for a in np.meshgrid(rows, cols, indexing="ij"))
        outside = (ii < i0) | (ii >= i0 + g) | (jj < j0) | (jj >= j0 + g)
        return np.stack([ii[outside], jj[outside]], axis=1)

    def fallback_target(self, ctx: DecisionContext) -> Cell:
        """The map cell of the nearest navigable true-floor cell not yet seen (the agent's cell if none is left)."""
        truth = _truth(ctx)
        left = np.argwhere(truth.navigable & ~truth.seen)
        if len(left) == 0:
            return ctx.agent_cell
        centres = (left[:, ::-1] + 0.5) * truth.res  # (x, y)
        nearest = centres[np.argmin(np.hypot(*(centres - truth.pose[:2]).T))]
        x, y = carry(nearest[None], truth.pose, ctx.pose)[0]
        size = ctx.map_size
        i, j = int(math.floor(y / self.planner.res)), int(math.floor(x / self.planner.res))
        return min(max(i, 0), size - 1), min(max(j, 0), size - 1)


def _area_bound(truth: GroundTruth, i: np.ndarray, j: np.ndarray) -> np.ndarray:
    """An upper bound (m2) of what a full turn at scene cells (i, j) of the floor sees not yet seen: the cells not
    in ``truth.seen`` within the square of the vision range's half-width that are free or touch a free cell (a ray
    cast from the floor crosses free cells and stops at the first obstacle cell, which touches the last of them)."""
    visible = ndimage.binary_dilation(~truth.obstacle, np.ones((3, 3), bool)) & ~truth.seen
    table = np.zeros((visible.shape[0] + 1, visible.shape[1] + 1), dtype=np.int64)
    table[1:, 1:] = visible.cumsum(axis=0).cumsum(axis=1)
    r = int(math.ceil(truth.range_m / truth.res)) + 1
    top, left = np.clip(i - r, 0, visible.shape[0]), np.clip(j - r, 0, visible.shape[1])
    bottom, right = np.clip(i + r + 1, 0, visible.shape[0]), np.clip(j + r + 1, 0, visible.shape[1])
    count = table[bottom, right] - table[top, right] - table[bottom, left] + table[top, left]
    return count * truth.res**2


def _truth(ctx: DecisionContext) -> GroundTruth:
    if ctx.truth is None:
        raise SymnavError("the oracle sees the true floor, and this decision came without it; run it through "
                          "symnav's own episodes (explore, evaluate, imitate), which pass the ground truth.")
    return ctx.truth
