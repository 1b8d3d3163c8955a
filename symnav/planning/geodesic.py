"""Geodesic distance fields on a cost map, and shortest paths down them (docs/design.md, "Planner and local
controller"; ANS plans with fast marching on the dilated obstacle map, docs/background.md, "Planner").

:func:`distance_field` solves the eikonal equation from one source cell over a :class:`CostMap` window by
scikit-fmm's fast marching (second order, speed 1 on free cells and ``1 / inflation_cost`` on inflated ones, lethal
cells masked; computed by :mod:`symnav.planning.marching`, bit for bit):
``cost[i, j]`` is the travel cost from the source in cells, equal to the geodesic length wherever the path stays on
free cells (about 1 % above the Euclidean distance in open space). A field from the goal serves every agent cell,
so the navigator solves it once per plan and each step only walks down it (:meth:`DistanceField.path_from`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from symnav.planning.costmap import LETHAL, CostMap
from symnav.planning.marching import travel_time


@dataclass(frozen=True, eq=False)
class DistanceField:
    """Travel cost from ``source`` (map cell) over ``costmap``'s window: ``cost`` float64, inf where unreachable."""

    costmap: CostMap
    source: tuple[int, int]
    cost: np.ndarray

    def at(self, cell: tuple[int, int]) -> float:
        """The travel cost (cells) from the source to map cell ``cell``; inf outside the window or unreachable."""
        if not self.costmap.window.contains(cell):
            return math.inf
        return float(self.cost[self.costmap.window.local(cell)])

    def metres(self, cell: tuple[int, int]) -> float:
        """:meth:`at` in metres (the geodesic length where the path runs on free cells)."""
        return self.at(cell) * self.costmap.res

    def path_from(self, cell: tuple[int, int]) -> np.ndarray:
        """The (n, 2) int64 map cells from ``cell`` down to the source (both included), each step to the
        8-neighbour of least cost (a diagonal only where both cells beside it are reachable); empty if ``cell`` is
        unreachable."""
        if not math.isfinite(self.at(cell)):
            return np.zeros((0, 2), dtype=np.int64)
        window = self.costmap.window
        return _descend(self.cost, cell[0] - window.i0, cell[1] - window.j0, window.i0, window.j0)


def distance_field(costmap: CostMap, source: tuple[int, int], limit: float = math.inf) -> DistanceField:
    """The fast-marching travel cost from ``source`` (a map cell inside the window, not lethal); a finite
    ``limit`` (cells) stops the march there, leaving costlier cells inf."""
    local = costmap.window.local(source)
    if not costmap.window.contains(source) or costmap.classes[local] == LETHAL:
        raise ValueError(f"source cell {source} must be a passable cell of the window {costmap.window}")
    cost = travel_time(costmap.classes, local, costmap.inflation_cost, limit)
    return DistanceField(costmap=costmap, source=source, cost=cost)


_STEPS = np.array([(-1, 0), (1, 0), (0, -1), (0, 1), (-1, -1), (-1, 1), (1, -1), (1, 1)], dtype=np.int64)


@njit(cache=True, nogil=True)
def _descend(cost, i, j, i0, j0):
    """Steepest descent over 8-neighbours from window cell (i, j) to the field's zero; returns the visited cells
    as map cells (the window's cell (0, 0) is map cell (i0, j0))."""
    h, w = cost.shape
    out = np.empty((256, 2), dtype=np.int64)
    n = 0
    while True:
        if n == out.shape[0]:
            grown = np.empty((2 * n, 2), dtype=np.int64)
            grown[:n] = out
            out = grown
        out[n, 0], out[n, 1] = i0 + i, j0 + j
        n += 1
        here = cost[i, j]
        if here <= 0.0:
            break
        best, bi, bj = here, -1, -1
        for k in range(8):
            a, b = i + _STEPS[k, 0], j + _STEPS[k, 1]
            if a < 0 or a >= h or b < 0 or b >= w:
                continue
            if k >= 4 and not (np.isfinite(cost[a, j]) and np.isfinite(cost[i, b])):
                continue  # no squeezing diagonally between two blocked cells
            if cost[a, b] < best:
                best, bi, bj = cost[a, b], a, b
        if bi < 0:
            break
        i, j = bi, bj
    return out[:n].copy()
