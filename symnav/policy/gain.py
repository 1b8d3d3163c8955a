"""What lies past the frontier: the gain of a frontier cell and the explorer that chooses by it
(docs/design.md, "Frontier gain").

The **gain** of a map cell is the area not yet seen that the agent could see near it: the cells of the
*unseen-floor label* in the square of half-width ``radius_m`` (the vision range, 3.25 m) centred on the cell,
times the cell area. The label marks, in the agent's map frame, the true-floor cells not yet seen that are

- ``visible``: free or next to a free cell (a ray cast from the floor crosses free cells and stops at the first
  obstacle, which touches the last of them), or
- ``free``: free only (the area a frontier opens, as PONI's area potential counts it).

It is an upper bound of what a full turn there sees: the square counts through walls. A map cell is a place of
the world only through the pose estimate, so each map cell's centre is carried to the true floor as the oracle
carries its viewpoints (:func:`~symnav.policy.oracle.carry`). :mod:`symnav.policy.unseen` computes the label from
the ground truth (the privileged twin, and the predictor's training target) and turns it into the gain field; a
predictor estimates it from the agent's own map (:mod:`symnav.policy.predictor`).

:class:`GainFrontierPolicy` is ``frontier`` (:class:`~symnav.policy.classical.NearestFrontierPolicy`: its
candidates, commitment, retargeting and fallback) with one change: among the usable frontier cells of the whole
explored area it takes the best by a utility of gain and path cost (:class:`GainUtility`), instead of the nearest.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import ClassVar, Literal, Protocol, get_args

import numpy as np

from symnav.errors import SymnavError
from symnav.planning import PlannerConfig, Window
from symnav.policy.base import Cell, DecisionContext
from symnav.policy.classical import NearestFrontierPolicy
from symnav.policy.unseen import GAIN_RADIUS_M, Target, box_gain, cast_gain, padded_window, unseen_label

Utility = Literal["off", "ratio", "linear", "adaptive"]


class GainSource(Protocol):
    """Where the explorer's gains come from: the truth (the privileged twin) or a predictor."""

    privileged: bool

    def gain(self, ctx: DecisionContext, area: Window, radius_m: float, res: float) -> np.ndarray | CastField:
        """The gain field (m2) over the map cells of ``area``, read at the candidates as ``field[mask]``."""


@dataclass(eq=False)
class TrueGain:
    """The gain from the ground truth: the privileged twin's, the predictor's ceiling."""

    target: Target = "visible"
    privileged: ClassVar[bool] = True

    def __post_init__(self) -> None:
        if self.target not in get_args(Target):
            raise SymnavError(f"unknown gain target '{self.target}'; choose one of: {', '.join(get_args(Target))}.")

    def gain(self, ctx: DecisionContext, area: Window, radius_m: float, res: float) -> np.ndarray:
        radius = int(math.ceil(radius_m / res))
        padded = padded_window(area, radius, ctx.map_size)
        field_ = box_gain(unseen_label(ctx, padded, self.target, res), radius, res * res)
        return field_[area.i0 - padded.i0 : area.i1 - padded.i0, area.j0 - padded.j0 : area.j1 - padded.j0]


class CastField:
    """The exact gain over ``area``, cast only where it is read: ``field[mask]`` gives the gains of the cells of the
    bool ``mask`` over ``area``, in the order of ``np.argwhere(mask)`` (:func:`~symnav.policy.unseen.cast_gain`)."""

    def __init__(self, ctx: DecisionContext, area: Window, radius_m: float, res: float):
        self.ctx, self.area, self.radius_m, self.res = ctx, area, radius_m, res

    def __getitem__(self, mask: np.ndarray) -> np.ndarray:
        return cast_gain(self.ctx, self.area, np.argwhere(mask), self.radius_m, self.res)


@dataclass(eq=False)
class CastGain:
    """The exact gain from the ground truth (ray casting): the twin of a gain that does not count through walls."""

    privileged: ClassVar[bool] = True

    def gain(self, ctx: DecisionContext, area: Window, radius_m: float, res: float) -> CastField:
        return CastField(ctx, area, radius_m, res)


