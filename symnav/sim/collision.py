"""Exact collisions of the agent's disk with obstacle cells (docs/design.md, "Simulator": the agent stops where its
disk would first touch an obstacle).

The disk of radius r centred on p overlaps square cell Q iff dist(p, Q) < r, i.e. iff p lies in Q grown by r (a
rounded square: Q widened by r along x, Q widened by r along y, and four corner discs). A straight move
p0 + s d, s in [0, 1], first touches Q at the smallest s where the path enters one of those six shapes. Cells
outside the grid count as solid, as in ``Scene``.
"""

from __future__ import annotations

import math

import numba


@numba.njit(cache=True)
def _box_entry(x, y, dx, dy, x0, x1, y0, y1):
    """Smallest s in [0, 1] with (x + s dx, y + s dy) in the closed box, or inf (slab test)."""
    s_in, s_out = 0.0, 1.0
    for p, d, lo, hi in ((x, dx, x0, x1), (y, dy, y0, y1)):
        if d == 0.0:
            if p < lo or p > hi:
                return math.inf
        else:
            a, b = (lo - p) / d, (hi - p) / d
            s_in = max(s_in, min(a, b))
            s_out = min(s_out, max(a, b))
    return s_in if s_in <= s_out else math.inf


@numba.njit(cache=True)
def _disc_entry(x, y, dx, dy, cx, cy, r):
    """Smallest s in [0, 1] with (x + s dx, y + s dy) in the closed disc of centre (cx, cy), or inf."""
    ox, oy = x - cx, y - cy
    c = ox * ox + oy * oy - r * r
    if c <= 0.0:
        return 0.0
    a = dx * dx + dy * dy
    b = 2.0 * (ox * dx + oy * dy)
    disc = b * b - 4.0 * a * c
    if a == 0.0 or disc < 0.0:
        return math.inf
    s = (-b - math.sqrt(disc)) / (2.0 * a)
    return s if 0.0 <= s <= 1.0 else math.inf


@numba.njit(cache=True)
def _is_solid(obstacle, i, j):
    h, w = obstacle.shape
    return i < 0 or j < 0 or i >= h or j >= w or obstacle[i, j]


@numba.njit(cache=True)
def first_contact(obstacle, res, x, y, dx, dy, r):
    """Smallest s in [0, 1] at which the disk of radius ``r`` moving from (x, y) by s (dx, dy) touches an
    obstacle cell, or inf if the whole move is free."""
    i_lo = int(math.floor((min(y, y + dy) - r) / res))
    i_hi = int(math.floor((max(y, y + dy) + r) / res))
    j_lo = int(math.floor((min(x, x + dx) - r) / res))
    j_hi = int(math.floor((max(x, x + dx) + r) / res))
    best = math.inf
    for i in range(i_lo, i_hi + 1):
        for j in range(j_lo, j_hi + 1):
            if not _is_solid(obstacle, i, j):
                continue
            x0, x1, y0, y1 = j * res, (j + 1) * res, i * res, (i + 1) * res
            best = min(best, _box_entry(x, y, dx, dy, x0 - r, x1 + r, y0, y1))
            best = min(best, _box_entry(x, y, dx, dy, x0, x1, y0 - r, y1 + r))
            for cx, cy in ((x0, y0), (x1, y0), (x0, y1), (x1, y1)):
                best = min(best, _disc_entry(x, y, dx, dy, cx, cy, r))
    return best


@numba.njit(cache=True)
def clearance(obstacle, res, x, y, r):
    """Distance from (x, y) to the nearest obstacle cell, exact when it is at most ``r`` (else > r)."""
    best = math.inf
    for i in range(int(math.floor((y - r) / res)), int(math.floor((y + r) / res)) + 1):
        for j in range(int(math.floor((x - r) / res)), int(math.floor((x + r) / res)) + 1):
            if _is_solid(obstacle, i, j):
                gx = max(j * res - x, 0.0, x - (j + 1) * res)
                gy = max(i * res - y, 0.0, y - (i + 1) * res)
                best = min(best, math.hypot(gx, gy))
    return best
