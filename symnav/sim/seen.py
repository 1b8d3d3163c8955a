"""The ground-truth seen grid: the paper's area-seen metric (docs/design.md, "Ground-truth seen map").

Every scene cell hit by a depth point within the vision range (3.25 m, horizontal distance from the agent) is
seen, floor or obstacle face alike, accumulated over an episode with the true pose. The points are exactly the
camera's pixel returns (one per pixel, noise-free), recomputed from the renderer's per-column hits.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from symnav.sim.camera import HIT_NONE, HIT_WALL, ColumnHits, DepthCamera, pixel_hit
from symnav.world.scene import WALL_HEIGHT_M


@numba.njit(cache=True)
def _mark(seen, res, x, y, hits, slopes, cam_h, wall_h, t_max, vision_range):
    # Rows are scanned bottom-up (slopes decreasing): the floor points recede until the first row that reaches
    # the column's wall (or passes over it); no row above that one reaches the floor again.
    h, w = seen.shape
    dir_x, dir_y, t_wall, cell_i, cell_j = hits
    for u in range(t_wall.shape[0]):
        norm = math.hypot(dir_x[u], dir_y[u])  # horizontal metres per unit z-depth
        for v in range(slopes.shape[0] - 1, -1, -1):
            t, kind = pixel_hit(t_wall[u], slopes[v], cam_h, wall_h)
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
    _mark(seen, res, x, y, hits, camera.slopes, cfg.height_m, WALL_HEIGHT_M, cfg.max_depth_m, vision_range_m)
