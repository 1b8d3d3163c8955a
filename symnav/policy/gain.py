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
carries its viewpoints (:func:`~symnav.policy.oracle.carry`). :func:`unseen_label` computes the label from the
ground truth (the privileged twin, and the predictor's training target); a predictor estimates it from the agent's
own map (:mod:`symnav.policy.predictor`). :func:`box_gain` turns either into the gain field.

:class:`GainFrontierPolicy` is ``frontier`` (:class:`~symnav.policy.classical.NearestFrontierPolicy`: its
candidates, commitment, retargeting and fallback) with one change: among the usable frontier cells of the whole
explored area it takes the best by a utility of gain and path cost (:class:`GainUtility`), instead of the nearest.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import ClassVar, Literal, Protocol, get_args

import numpy as np
from scipy import ndimage

from symnav.errors import SymnavError
from symnav.planning import Window
from symnav.policy.base import Cell, DecisionContext, GroundTruth
from symnav.policy.classical import NearestFrontierPolicy

Target = Literal["visible", "free"]
Utility = Literal["off", "ratio", "linear", "adaptive"]


def truth_label(truth: GroundTruth, target: Target, rows: slice = slice(None), cols: slice = slice(None)) -> np.ndarray:
    """The unseen-floor label on the true floor's own grid (bool), on its cells ``rows`` x ``cols`` (default all)."""
    r0, c0 = max((rows.start or 0) - 1, 0), max((cols.start or 0) - 1, 0)  # one cell more: a neighbour's floor
    free = ~truth.obstacle[r0 : rows.stop and rows.stop + 1, c0 : cols.stop and cols.stop + 1]
    if target == "visible":
        free = ndimage.binary_dilation(free, np.ones((3, 3), bool))
    seen = truth.seen[rows, cols]
    i0, j0 = (rows.start or 0) - r0, (cols.start or 0) - c0
    return free[i0 : i0 + seen.shape[0], j0 : j0 + seen.shape[1]] & ~seen


def unseen_label(ctx: DecisionContext, window: Window, target: Target, res: float) -> np.ndarray:
    """The unseen-floor label (float32 0/1) of the map cells of ``window``: each cell's centre carried from the
    pose estimate to the true pose and looked up on the true floor (outside it: 0)."""
    truth = _truth(ctx)
    rows = (np.arange(window.i0, window.i1) + 0.5) * res
    cols = (np.arange(window.j0, window.j1) + 0.5) * res
    angle = truth.pose[2] - ctx.pose[2]
    c, s = math.cos(angle), math.sin(angle)
    dx, dy = cols[None, :] - ctx.pose[0], rows[:, None] - ctx.pose[1]
    x = truth.pose[0] + c * dx - s * dy
    y = truth.pose[1] + s * dx + c * dy
    i, j = np.floor(y / truth.res).astype(np.int64), np.floor(x / truth.res).astype(np.int64)
    h, w = truth.obstacle.shape
    out = np.zeros(i.shape, dtype=np.float32)
    inside = (i >= 0) & (i < h) & (j >= 0) & (j < w)
    if inside.any():  # the label on the box of the true-floor cells the window reaches
        r0, r1, c0, c1 = i[inside].min(), i[inside].max() + 1, j[inside].min(), j[inside].max() + 1
        label = truth_label(truth, target, slice(r0, r1), slice(c0, c1))
        out[inside] = label[i[inside] - r0, j[inside] - c0]
    return out


def box_gain(label: np.ndarray, radius: int, cell_m2: float) -> np.ndarray:
    """The gain field (m2): the sum of ``label`` over the (2 radius + 1)-cell square centred on each cell (cells
    past the array count 0), times ``cell_m2``; an integral image, for every cell at once."""
    table = np.zeros((label.shape[0] + 1, label.shape[1] + 1), dtype=np.float64)
    table[1:, 1:] = label.astype(np.float64).cumsum(axis=0).cumsum(axis=1)
    h, w = label.shape
    top = np.clip(np.arange(h) - radius, 0, h)[:, None]
    bottom = np.clip(np.arange(h) + radius + 1, 0, h)[:, None]
    left = np.clip(np.arange(w) - radius, 0, w)[None, :]
    right = np.clip(np.arange(w) + radius + 1, 0, w)[None, :]
    return (table[bottom, right] - table[top, right] - table[bottom, left] + table[top, left]) * cell_m2


class GainSource(Protocol):
    """Where the explorer's gains come from: the truth (the privileged twin) or a predictor."""

    privileged: bool

    def gain(self, ctx: DecisionContext, area: Window, radius_m: float, res: float) -> np.ndarray:
        """The gain field (m2) over the map cells of ``area``."""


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


def cut(plane: np.ndarray, window: Window) -> np.ndarray:
    """``plane[window]``, with the cells of ``window`` past the map's edge 0 (unknown)."""
    out = np.zeros((window.i1 - window.i0, window.j1 - window.j0), dtype=plane.dtype)
    h, w = plane.shape
    rows, cols = slice(max(window.i0, 0), min(window.i1, h)), slice(max(window.j0, 0), min(window.j1, w))
    if rows.start < rows.stop and cols.start < cols.stop:
        out[rows.start - window.i0 : rows.stop - window.i0, cols.start - window.j0 : cols.stop - window.j0] = \
            plane[rows, cols]
    return out


def padded_window(area: Window, pad: int, size: int) -> Window:
    """``area`` grown by ``pad`` cells on every side, clipped to the ``size`` x ``size`` map."""
    return Window(max(area.i0 - pad, 0), max(area.j0 - pad, 0), min(area.i1 + pad, size), min(area.j1 + pad, size))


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
    radius_m: float = 3.25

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


def _truth(ctx: DecisionContext) -> GroundTruth:
    if ctx.truth is None:
        raise SymnavError("the privileged gain sees the true floor, and this decision came without it; run it "
                          "through symnav's own episodes (explore, evaluate), which pass the ground truth.")
    return ctx.truth


def gain_oracle(target: Target = "visible", utility: Utility = "ratio", c_m: float = 3.0, beta: float = 0.5,
                min_margin: float = 0.0, scale_m2: float = 20.0) -> GainFrontierPolicy:
    """``frontier-gain-oracle``: the explorer scoring with the true label (privileged; the predictor's ceiling)."""
    policy = GainFrontierPolicy(source=TrueGain(target),
                                utility=GainUtility(utility, c_m, beta, min_margin, scale_m2))
    policy.name = "frontier-gain-oracle"
    return policy
