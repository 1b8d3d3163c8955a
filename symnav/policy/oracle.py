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
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from symnav.errors import SymnavError
from symnav.planning import DistanceField, PlannerConfig
from symnav.policy.base import GRID, Cell, DecisionContext, GroundTruth
from symnav.sim.seen import NO_MASK, full_turn_view


@dataclass(frozen=True)
class OracleScores:
    """``scores`` (256,) float64: -inf where the cell's centre is unreachable; ``field`` the agent's field."""

    scores: np.ndarray
    field: DistanceField | None


def carry(xy: np.ndarray, source: np.ndarray, target: np.ndarray) -> np.ndarray:
    """Points (N, 2) placed relative to pose ``source`` carried over to pose ``target``: from the map frame to the
    world with ``(pose estimate, true pose)`` (where the agent reaches a map cell through its estimate), back
    with ``(true pose, pose estimate)``."""
    angle = target[2] - source[2]
    c, s = math.cos(angle), math.sin(angle)
    d = xy - source[:2]
    return np.stack([target[0] + c * d[:, 0] - s * d[:, 1], target[1] + s * d[:, 0] + c * d[:, 1]], axis=1)


@dataclass(eq=False)
class OracleScorer:
    """The oracle's scores of the 256 goal cells at a decision (module docstring)."""

    planner: PlannerConfig = field(default_factory=PlannerConfig)
    turn_cost_m: float = 9.0
    rays: int = 360

    def score(self, ctx: DecisionContext) -> OracleScores:
        from symnav.policy.teachers import agent_field

        truth = _truth(ctx)
        cells = [ctx.goal_cell(a) for a in range(GRID * GRID)]
        field_ = agent_field(ctx, [cells[0], cells[-1]], self.planner)
        path_m = np.array([math.inf if field_ is None else field_.metres(c) for c in cells])
        reachable = np.isfinite(path_m)
        scores = np.full(GRID * GRID, -np.inf)
        if reachable.any():
            centres = (np.array(cells, dtype=np.float64)[reachable] + 0.5) * self.planner.res
            world = carry(centres[:, ::-1], ctx.pose, truth.pose)  # (row, col) -> (x, y)
            gain = full_turn_view(
                truth.obstacle, truth.seen, truth.res, world[:, 0].copy(), world[:, 1].copy(),
                truth.near_m, truth.range_m, self.rays, NO_MASK,
            )  # fmt: skip
            scores[reachable] = gain / (path_m[reachable] + self.turn_cost_m)
        return OracleScores(scores, field_)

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


def _truth(ctx: DecisionContext) -> GroundTruth:
    if ctx.truth is None:
        raise SymnavError("the oracle sees the true floor, and this decision came without it; run it through "
                          "symnav's own episodes (explore, evaluate, imitate), which pass the ground truth.")
    return ctx.truth