@dataclass(frozen=True)
class GainUtility:
    """How the explorer weighs a frontier cell's gain ``g`` (m2) against its path cost ``p`` (m: the planner's
    distance plus the turn steps, as ``frontier`` measures it):

    - ``off``: the nearest cell, ``frontier``'s own choice (its trajectory, step for step);
    - ``ratio``: the largest ``g / (p + c_m)``;
    - ``linear``: the least ``p - beta g``;
    - ``adaptive``: ``ratio``, but the nearest cell unless the best ratio beats the nearest cell's by the factor
      ``1 + margin``, with the margin shrinking as the unseen area around the frontiers grows:
      ``margin = min_margin + (1 - min_margin) * exp(-total / scale_m2)``, ``total`` the largest gain of any
      candidate. Little left to see: a return trip would cost more than it pays, keep to the nearest.
    """

    kind: Utility = "ratio"
    c_m: float = 3.0
    beta: float = 0.5
    min_margin: float = 0.0
    scale_m2: float = 20.0

    def __post_init__(self) -> None:
        if self.kind not in get_args(Utility):
            raise SymnavError(f"unknown gain utility '{self.kind}'; choose one of: {', '.join(get_args(Utility))}.")
        if not (self.c_m > 0 and self.beta >= 0 and self.min_margin >= 0 and self.scale_m2 > 0):
            raise SymnavError("gain utility settings must be c_m > 0, beta >= 0, min_margin >= 0, scale_m2 > 0; "
                              f"got c_m={self.c_m}, beta={self.beta}, min_margin={self.min_margin}, "
                              f"scale_m2={self.scale_m2}.")

    def choose(self, gain: np.ndarray, path_m: np.ndarray) -> int:
        """The index of the chosen candidate among ``gain`` and finite ``path_m`` (1-D, same length)."""
        nearest = int(np.argmin(path_m))
        if self.kind == "linear":
            return int(np.argmin(path_m - self.beta * gain))
        ratio = gain / (path_m + self.c_m)
        best = int(np.argmax(ratio))
        if self.kind == "adaptive":
            margin = self.min_margin + (1.0 - self.min_margin) * math.exp(-float(gain.max()) / self.scale_m2)
            if ratio[best] <= (1.0 + margin) * ratio[nearest]:
                return nearest
        return best


@dataclass(eq=False)
class GainFrontierPolicy(NearestFrontierPolicy):
    """``frontier`` choosing among its usable frontier cells by :class:`GainUtility` over the gains of ``source``
    (module docstring). The candidates are every usable frontier cell of the explored area (its bounding box grown
    by the planner's crop margin, as ``frontier``'s search), off the visited path first; the path costs come from
    one distance field over that area."""

    name: ClassVar[str] = "frontier-gain"
    source: GainSource = field(default_factory=TrueGain)
    utility: GainUtility = field(default_factory=GainUtility)
    radius_m: float = GAIN_RADIUS_M

    def __post_init__(self) -> None:
        self.privileged = self.source.privileged

    def _choose(self, ctx: DecisionContext) -> Cell:
        if self.utility.kind == "off":
            return super()._choose(ctx)
        area = self._explored_area(ctx)
        field_ = self._field(ctx, area, math.inf)
        path_m = (field_.cost + self._turn_cost(ctx, area)) * self.planner.res
        gain = None
        for off_path in (True, False):
            candidates = self._frontier(ctx, area, off_path) & np.isfinite(path_m)
            if candidates.any():
                if gain is None:
                    gain = self.source.gain(ctx, area, self.radius_m, self.planner.res)
                cells = np.argwhere(candidates)
                k = self.utility.choose(gain[candidates], path_m[candidates])
                i, j = int(cells[k, 0]), int(cells[k, 1])
                self._goal, self._fallback = (i + area.i0, j + area.j0), False
                self._chosen_m = float(field_.cost[i, j]) * self.planner.res
                return self._goal
        self._goal, self._fallback = self._farthest_known(ctx, field_), True
        return self._goal


class GainOracle(GainFrontierPolicy):
    """``frontier-gain-oracle``: the explorer scoring with the true label (privileged: the predictor's ceiling)."""

    name: ClassVar[str] = "frontier-gain-oracle"
    privileged: ClassVar[bool] = True

    def __init__(self, target: Target = "visible", utility: Utility = "ratio", c_m: float = 3.0, beta: float = 0.5,
                 min_margin: float = 0.0, scale_m2: float = 20.0):
        super().__init__(source=TrueGain(target), utility=GainUtility(utility, c_m, beta, min_margin, scale_m2))


class GainCastOracle(GainFrontierPolicy):
    """``frontier-gain-cast-oracle``: the explorer scoring with the exact gain, ray cast on the true floor
    (privileged: the ceiling of a gain that knows where the unseen walls are)."""

    name: ClassVar[str] = "frontier-gain-cast-oracle"
    privileged: ClassVar[bool] = True

    def __init__(self, utility: Utility = "ratio", c_m: float = 3.0, beta: float = 0.5, min_margin: float = 0.0,
                 scale_m2: float = 20.0):
        super().__init__(source=CastGain(), utility=GainUtility(utility, c_m, beta, min_margin, scale_m2))


class GainExplorer(GainFrontierPolicy):
    """``frontier-gain``: the explorer scoring its frontier cells with the gain predictor in folder ``predictor``
    (default: the shipped one; :mod:`symnav.policy.predictor`, which imports torch, is loaded only here)."""

    name: ClassVar[str] = "frontier-gain"

    def __init__(self, predictor: str | None = None, utility: Utility = "ratio", c_m: float = 3.0,
                 beta: float = 0.5, min_margin: float = 0.0, scale_m2: float = 20.0,
                 planner: PlannerConfig | None = None):
        from symnav.policy.predictor import PredictedGain, load_predictor, predictor_folder

        model, _ = load_predictor(predictor_folder(predictor))
        super().__init__(planner=planner or PlannerConfig(), source=PredictedGain(model),
                         utility=GainUtility(utility, c_m, beta, min_margin, scale_m2))
