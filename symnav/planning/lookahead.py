"""The short-term goal: where along the path the local controller aims (docs/design.md, "Planner and local
controller": a short-term goal about 0.5 m along the path; OccAnt takes the point 0.5 m along its A* path,
Neural-SLAM the cell of least distance within reach).

The target, if the agent sees it within ``short_term_goal_m``. Else the point of least (bilinearly interpolated)
distance-field cost on the circle of that radius around the agent, among the points it sees that are at least as
far down the field as the discrete path gets within that length; the radius halves while none qualifies. Else the
farthest cell of the discrete path within that length that the agent sees, at worst the next one.

"Sees" means the straight segment from the agent's position passes no cell closer to an obstacle than the path
does over the same stretch, and only free cells when the path runs on free cells: no corner is cut, and an agent
that the path leads through inflated cells (out of them after a pose error, or through a tight door) keeps the
path's clearance. In open space the circle point is the point 0.5 m along the any-angle shortest path from where
the agent stands, so its bearing is the path's own direction, free of the jitter of the 8-connected cell path
(whose staircase would make the controller turn every other step).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from symnav.planning.config import PlannerConfig
from symnav.planning.costmap import segment_clear
from symnav.planning.geodesic import DistanceField


def short_term_goal_point(
    field: DistanceField, path: np.ndarray, position: tuple[float, float], cfg: PlannerConfig
) -> tuple[float, float]:
    """The point (row, column in cells, fractional; map frame) to steer to from ``position`` (same units), given
    ``path`` = ``field.path_from`` the agent's cell."""
    costmap, radius = field.costmap, cfg.short_term_goal_m / cfg.res
    window = costmap.window
    return _aim_along(
        field.cost, costmap.clearance, window.i0, window.j0, position[0], position[1], radius, path,
        cfg.inflation_radius_cells + 1e-6,  # free cells have clearance > the radius
    )  # fmt: skip


@njit(cache=True, nogil=True)
def _aim_along(cost, clearance, i0, j0, y, x, radius, path, keep_cap):
    """:func:`_aim` on the first stretch of ``path`` (map cells), up to 1.5 radii along it, in window cells, with
    its length so far and the clearance to keep (the least clearance of the path so far, capped at
    ``keep_cap``)."""
    n = path.shape[0]
    local = np.empty((n, 2), dtype=np.int64)
    along, keep = np.empty(n), np.empty(n)
    least, length, reach = np.inf, 0.0, 0
    for k in range(n):
        if k > 0:
            length += math.hypot(path[k, 0] - path[k - 1, 0], path[k, 1] - path[k - 1, 1])
        if length > 1.5 * radius:
            break
        local[k, 0], local[k, 1] = path[k, 0] - i0, path[k, 1] - j0
        along[k] = length
        least = min(least, clearance[local[k, 0], local[k, 1]])
        keep[k] = min(least, keep_cap)
        reach += 1
    return _aim(cost, clearance, i0, j0, y, x, radius, local[:reach], along[:reach], keep[:reach])


_CIRCLE_SAMPLES = 360  # directions tried for the short-term goal: one per degree
_ANGLES = 2.0 * np.pi * np.arange(_CIRCLE_SAMPLES) / _CIRCLE_SAMPLES
_CIRCLE = np.stack([np.sin(_ANGLES), np.cos(_ANGLES)], axis=1)  # (sin, cos) of each direction, looked up per step
_CIRCLE.setflags(write=False)


@njit(cache=True, nogil=True)
def _aim(cost, clearance, i0, j0, y, x, radius, path, along, keep, shortcut=True):
    """The module's rule. (y, x) and the result are map positions in cells; ``path`` the first window cells of the
    path (``along`` its length, ending at the target or 1.5 radii on), ``keep[k]`` the clearance (cells) a
    segment must keep to stand in for the path up to cell k. ``shortcut=False`` sorts every circle value even
    when a unique least one would come first anyway (the tests' reference)."""
    n = path.shape[0]
    ty, tx = path[n - 1, 0] + i0 + 0.5, path[n - 1, 1] + j0 + 0.5
    at_target = cost[path[n - 1, 0], path[n - 1, 1]] == 0.0 and along[n - 1] <= radius
    if at_target and segment_clear(clearance, i0, j0, y, x, ty, tx, keep[n - 1]):
        return ty, tx
    values, ys, xs = np.empty(_CIRCLE_SAMPLES), np.empty(_CIRCLE_SAMPLES), np.empty(_CIRCLE_SAMPLES)
    r = radius
    while r >= 1.0:
        on_path = path[np.searchsorted(along, r, side="right") - 1]
        bar = cost[on_path[0], on_path[1]] + 0.5  # as far down the field as the path gets in r (interpolation slack)
        for k in range(_CIRCLE_SAMPLES):
            ys[k], xs[k] = y + r * _CIRCLE[k, 0], x + r * _CIRCLE[k, 1]
            values[k] = _bilinear(cost, ys[k] - i0 - 0.5, xs[k] - j0 - 0.5)
        k = np.argmin(values)  # a unique least value comes first in any sort: most steps need no sort
        unique = shortcut and values[k] <= bar and np.count_nonzero(values == values[k]) == 1
        if unique and segment_clear(clearance, i0, j0, y, x, ys[k], xs[k], keep[n - 1]):
            return ys[k], xs[k]
        for k in np.argsort(values):
            if not values[k] <= bar:
                break
            if segment_clear(clearance, i0, j0, y, x, ys[k], xs[k], keep[n - 1]):
                return ys[k], xs[k]
        r /= 2.0
    for k in range(n - 1, 0, -1):
        if along[k] <= radius and segment_clear(
            clearance, i0, j0, y, x, path[k, 0] + i0 + 0.5, path[k, 1] + j0 + 0.5, keep[k]
        ):
            return path[k, 0] + i0 + 0.5, path[k, 1] + j0 + 0.5
    k = min(1, n - 1)
    return path[k, 0] + i0 + 0.5, path[k, 1] + j0 + 0.5


@njit(cache=True, nogil=True)
def _bilinear(grid, u, v):
    """``grid`` interpolated at (u, v) in index units (cell k's centre at k); inf unless all four cells around it
    are finite and inside."""
    a, b = int(math.floor(u)), int(math.floor(v))
    if a < 0 or b < 0 or a + 1 >= grid.shape[0] or b + 1 >= grid.shape[1]:
        return np.inf
    fu, fv = u - a, v - b
    top = grid[a, b] * (1.0 - fv) + grid[a, b + 1] * fv
    bottom = grid[a + 1, b] * (1.0 - fv) + grid[a + 1, b + 1] * fv
    value = top * (1.0 - fu) + bottom * fu
    return value if np.isfinite(value) else np.inf
