"""Frontiers: the boundary between explored free space and unexplored space (reference.md, "Frontier-based
exploration"; Yamauchi 1997, the paper's FBE baseline, Sec. 4.2).

A frontier cell is an explored, obstacle-free cell with an unexplored 4-neighbour; cells beyond the grid's border
count as explored, so the border itself is no frontier. Frontier cells are grouped into 8-connected curves.
Both functions work on the bounding box of what can matter (explored cells, frontier cells), so their cost grows
with the explored area rather than with the map.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from symnav.errors import SymnavError

_FOUR = ndimage.generate_binary_structure(2, 1)
_EIGHT = ndimage.generate_binary_structure(2, 2)


def frontier_mask(obstacle: np.ndarray, explored: np.ndarray, min_unknown_cells: int = 1) -> np.ndarray:
    """Bool grid of the frontier cells of ``obstacle`` and ``explored`` (same-shape grids, bool or {0, 1}).

    Unexplored pockets of fewer than ``min_unknown_cells`` 4-connected cells inside the explored area count as
    explored (gaps between the depth points of far floor are holes in the map, not unknown space); the default 1
    counts every unexplored cell."""
    obstacle, explored = np.asarray(obstacle), np.asarray(explored)
    if obstacle.ndim != 2 or obstacle.shape != explored.shape:
        raise SymnavError(
            f"obstacle {obstacle.shape} and explored {explored.shape} must be 2-D grids of the same shape; "
            "pass two channels of one map."
        )
    mask = np.zeros(explored.shape, dtype=bool)
    box = _bounding_box(explored > 0.5, pad=1)
    if box is None:
        return mask
    unknown = ~(explored[box] > 0.5)
    if min_unknown_cells > 1:
        labels, count = ndimage.label(unknown, _FOUR)
        small = np.bincount(labels.ravel(), minlength=count + 1) < min_unknown_cells
        small[0] = False
        unknown &= ~small[labels]
    mask[box] = _next_to_unknown(unknown) & ~unknown & ~(obstacle[box] > 0.5)
    return mask


def _next_to_unknown(unknown: np.ndarray) -> np.ndarray:
    """The cells with an unknown 4-neighbour (cells beyond the grid count as known): the 4-connected dilation
    of ``unknown`` less its centre, done as four shifted ORs, several times faster than ``binary_dilation``."""
    out = np.zeros_like(unknown)
    out[1:] |= unknown[:-1]
    out[:-1] |= unknown[1:]
    out[:, 1:] |= unknown[:, :-1]
    out[:, :-1] |= unknown[:, 1:]
    return out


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
        return np.argwhere(self.local == label) + (rows.start, cols.start)


def frontier_components(mask: np.ndarray) -> FrontierComponents:
    """Group the frontier cells of ``mask`` into 8-connected curves with their sizes (labelled within their
    bounding box only, the whole grid's labels built only if asked for)."""
    mask = np.asarray(mask, dtype=bool)
    box = _bounding_box(mask, pad=0)
    if box is None:
        empty = np.zeros((0, 0), dtype=np.int32)
        return FrontierComponents(local=empty, sizes=np.zeros(0, dtype=np.int64), shape=mask.shape)
    local, count = ndimage.label(mask[box], _EIGHT)
    sizes = np.bincount(local.ravel(), minlength=count + 1)[1:]
    return FrontierComponents(local=local, sizes=sizes, shape=mask.shape, box=box)


def _bounding_box(mask: np.ndarray, pad: int) -> tuple[slice, slice] | None:
    """The smallest box holding every True cell of ``mask``, grown by ``pad`` cells within the grid."""
    rows, cols = np.flatnonzero(mask.any(axis=1)), np.flatnonzero(mask.any(axis=0))
    if len(rows) == 0:
        return None
    h, w = mask.shape
    return (
        slice(max(rows[0] - pad, 0), min(rows[-1] + pad + 1, h)),
        slice(max(cols[0] - pad, 0), min(cols[-1] + pad + 1, w)),
    )
