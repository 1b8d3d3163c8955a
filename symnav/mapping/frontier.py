"""Frontiers: the boundary between explored free space and unexplored space (docs/background.md, "Frontier-based
exploration"; Yamauchi 1997, the paper's FBE baseline, Sec. 4.2).

A frontier cell is an explored, obstacle-free cell with an unexplored 4-neighbour; cells beyond the grid's border
count as explored, so the border itself is no frontier. Frontier cells are grouped into 8-connected curves.
Both functions work on the bounding box of what can matter (explored cells, frontier cells), so their cost grows
with the explored area rather than with the map; the box, the rim and the curves' labels are numba loops (one pass
each, no temporary grids), which the FBE policy's decisions over the whole 961 x 961 map spend most of their time
in otherwise.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit
from scipy import ndimage

from symnav.errors import SymnavError

_FOUR = ndimage.generate_binary_structure(2, 1)


def frontier_mask(
    obstacle: np.ndarray, explored: np.ndarray, min_unknown_cells: int = 1,
    explored_box: tuple[slice, slice] | None = None,
) -> np.ndarray:
    """Bool grid of the frontier cells of ``obstacle`` and ``explored`` (same-shape grids, bool or {0, 1}).

    Unexplored pockets of fewer than ``min_unknown_cells`` 4-connected cells inside the explored area count as
    explored (gaps between the depth points of far floor are holes in the map, not unknown space); the default 1
    counts every unexplored cell. ``explored_box``, the smallest box (rows, columns) holding every explored cell
    where the caller keeps it (:attr:`~symnav.mapping.Mapper.explored_box`), saves scanning the grid for it."""
    obstacle, explored = np.asarray(obstacle), np.asarray(explored)
    if obstacle.ndim != 2 or obstacle.shape != explored.shape:
        raise SymnavError(
            f"obstacle {obstacle.shape} and explored {explored.shape} must be 2-D grids of the same shape; "
            "pass two channels of one map."
        )
    mask = np.zeros(explored.shape, dtype=bool)
    box = _bounding_box(explored, pad=1, tight=explored_box)
    if box is None:
        return mask
    rows, cols = box
    padded = _unknown(explored, rows.start, cols.start, rows.stop - rows.start, cols.stop - cols.start)
    if min_unknown_cells > 1:
        unknown = padded[1:-1, 1:-1]
        labels, count = ndimage.label(unknown, _FOUR)
        small = np.bincount(labels.ravel(), minlength=count + 1) < min_unknown_cells
        small[0] = False
        unknown &= ~small[labels]
    _rim(padded, obstacle, rows.start, cols.start, mask)
    return mask


@njit(cache=True, nogil=True)
def _unknown(explored, i0, j0, h, w):
    """The unexplored cells (``explored`` not above 0.5) of the h x w box at cell (i0, j0), with a rim of one
    known cell around: an (h + 2, w + 2) bool grid."""
    padded = np.zeros((h + 2, w + 2), dtype=np.bool_)
    for i in range(h):
        for j in range(w):
            padded[i + 1, j + 1] = not explored[i0 + i, j0 + j] > 0.5
    return padded


@njit(cache=True, nogil=True)
def _rim(padded, obstacle, i0, j0, mask):
    """Set in ``mask`` the known cells of ``padded[1:-1, 1:-1]`` (True = unknown, the rim of ``padded`` counts as
    known) that are no obstacle (``obstacle`` > 0.5) and have an unknown 4-neighbour; ``padded[1, 1]`` is cell
    (i0, j0) of the whole grids ``obstacle`` and ``mask``, which are taken whole (not as views of the box) so that
    the compiler vectorises the branch-free loop."""
    h, w = padded.shape[0] - 2, padded.shape[1] - 2
    for i in range(h):
        for j in range(w):
            near = padded[i, j + 1] | padded[i + 2, j + 1] | padded[i + 1, j] | padded[i + 1, j + 2]
            mask[i0 + i, j0 + j] = near & (not padded[i + 1, j + 1]) & (not obstacle[i0 + i, j0 + j] > 0.5)


@dataclass(frozen=True, eq=False)
class FrontierComponents:
    """The 8-connected frontier curves of a mask of ``shape``: ``local`` labels them within ``box`` (which holds
    every frontier cell), 0 off the frontier, ``k`` = 1..count on curve k."""

    local: np.ndarray  # int32, box-shaped
    sizes: np.ndarray  # int64 (count,): sizes[k - 1] cells on curve k
    shape: tuple[int, int]
    box: tuple[slice, slice] = (slice(0, 0), slice(0, 0))

    @property
    def count(self) -> int:
        return len(self.sizes)

    @property
    def labels(self) -> np.ndarray:
        """The int32 labels on the whole mask's grid."""
        labels = np.zeros(self.shape, dtype=np.int32)
        labels[self.box] = self.local
        return labels

    def largest(self, k: int) -> np.ndarray:
        """Labels of the ``k`` longest curves, longest first (ties: lower label first)."""
        order = np.argsort(-self.sizes, kind="stable")
        return order[:k] + 1

    def cells(self, label: int) -> np.ndarray:
        """The (n, 2) int cells (i, j) of curve ``label``, in row-major order."""
        rows, cols = self.box
        i, j = np.divmod(np.flatnonzero(self.local == label), self.local.shape[1])  # 2-D nonzero is 10x slower
        return np.stack([i + rows.start, j + cols.start], axis=1)


