"""The ground-truth seen grid: the paper's area-seen metric (docs/design.md, "Ground-truth seen map").

Every scene cell hit by a depth point within the vision range (3.25 m, horizontal distance from the agent) is
seen, floor or obstacle face alike, accumulated over an episode with the true pose. The points are exactly the
camera's pixel returns (one per pixel, noise-free), recomputed from the renderer's per-column hits.

:func:`full_turn_view` is the same sensor idealised as a full turn on the spot (2-D rays, floor from the camera's
nearest floor row out to the vision range, and the first wall hit): the view the oracle scores, and, from every
navigable place, the floor's seeable area (:func:`seeable_mask`), the denominator of the coverage ratio.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from symnav.sim.camera import HIT_NONE, HIT_WALL, ColumnHits, DepthCamera, pixel_hit
from symnav.world.scene import WALL_HEIGHT_M


@numba.njit(cache=True)
def _mark(seen, res, x, y, hits, slopes, t_floor, cam_h, wall_h, t_max, vision_range):
    # Rows are scanned bottom-up (slopes decreasing): the floor points recede until the first row that reaches
    # the column's wall (or passes over it); no row above that one reaches the floor again.
    h, w = seen.shape
    dir_x, dir_y, t_wall, cell_i, cell_j = hits
    for u in range(t_wall.shape[0]):
        norm = math.hypot(dir_x[u], dir_y[u])  # horizontal metres per unit z-depth
        for v in range(slopes.shape[0] - 1, -1, -1):
            t, kind = pixel_hit(t_wall[u], slopes[v], t_floor[v], cam_h, wall_h)
            if kind == HIT_NONE or t > t_max or t * norm > vision_range:
                break
            if kind == HIT_WALL:
                i, j = cell_i[u], cell_j[u]
            else:
                i = int(math.floor((y + t * dir_y[u]) / res))
                j = int(math.floor((x + t * dir_x[u]) / res))
            if 0 <= i < h and 0 <= j < w:
                seen[i, j] = True
            if kind == HIT_WALL:
                break


def mark_seen(
    seen: np.ndarray, res: float, pose: np.ndarray, hits: ColumnHits, camera: DepthCamera, vision_range_m: float
) -> None:
    """Set ``seen`` (bool grid of the scene) True at every cell a pixel of ``hits`` (cast at ``pose``) hits
    within ``vision_range_m`` of the agent."""
    cfg = camera.cfg
    x, y = float(pose[0]), float(pose[1])
    _mark(
        seen, res, x, y, hits, camera.slopes, camera.floor_depths, cfg.height_m, WALL_HEIGHT_M, cfg.max_depth_m,
        vision_range_m,
    )


NO_MASK = np.zeros((0, 0), dtype=np.bool_)  # full_turn_view marks no cells


@numba.njit(cache=True, nogil=True)
def full_turn_view(obstacle, seen, res, xs, ys, near, far, rays, visible):
    """For each viewpoint ``(xs[k], ys[k])`` (scene metres), the area (m2) of the cells not in ``seen`` that a full
    turn there sees: the floor cells from ``near`` to ``far`` metres along each of ``rays`` rays and the first
    obstacle cell within ``far``, each cell counted once per viewpoint. Every cell seen from any viewpoint is also
    set in ``visible`` (the obstacle grid's shape; :data:`NO_MASK` to mark none)."""
    h, w = obstacle.shape
    mark = visible.shape[0] > 0
    stamp = np.zeros((h, w), dtype=np.int32)
    out = np.zeros(xs.shape[0])
    step = 0.5 * res
    for k in range(xs.shape[0]):
        count = 0
        for r in range(rays):
            angle = 2.0 * math.pi * r / rays
            dx, dy = math.cos(angle), math.sin(angle)
            t = 0.0
            while t <= far:
                i = int(math.floor((ys[k] + t * dy) / res))
                j = int(math.floor((xs[k] + t * dx) / res))
                if i < 0 or j < 0 or i >= h or j >= w:
                    break
                wall = obstacle[i, j]
                if (wall or t >= near) and stamp[i, j] != k + 1:
                    stamp[i, j] = k + 1
                    if not seen[i, j]:
                        count += 1
                    if mark:
                        visible[i, j] = True
                if wall:
                    break
                t += step
        out[k] = count * res * res
    return out


def seeable_mask(scene, near_m: float, range_m: float, spacing_m: float = 0.25, rays: int = 360) -> np.ndarray:
    """The cells of ``scene`` a full turn sees from some navigable place (:func:`full_turn_view`), the places
    being the navigable cells' centres on a ``spacing_m`` lattice: an area seen can exceed it only by what the
    lattice misses (a test bounds that on a room). Bool, the scene's shape."""
    step = max(1, int(round(spacing_m / scene.res)))
    lattice = np.zeros(scene.shape, dtype=bool)
    lattice[::step, ::step] = True
    rows, cols = np.nonzero(scene.navigable & lattice)
    visible = np.zeros(scene.shape, dtype=np.bool_)
    nothing = np.zeros(scene.shape, dtype=np.bool_)
    full_turn_view(scene.obstacle, nothing, scene.res, (cols + 0.5) * scene.res, (rows + 0.5) * scene.res,
                   near_m, range_m, rays, visible)
    return visible
