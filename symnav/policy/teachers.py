"""Teachers for imitation: the goal a stronger explorer would pick, as a label on the student's goal grid
(docs/training.md, "Imitation").

A teacher's :meth:`Teacher.label` of a decision is a :class:`Label`: the hard label, the action ``16 row + col``
of the teacher's target, and ``logits`` over all 256 goal cells (a soft label is ``softmax(logits)``), so that
every output row of a student's actor gets a target from every sample.

- A target is labelled with a cell of the goal grid (:mod:`symnav.policy.labels`).
- ``frontier``: the target of the classical nearest-frontier explorer from where the agent stands, a target it
  was sent to in vain being barred (:meth:`~symnav.policy.classical.NearestFrontierPolicy.teacher_target`); its
  logits fall off with the grid distance from the hard label, ``-d / FRONTIER_TEMPERATURE`` cells.
- ``frontier-gain``: the same for the target of ``frontier-gain``, the explorer choosing its frontier cells by
  the gain its shipped predictor estimates (:mod:`symnav.policy.gain`).
- ``oracle``: the privileged :class:`~symnav.policy.oracle.OracleScorer` (it sees the true floor through
  :class:`~symnav.policy.base.GroundTruth`); its logits are its scores over ``ORACLE_TEMPERATURE`` times the
  best score, ``-inf`` on cells the agent's map cannot reach.
- ``oracle-map``: the oracle that also scores viewpoints over the whole agent map (``scope="map"``): when one
  beyond the window beats every window cell, the label is the cell where the path to it leaves the window, and
  that cell's logit is taken from the far viewpoint's score, the others keeping the window oracle's.

:class:`TeacherPolicy` runs a teacher's labels as a global policy: the policies ``oracle`` and ``oracle-map``
(privileged: upper reference rows, never baselines), ``frontier-labels`` and ``frontier-gain-labels`` (what
a student can copy of ``frontier`` and ``frontier-gain``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from symnav.errors import SymnavError
from symnav.planning import NavStatus, PlannerConfig
from symnav.policy.base import Cell, DecisionContext, GlobalPolicy
from symnav.policy.classical import NearestFrontierPolicy
from symnav.policy.labels import Label, grid_distance_logits, window_action
from symnav.policy.oracle import OracleScorer, Scope

ARRIVED_M = 0.75  # the agent is where a label sent it within one goal-grid cell (15 cells of 5 cm)
ORACLE_TEMPERATURE = 0.1  # a fraction of the best score: a cell 10% below the best gets e^-1 of its weight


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
        self.explorer = self._explorer()

    def _explorer(self) -> NearestFrontierPolicy:
        return NearestFrontierPolicy(planner=self.planner)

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
class FrontierGainTeacher(FrontierTeacher):
    """The target of ``frontier-gain`` with the shipped gain predictor (:mod:`symnav.policy.gain`) as a label."""

    name = "frontier-gain"

    def _explorer(self) -> NearestFrontierPolicy:
        from symnav.policy.gain import GainExplorer  # loads the predictor (torch)

        return GainExplorer(planner=self.planner)


@dataclass(eq=False)
class OracleTeacher(Teacher):
    """The best goal cell of the privileged oracle (:class:`~symnav.policy.oracle.OracleScorer`); with ``scope``
    ``map`` (teacher ``oracle-map``) the window cell toward its best viewpoint over the whole map."""

    privileged = True
    planner: PlannerConfig = field(default_factory=PlannerConfig)
    scope: Scope = "window"

    def __post_init__(self) -> None:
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


@dataclass(eq=False)
class OracleMapTeacher(OracleTeacher):
    """The oracle that also scores viewpoints over the whole agent map (teacher ``oracle-map``)."""

    scope: Scope = "map"


# The teachers, by name: each is a policy too (TeacherPolicy), named after the teacher when the teacher is
# privileged (an upper reference row) and ``<name>-labels`` otherwise (what a student can copy).
TEACHERS = MappingProxyType({
    "frontier": FrontierTeacher,
    "frontier-gain": FrontierGainTeacher,
    "oracle": OracleTeacher,
    "oracle-map": OracleMapTeacher,
})


def teacher_policy_name(teacher: str) -> str:
    """The policy name of teacher ``teacher``'s labels run as a policy (``oracle``, ``frontier-labels``)."""
    return teacher if TEACHERS[teacher].privileged else f"{teacher}-labels"


def make_teacher(name: str, planner: PlannerConfig | None = None) -> Teacher:
    """The teacher ``name`` (one of :data:`TEACHERS`)."""
    if name not in TEACHERS:
        raise SymnavError(f"unknown teacher '{name}'; choose one of: {', '.join(TEACHERS)}.")
    return TEACHERS[name](planner or PlannerConfig())


class TeacherPolicy(GlobalPolicy):
    """A teacher's labels as a policy: the centre of the label's goal cell at every decision (every 25 steps, what
    a student can copy); with ``early`` it also decides again as soon as its goal is reached, blocked or
    unreachable, as the classical explorers re-target."""

    def __init__(self, teacher: str, early: bool = False, planner: PlannerConfig | None = None):
        self.teacher = make_teacher(teacher, planner)
        self.name = teacher_policy_name(teacher)
        self.privileged = self.teacher.privileged
        self.early = early

    @classmethod
    def privileged_with(cls, teacher: str) -> bool:
        return TEACHERS[teacher].privileged

    def reset(self, rng: np.random.Generator) -> None:
        super().reset(rng)
        self.teacher.reset(rng)

    def decide(self, ctx: DecisionContext) -> Cell:
        return ctx.goal_cell(self.teacher.label(ctx).action)

    def retarget(self, ctx: DecisionContext, status: NavStatus) -> Cell | None:
        if self.early and (status.goal_reached or status.goal_blocked or status.goal_unreachable):
            return self.decide(ctx)
        return None