def frontier_components(mask: np.ndarray) -> FrontierComponents:
    """Group the frontier cells of ``mask`` into 8-connected curves with their sizes (labelled within their
    bounding box only, the whole grid's labels built only if asked for)."""
    mask = np.asarray(mask, dtype=bool)
    box = _bounding_box(mask, pad=0)
    if box is None:
        empty = np.zeros((0, 0), dtype=np.int32)
        return FrontierComponents(local=empty, sizes=np.zeros(0, dtype=np.int64), shape=mask.shape)
    local, sizes = _curves(mask[box])
    return FrontierComponents(local=local, sizes=sizes, shape=mask.shape, box=box)


@njit(cache=True, nogil=True)
def _curves(mask):
    """``ndimage.label(mask, 8-connected)`` and the sizes of the labels: the labels number the components in the
    raster order of their first cells, as scipy's do. One raster pass with union-find over the labels of the
    already scanned 8-neighbours, then one that resolves each provisional label to its component's number."""
    h, w = mask.shape
    local = np.zeros((h, w), dtype=np.int32)
    parent = np.empty(h * w + 1, dtype=np.int32)  # provisional label -> a smaller one of its component
    count = 0
    for i in range(h):
        for j in range(w):
            if not mask[i, j]:
                continue
            label = 0
            for a, b in ((i - 1, j - 1), (i - 1, j), (i - 1, j + 1), (i, j - 1)):
                if a < 0 or b < 0 or b >= w or local[a, b] == 0:
                    continue
                other = _root(parent, local[a, b])
                if label == 0:
                    label = other
                elif other != label:  # two components meet: the later one joins the earlier
                    label, other = min(label, other), max(label, other)
                    parent[other] = label
            if label == 0:
                count += 1
                parent[count] = label = count
            local[i, j] = label
    number = np.zeros(count + 1, dtype=np.int32)
    sizes = np.zeros(count, dtype=np.int64)
    components = 0
    for i in range(h):
        for j in range(w):
            if local[i, j] == 0:
                continue
            root = _root(parent, local[i, j])
            if number[root] == 0:
                components += 1
                number[root] = components
            local[i, j] = number[root]
            sizes[number[root] - 1] += 1
    return local, sizes[:components]


@njit(cache=True, nogil=True, inline="always")
def _root(parent, label):
    """The root of provisional ``label``, halving the path to it on the way."""
    while parent[label] != label:
        parent[label] = parent[parent[label]]
        label = parent[label]
    return label


def _bounding_box(grid: np.ndarray, pad: int, tight: tuple[slice, slice] | None = None) -> tuple[slice, slice] | None:
    """The smallest box holding every cell of ``grid`` above 0.5 (every True cell of a mask), or that box
    ``tight`` when the caller knows it, grown by ``pad`` cells within the grid."""
    r0, r1, c0, c1 = _box(grid) if tight is None else (tight[0].start, tight[0].stop, tight[1].start, tight[1].stop)
    if r0 < 0:
        return None
    h, w = grid.shape
    return slice(max(r0 - pad, 0), min(r1 + pad, h)), slice(max(c0 - pad, 0), min(c1 + pad, w))


@njit(cache=True, nogil=True)
def _box(grid):
    """The rows [r0, r1) and columns [c0, c1) of the cells above 0.5; r0 = -1 if there is none. Two reductions
    over each row, both of which the compiler vectorises: whether it has such a cell, and if so which columns."""
    h, w = grid.shape
    r0, r1 = -1, -1
    columns = np.zeros(w, dtype=np.bool_)
    for i in range(h):
        hit = False
        for j in range(w):
            hit |= grid[i, j] > 0.5
        if not hit:
            continue
        if r0 < 0:
            r0 = i
        r1 = i + 1
        for j in range(w):
            columns[j] |= grid[i, j] > 0.5
    if r0 < 0:
        return -1, -1, 0, 0
    found = np.flatnonzero(columns)
    return r0, r1, found[0], found[-1] + 1
