"""Resampling of a source occupancy image onto the 5 cm scene grid (docs/design.md, "World": thin walls survive).

A source pixel and an output cell are squares in the same metric frame, both anchored at the grid corner, with
row index increasing with y. A finer source is max-pooled: each source pixel belongs to the cell holding its
centre, and a cell is blocked if any of its pixels is (so a free cell is one whose pixels are all free and a
1-pixel wall survives). A coarser source is upsampled nearest-neighbour: a cell takes the pixel holding its centre.
"""

from __future__ import annotations

import numpy as np

from symnav.world.scene import CELL_M


def _cells_along(n_src: int, src_res: float, res: float) -> int:
    """Output cells along an axis of ``n_src`` source pixels: the source extent rounded to whole cells."""
    return max(1, int(round(n_src * src_res / res)))


def resample_blocked(blocked: np.ndarray, src_res: float, res: float = CELL_M) -> np.ndarray:
    """Resample a boolean ``blocked`` image at ``src_res`` metres per pixel to ``res`` metres per cell."""
    blocked = np.asarray(blocked, dtype=bool)
    if np.isclose(src_res, res, rtol=1e-9, atol=0.0):
        return blocked.copy()
    out = blocked
    for axis in (0, 1):
        n_src = out.shape[axis]
        n_out = _cells_along(n_src, src_res, res)
        if src_res < res:
            # Cell of each source pixel centre; contiguous and non-decreasing, every cell gets >= 1 pixel.
            cell = np.minimum(((np.arange(n_src) + 0.5) * src_res / res).astype(np.int64), n_out - 1)
            starts = np.flatnonzero(np.r_[True, cell[1:] != cell[:-1]])
            out = np.logical_or.reduceat(out, starts, axis=axis)
        else:
            pixel = np.minimum(((np.arange(n_out) + 0.5) * res / src_res).astype(np.int64), n_src - 1)
            out = np.take(out, pixel, axis=axis)
    return np.ascontiguousarray(out)
