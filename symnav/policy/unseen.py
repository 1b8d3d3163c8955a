"""The unseen-floor label of the frontier gain, from the ground truth, and the gain field it gives
(docs/design.md, "Frontier gain"): what the privileged twin scores with, what the gain predictor learns.

The label marks, in the agent's map frame, the true-floor cells not yet seen that are ``visible`` (free or next to
a free cell) or ``free``; each map cell's centre is carried from the pose estimate to the true pose, as the oracle
carries its viewpoints. The gain of a cell is the label's sum over the square around it (:func:`box_gain`), an
upper bound that counts through walls, or its exact form, the unseen cells that rays from the cell reach before a
true obstacle stops them (:func:`cast_gain`; per coarse block of the map, :func:`coarse_cast`, the learned exact
gain's target).
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
from scipy import ndimage

from symnav.errors import SymnavError
from symnav.planning import Window
from symnav.policy.base import DecisionContext, GroundTruth, carry
from symnav.sim.seen import NO_MASK, full_turn_view

Target = Literal["visible", "free"]
GAIN_RADIUS_M = 3.25  # half-width of the gain's square: the seen grid's vision range (SimConfig.vision_range_m)
CAST_M2 = math.pi * GAIN_RADIUS_M**2  # the most a full turn sees within that range: the scale of the cast target


def truth_label(truth: GroundTruth, target: Target, rows: slice = slice(None), cols: slice = slice(None)) -> np.ndarray:
    """The unseen-floor label on the true floor's own grid (bool), on its cells ``rows`` x ``cols`` (default all)."""
    r0, c0 = max((rows.start or 0) - 1, 0), max((cols.start or 0) - 1, 0)  # one cell more: a neighbour's floor
    free = ~truth.obstacle[r0 : rows.stop and rows.stop + 1, c0 : cols.stop and cols.stop + 1]
    if target == "visible":
        free = ndimage.binary_dilation(free, np.ones((3, 3), bool))
    seen = truth.seen[rows, cols]
    i0, j0 = (rows.start or 0) - r0, (cols.start or 0) - c0
    return free[i0 : i0 + seen.shape[0], j0 : j0 + seen.shape[1]] & ~seen


def true_cells(ctx: DecisionContext, window: Window, res: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The true-floor cell ``(i, j)`` of each map cell of ``window`` (its centre carried from the pose estimate to
    the true pose), and whether it lies on the true floor's grid."""
    truth = _truth(ctx)
    rows, cols = np.meshgrid(np.arange(window.i0, window.i1), np.arange(window.j0, window.j1), indexing="ij")
    world = carry((np.stack([cols.ravel(), rows.ravel()], axis=1) + 0.5) * res, ctx.pose, truth.pose)
    i = np.floor(world[:, 1] / truth.res).astype(np.int64).reshape(rows.shape)
    j = np.floor(world[:, 0] / truth.res).astype(np.int64).reshape(rows.shape)
    h, w = truth.obstacle.shape
    return i, j, (i >= 0) & (i < h) & (j >= 0) & (j < w)


def unseen_label(ctx: DecisionContext, window: Window, target: Target, res: float) -> np.ndarray:
    """The unseen-floor label (float32 0/1) of the map cells of ``window``: each cell's centre carried from the
    pose estimate to the true pose and looked up on the true floor (outside it: 0)."""
    truth = _truth(ctx)
    i, j, inside = true_cells(ctx, window, res)
    out = np.zeros(i.shape, dtype=np.float32)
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


def cast_gain(ctx: DecisionContext, area: Window, cells: np.ndarray, radius_m: float, res: float,
              rays: int = 120) -> np.ndarray:
    """The exact gain (m2) of map cells ``area.i0 + cells[:, 0], area.j0 + cells[:, 1]``: the area not yet seen
    that a full turn at the cell's centre, carried to the true pose, sees out to ``radius_m``
    (:func:`~symnav.sim.seen.full_turn_view` from the cell itself, no near zone: the floor at the cell is seen on
    the way there), each ray stopping at the first true obstacle."""
    truth = _truth(ctx)
    centres = (cells[:, ::-1].astype(np.float64) + [area.j0, area.i0] + 0.5) * res
    world = carry(centres, ctx.pose, truth.pose)
    return full_turn_view(truth.obstacle, truth.seen, truth.res, world[:, 0].copy(), world[:, 1].copy(), 0.0,
                          radius_m, rays, NO_MASK)


def coarse_cast(ctx: DecisionContext, window: Window, factor: int, res: float,
                radius_m: float = GAIN_RADIUS_M) -> np.ndarray:
    """The exact gain (float32 m2, :func:`cast_gain`) of each ``factor`` x ``factor`` block of the map cells of
    ``window``, cast from the block's explored free cell nearest its centre: what a learned gain is trained to
    give at the frontier cells of the block. NaN where the block holds no explored free cell."""
    free = cut(ctx.explored, window) & ~cut(ctx.obstacle, window)
    n, m = free.shape[0] // factor, free.shape[1] // factor
    blocks = free[: n * factor, : m * factor].reshape(n, factor, m, factor).transpose(0, 2, 1, 3)
    offsets = np.arange(factor) + 0.5 - factor / 2
    centre = (offsets[:, None] ** 2 + offsets[None, :] ** 2).ravel()  # squared distance to the block's centre
    flat = blocks.reshape(n, m, factor * factor)
    pick = np.where(flat, centre, np.inf).argmin(axis=2)
    bi, bj = np.nonzero(flat.any(axis=2))
    out = np.full((n, m), np.nan, dtype=np.float32)
    if len(bi):
        k = pick[bi, bj]
        cells = np.stack([bi * factor + k // factor, bj * factor + k % factor], axis=1)
        out[bi, bj] = cast_gain(ctx, window, cells, radius_m, res)
    return out


def cut(plane: np.ndarray, window: Window) -> np.ndarray:
    """``plane[window]``, with the cells of ``window`` past the map's edge 0 (unknown)."""
    out = np.zeros((window.i1 - window.i0, window.j1 - window.j0), dtype=plane.dtype)
    h, w = plane.shape
    rows, cols = slice(max(window.i0, 0), min(window.i1, h)), slice(max(window.j0, 0), min(window.j1, w))
    if rows.start < rows.stop and cols.start < cols.stop:
        out[rows.start - window.i0 : rows.stop - window.i0, cols.start - window.j0 : cols.stop - window.j0] = \
            plane[rows, cols]
    return out


def coarsen(planes: np.ndarray, factor: int) -> np.ndarray:
    """The mean of each ``factor`` x ``factor`` block of (..., H, W) planes (H, W multiples of ``factor``)."""
    *lead, h, w = planes.shape
    blocks = planes.reshape(*lead, h // factor, factor, w // factor, factor)
    return blocks.mean(axis=(-3, -1), dtype=np.float32)


def padded_window(area: Window, pad: int, size: int | None = None) -> Window:
    """``area`` grown by ``pad`` cells on every side, clipped to the ``size`` x ``size`` map (``None``: not
    clipped, reaching past the map)."""
    grown = Window(area.i0 - pad, area.j0 - pad, area.i1 + pad, area.j1 + pad)
    if size is None:
        return grown
    return Window(max(grown.i0, 0), max(grown.j0, 0), min(grown.i1, size), min(grown.j1, size))


def _truth(ctx: DecisionContext) -> GroundTruth:
    if ctx.truth is None:
        raise SymnavError("the privileged gain sees the true floor, and this decision came without it; run it "
                          "through symnav's own episodes (explore, evaluate), which pass the ground truth.")
    return ctx.truth
