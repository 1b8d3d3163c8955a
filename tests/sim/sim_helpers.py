"""Scenes for the simulator tests, built directly from numpy arrays, and brute-force geometric references
(a uniquely named module: test folders have no __init__.py)."""

from __future__ import annotations

import numpy as np

from symnav.world.scene import WALL_HEIGHT_M, Scene

RES = 0.05


def walled(h: int, w: int) -> np.ndarray:
    """An (h, w) obstacle grid: free inside a one-cell border wall."""
    obstacle = np.zeros((h, w), dtype=bool)
    obstacle[[0, -1], :] = obstacle[:, [0, -1]] = True
    return obstacle


def clutter(obstacle: np.ndarray, rng: np.random.Generator, blocks: int, max_side: int = 8) -> np.ndarray:
    h, w = obstacle.shape
    for _ in range(blocks):
        bh, bw = rng.integers(1, max_side + 1, size=2)
        i, j = rng.integers(1, h - bh), rng.integers(1, w - bw)
        obstacle[i : i + bh, j : j + bw] = True
    return obstacle


def cluttered_room() -> Scene:
    """A 6 m x 8 m walled room with 30 random blocks up to 0.4 m."""
    return Scene("cluttered", "test", clutter(walled(120, 160), np.random.default_rng(7), 30))


def disk_clearance(obstacle: np.ndarray, x: float, y: float) -> float:
    """Distance from (x, y) to the nearest obstacle cell, over every cell (no search window)."""
    ii, jj = np.nonzero(obstacle)
    gx = np.maximum.reduce([jj * RES - x, np.zeros(len(jj)), x - (jj + 1) * RES])
    gy = np.maximum.reduce([ii * RES - y, np.zeros(len(ii)), y - (ii + 1) * RES])
    return float(np.hypot(gx, gy).min())


def brute_force_view(obstacle: np.ndarray, pose, cam, vision_range: float):
    """Depth image and seen cells of ``pose``, every pixel ray intersected with every obstacle prism (3-D slab
    test) and the floor; independent of the renderer's grid traversal."""
    x, y, th = pose
    f = (cam.width / 2) / np.tan(np.radians(cam.hfov_deg) / 2)
    right = (np.arange(cam.width) + 0.5 - cam.width / 2) / f
    down = (np.arange(cam.height) + 0.5 - cam.height / 2) / f
    ii, jj = np.nonzero(obstacle)
    lo = np.stack([jj * RES, ii * RES, np.zeros(len(ii))], 1)
    hi = np.stack([(jj + 1) * RES, (ii + 1) * RES, np.full(len(ii), WALL_HEIGHT_M)], 1)
    depth = np.empty((cam.height, cam.width))
    seen = np.zeros(obstacle.shape, dtype=bool)
    origin = np.array([x, y, cam.height_m])
    for u, r in enumerate(right):
        dx, dy = np.cos(th) + r * np.sin(th), np.sin(th) - r * np.cos(th)
        d = np.stack([np.full_like(down, dx), np.full_like(down, dy), -down], 1)[:, None, :]  # (rows, 1, 3)
        with np.errstate(divide="ignore", invalid="ignore"):
            a, b = (lo - origin) / d, (hi - origin) / d
        t_in = np.nanmax(np.minimum(a, b), axis=2)
        t_out = np.nanmin(np.maximum(a, b), axis=2)
        t_box = np.where((t_in <= t_out) & (t_out >= 0), np.maximum(t_in, 0), np.inf)  # (rows, cells)
        k = np.argmin(t_box, axis=1)
        t_wall = t_box[np.arange(len(down)), k]
        with np.errstate(divide="ignore"):
            t_floor = np.where(down > 0, cam.height_m / down, np.inf)
        t = np.minimum(t_floor, t_wall)
        depth[:, u] = np.minimum(t, cam.max_depth_m)
        near = (t * np.hypot(dx, dy) <= vision_range) & (t <= cam.max_depth_m)
        floor = near & (t_floor <= t_wall)
        seen[np.floor((y + t[floor] * dy) / RES).astype(int), np.floor((x + t[floor] * dx) / RES).astype(int)] = True
        seen[ii[k[near & ~floor]], jj[k[near & ~floor]]] = True
    return depth, seen
