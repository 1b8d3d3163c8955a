"""Teachers for imitation: the goal a stronger explorer would pick, as a label on the student's goal grid
(docs/training.md, "Imitation").

A teacher's :meth:`Teacher.label` of a decision is a :class:`Label`: the hard label, the action ``16 row + col``
of the teacher's target, and ``logits`` over all 256 goal cells (a soft label is ``softmax(logits)``), so that
every output row of a student's actor gets a target from every sample.

- A target inside the local window is labelled with the grid cell that holds it; a target outside it with the
  window cell where the planned path to it (the planner's distance field from the agent over the agent's own map)
  leaves the window, or, with no such path, where the straight line to it does (:func:`window_action`).
- ``frontier``: the target of the classical nearest-frontier explorer from where the agent stands, a target it
  was sent to in vain being barred (:meth:`~symnav.policy.classical.NearestFrontierPolicy.teacher_target`); its
  logits fall off with the grid distance from the hard label, ``-d / FRONTIER_TEMPERATURE`` cells.
- ``oracle``: the privileged :class:`~symnav.policy.oracle.OracleScorer` (it sees the true floor through
  :class:`~symnav.policy.base.GroundTruth`); its logits are its scores over ``ORACLE_TEMPERATURE`` times the
  best score, ``-inf`` on cells the agent's map cannot reach.
- ``oracle-map``: the oracle that also scores viewpoints over the whole agent map (``scope="map"``): when one
  beyond the window beats every window cell, the label is the cell where the path to it leaves the window, and
  that cell's logit is taken from the far viewpoint's score, the others keeping the window oracle's.

:class:`TeacherPolicy` runs a teacher's labels as a global policy: the policies ``oracle`` and ``oracle-map``
(privileged: upper reference rows, never baselines) and ``frontier-labels`` (what a student can copy of
``frontier``).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from fractions import Fraction
from typing import TYPE_CHECKING

import numpy as np

from symnav.errors import SymnavError
from symnav.planning import DistanceField, NavStatus, PlannerConfig, Window, build_costmap, distance_field
from symnav.planning.costmap import LETHAL
from symnav.policy.base import GRID, Cell, DecisionContext, GlobalPolicy, grid_step

if TYPE_CHECKING:
    from symnav.policy.oracle import Scope

TEACHERS = ("frontier", "oracle", "oracle-map")
FRONTIER_TEMPERATURE = 1.0  # goal-grid cells
ARRIVED_M = 0.75  # the agent is where a label sent it within one goal-grid cell (15 cells of 5 cm)
ORACLE_TEMPERATURE = 0.1  # a fraction of the best score: a cell 10% below the best gets e^-1 of its weight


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
    agent)`` can round past the window's edge (119 / 175 * 175 > 119, the soak run's crash of issue 19)."""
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


class Teacher:
    """Labels decisions of one episode; call :meth:`reset` at each episode start."""

    name = ""
    privileged = False  # needs ``ctx.truth``

    def reset(self, rng: np.random.Generator) -> None:
        """Start an episode; ``rng`` is the teacher's only source of randomness."""

    def label(self, ctx: DecisionContext) -> Label:
        raise NotImplementedError


@dataclass(eq=False)
class FrontierTeacher(Teacher):
    """The nearest-frontier explorer's target as a label (it keeps its own goal between decisions)."""

    name = "frontier"
    planner: PlannerConfig = field(default_factory=PlannerConfig)

    def __post_init__(self) -> None:
        from symnav.policy.classical import NearestFrontierPolicy

        self.explorer = NearestFrontierPolicy(planner=self.planner)

    def reset(self, rng: np.random.Generator) -> None:
        self.explorer.reset(rng)
        self._sent: Cell | None = None  # the goal cell the last label sent the agent to

    def label(self, ctx: DecisionContext) -> Label:
        arrived = self._sent is not None and math.dist(ctx.agent_cell, self._sent) * self.planner.res <= ARRIVED_M
        target = self.explorer.teacher_target(ctx, arrived)
        action = window_action(ctx, target, self.planner)
        self._sent = ctx.goal_cell(action)
        return Label(action, grid_distance_logits(action))


@dataclass(eq=False)
class OracleTeacher(Teacher):
    """The best goal cell of the privileged oracle (:class:`~symnav.policy.oracle.OracleScorer`); with ``scope``
    ``map`` (teacher ``oracle-map``) the window cell toward its best viewpoint over the whole map."""

    privileged = True
    planner: PlannerConfig = field(default_factory=PlannerConfig)
    scope: Scope = "window"

    def __post_init__(self) -> None:
        from symnav.policy.oracle import OracleScorer

        self.scorer = OracleScorer(self.planner, scope=self.scope)
        self.name = "oracle" if self.scope == "window" else f"oracle-{self.scope}"

    def label(self, ctx: DecisionContext) -> Label:
        scores = self.scorer.score(ctx)
        cells = scores.scores.copy()
        if scores.beyond is not None:  # it beats every window cell: the cell its path leaves by takes its score
            cells[scores.beyond.action] = scores.beyond.score
        best = float(cells.max())
        if best > 0.0:
            logits = np.where(np.isfinite(cells), (cells - best) / (ORACLE_TEMPERATURE * best), -np.inf)
            return Label(int(np.argmax(cells)), logits.astype(np.float32))
        action = window_action(ctx, self.scorer.fallback_target(ctx), self.planner)
        return Label(action, grid_distance_logits(action))


def make_teacher(name: str, planner: PlannerConfig | None = None) -> Teacher:
    """The teacher ``name`` (one of :data:`TEACHERS`)."""
    kinds = {
        "frontier": FrontierTeacher,
        "oracle": OracleTeacher,
        "oracle-map": functools.partial(OracleTeacher, scope="map"),
    }
    if name not in kinds:
        raise SymnavError(f"unknown teacher '{name}'; choose one of: {', '.join(TEACHERS)}.")
    return kinds[name](planner or PlannerConfig())


class TeacherPolicy(GlobalPolicy):
    """A teacher's labels as a policy: the centre of the label's goal cell at every decision (every 25 steps, what
    a student can copy); with ``early`` it also decides again as soon as its goal is reached, blocked or
    unreachable, as the classical explorers re-target."""

    def __init__(self, teacher: str, early: bool = False, planner: PlannerConfig | None = None):
        self.teacher = make_teacher(teacher, planner)
        self.name = teacher if self.teacher.privileged else f"{teacher}-labels"
        self.privileged = self.teacher.privileged
        self.early = early

    def reset(self, rng: np.random.Generator) -> None:
        super().reset(rng)
        self.teacher.reset(rng)

    def decide(self, ctx: DecisionContext) -> Cell:
        return ctx.goal_cell(self.teacher.label(ctx).action)

    def retarget(self, ctx: DecisionContext, status: NavStatus) -> Cell | None:
        if self.early and (status.goal_reached or status.goal_blocked or status.goal_unreachable):
            return self.decide(ctx)
        return None
