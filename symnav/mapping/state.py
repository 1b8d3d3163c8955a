"""The global policy's input: 8 x G x G from the 4 x M x M global map (paper Sec. 3.1; docs/design.md, "Global policy").

Channels 0-3 are a G x G window of the map around the agent (obstacle, explored, agent, visited), zero outside
the map; the agent channel is the centred 2 x 2 block (window pixels G/2 - 1 and G/2), so the window channels are
symmetric about the window centre. Channels 4-7 are the whole map (obstacle, explored, current location, visited)
max-pooled to G x G by adaptive pooling: output pixel ``a`` pools map rows ``floor(a M / G)`` to
``ceil((a + 1) M / G) - 1``. Those regions are mirror images about the map centre (``G - 1 - a`` pools the mirrored
rows), so rotating the map by 90 degrees about its centre rotates the pooled channels exactly.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from symnav.errors import SymnavError
from symnav.task import task_value


def window_origin(agent_cell: tuple[int, int], G: int | None = None) -> tuple[int, int]:
    """The map cell (i0, j0) at window pixel (0, 0); the agent's cell is window pixel (G/2 - 1, G/2 - 1). ``G``
    defaults to the task's window (:data:`symnav.task.TASK`)."""
    G = task_value("window", G)
    return int(agent_cell[0]) - (G // 2 - 1), int(agent_cell[1]) - (G // 2 - 1)


def policy_state(maps: np.ndarray, agent_cell: tuple[int, int], G: int | None = None) -> np.ndarray:
    """The float32 (8, G, G) state of the global map ``maps`` (4, M, M) with the agent at ``agent_cell`` (``G``:
    the task's window by default)."""
    G = task_value("window", G)
    if G < 2 or G % 2:
        raise SymnavError(f"local window size G must be even and >= 2 (the agent marker is centred), got {G}.")
    if maps.ndim != 3 or maps.shape[0] != 4 or maps.shape[1] != maps.shape[2] or maps.shape[1] < G:
        raise SymnavError(f"maps must be a square (4, M, M) global map with M >= G = {G}, got shape {maps.shape}.")
    state = np.zeros((8, G, G), dtype=np.float32)
    size = maps.shape[1]
    i0, j0 = window_origin(agent_cell, G)
    rows = slice(max(i0, 0), min(i0 + G, size))
    cols = slice(max(j0, 0), min(j0 + G, size))
    if rows.start < rows.stop and cols.start < cols.stop:
        into = (slice(rows.start - i0, rows.stop - i0), slice(cols.start - j0, cols.stop - j0))
        for channel in (0, 1, 3):
            state[channel][into] = maps[channel, rows, cols]
    state[2, G // 2 - 1 : G // 2 + 1, G // 2 - 1 : G // 2 + 1] = 1.0
    starts = (np.arange(G) * size) // G
    ends = -((-(np.arange(G) + 1) * size) // G)
    _adaptive_max_pool(np.ascontiguousarray(maps, dtype=np.float32), starts, ends, state[4:])
    return state


@njit(cache=True, nogil=True)
def _adaptive_max_pool(maps, starts, ends, out):
    """``out[c, a, b]`` = max of ``maps[c]`` over rows ``starts[a]:ends[a]`` and columns ``starts[b]:ends[b]``.

    Separable: a max over each region's rows, then over its columns. The columns' max takes the larger of two
    sliding-window maxima of width ``w = ceil(longest region / 2)``, one at each end of the region: they cover it
    and stay inside it because adaptive regions differ in length by at most one cell (so ``w`` <= the shortest).
    """
    channels, size, _ = maps.shape
    pooled = out.shape[1]
    width = (np.max(ends - starts) + 1) // 2
    row_max = np.empty(size, dtype=np.float32)
    window = np.empty(size - width + 1, dtype=np.float32)
    for c in range(channels):
        for a in range(pooled):
            row_max[:] = maps[c, starts[a]]
            for r in range(starts[a] + 1, ends[a]):
                for j in range(size):
                    row_max[j] = max(row_max[j], maps[c, r, j])
            window[:] = row_max[: window.size]
            for k in range(1, width):
                for j in range(window.size):
                    window[j] = max(window[j], row_max[j + k])
            for b in range(pooled):
                out[c, a, b] = max(window[starts[b]], window[ends[b] - width])
