"""Depth image -> point cloud -> agent frame -> global-map cells (paper Sec. 3.1, docs/design.md, "Mapping").

The ANS mapper turns each frame into an egocentric top-down grid ``p_t`` (obstacle, explored) and registers it
into the global map ``h_t`` with the pose estimate. Here, as in Occupancy Anticipation's analytic mapper, the
projection is geometric: a pixel's z-depth scales its ray into a camera-frame point, which gives the agent-frame
point (x forward, y left, z up; the camera is 1.25 m above the floor with no tilt). Points within the vision range
(horizontal distance <= 3.25 m) are explored; those 0.2-1.5 m above the floor are obstacles (one point marks a
cell); rays with no return (depth >= max_depth) and pixels with no reading (0 or NaN) are ignored. Obstacle
points beyond the vision range, up to the scan matcher's range, are kept for matching only
(:mod:`symnav.mapping.pose`).

The points are registered straight into the global map: each one is rotated and translated by the pose estimate
and binned to its map cell. This is exact (one quantisation, at the map cell) where building the egocentric grid
first and warping it onto the map quantises twice and resamples, and it is faster (one pass over the pixels, no
image warp). The obstacle and explored channels are sticky, as in ANS: a cell once seen stays set, so the order of
the points does not matter and a point equal to the last one of its image column (all the pixels of a wall face
in one column have one depth: most of a frame) reuses that one's cell.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from symnav.errors import SymnavError
from symnav.sim.camera import CameraConfig


@dataclass(frozen=True)
class Scan:
    """One frame's valid points in the agent frame.

    ``points`` (N, 2) float64 are (forward, left) metres, in the pixels' row-major order; ``obstacle`` (N,) bool
    marks the points in the obstacle height band, ``in_range`` (N,) bool those within the vision range, the ones
    that are mapped (the others, up to the projector's ``match_range_m``, serve the scan matcher only), and
    ``column`` (N,) int64 is each point's image column, of ``width`` columns. The arrays are views of the
    projector's buffers: the next :meth:`DepthProjector.project` overwrites them.
    """

    points: np.ndarray
    obstacle: np.ndarray
    in_range: np.ndarray
    column: np.ndarray
    width: int


class DepthProjector:
    """Projects z-depth images of one camera into agent-frame :class:`Scan` s."""

    def __init__(
        self, camera: CameraConfig, vision_range_m: float, obstacle_band_m: tuple[float, float],
        match_range_m: float = 0.0,
    ):
        self.shape = (int(camera.height), int(camera.width))
        # Pixel (v, u) looks along camera (right, down, forward) = (ray_right[u], ray_down[v], 1), as the simulator.
        self._ray_right = camera.column_offsets()
        self._ray_down = camera.row_slopes()
        self._camera_height = float(camera.height_m)
        self._max_depth = float(camera.max_depth_m)
        self._range = float(vision_range_m)
        self._keep_range = max(float(match_range_m), self._range)
        self._band = (float(obstacle_band_m[0]), float(obstacle_band_m[1]))
        n = camera.height * camera.width
        self._points = np.empty((n, 2), dtype=np.float64)
        self._obstacle = np.empty(n, dtype=np.bool_)
        self._in_range = np.empty(n, dtype=np.bool_)
        self._column = np.empty(n, dtype=np.int64)

    def project(self, depth: np.ndarray) -> Scan:
        if depth.shape != self.shape:
            raise SymnavError(
                f"depth image has shape {depth.shape} but the camera is {self.shape}; pass the simulator's depth "
                "with the mapper built from the same CameraConfig."
            )
        n = _project(
            depth, self._ray_right, self._ray_down, self._camera_height, self._max_depth, self._range,
            self._keep_range, self._band[0], self._band[1], self._points, self._obstacle, self._in_range,
            self._column,
        )
        return Scan(self._points[:n], self._obstacle[:n], self._in_range[:n], self._column[:n], self.shape[1])


def register(
    scan: Scan, pose: np.ndarray, res: float, obstacle_map: np.ndarray, explored_map: np.ndarray,
    explored_box: np.ndarray | None = None,
) -> np.ndarray:
    """Mark ``scan`` seen from map-frame ``pose`` in the two channels; return the (K, 2) newly set obstacle cells.

    Points that fall outside the map are dropped. ``explored_box``, int64 (r0, r1, c0, c1): the rows [r0, r1) and
    columns [c0, c1) of a box holding the explored cells (empty while r0 >= r1), grown in place by the cells this
    scan newly explores.
    """
    new_cells = np.empty((len(scan.points), 2), dtype=np.int64)
    box = np.array([explored_map.shape[0], 0, explored_map.shape[1], 0]) if explored_box is None else explored_box
    k = _register(
        scan.points, scan.obstacle, scan.in_range, scan.column, scan.width, float(pose[0]), float(pose[1]),
        float(pose[2]), res, obstacle_map, explored_map, new_cells, box,
    )
    return new_cells[:k]


@njit(cache=True, nogil=True)
def _project(depth, ray_right, ray_down, camera_height, max_depth, vision_range, keep_range, band_lo, band_hi,
             points, obstacle, in_range, column):
    rows, cols = depth.shape
    range_sq = vision_range * vision_range
    keep_sq = keep_range * keep_range
    n = 0
    for v in range(rows):
        height_slope = ray_down[v]
        for u in range(cols):
            d = depth[v, u]
            if not 0.0 < d < max_depth:  # no reading (0, NaN) or no return
                continue
            left = -ray_right[u] * d
            dist_sq = d * d + left * left
            if dist_sq > keep_sq:
                continue
            height = camera_height - height_slope * d
            points[n, 0] = d
            points[n, 1] = left
            obstacle[n] = band_lo <= height <= band_hi
            in_range[n] = dist_sq <= range_sq
            column[n] = u
            n += 1
    return n


@njit(cache=True, nogil=True)
def _register(points, obstacle, in_range, column, width, x, y, theta, res, obstacle_map, explored_map, new_cells,
              box):
    rows, cols = obstacle_map.shape
    r0, r1, c0, c1 = box[0], box[1], box[2], box[3]
    c, s = np.cos(theta), np.sin(theta)
    last = np.full((width, 2), np.nan)  # per image column: its last point (forward, left) ...
    cell = np.empty((width, 2), dtype=np.int64)  # ... and that point's cell, -1 off the map
    k = 0
    for p in range(points.shape[0]):
        if not in_range[p]:
            continue
        fwd, left, u = points[p, 0], points[p, 1], column[p]
        if fwd == last[u, 0] and left == last[u, 1]:
            i, j = cell[u, 0], cell[u, 1]
            if i < 0:
                continue
        else:
            j = int(np.floor((x + fwd * c - left * s) / res))
            i = int(np.floor((y + fwd * s + left * c) / res))
            last[u, 0], last[u, 1] = fwd, left
            if i < 0 or i >= rows or j < 0 or j >= cols:
                cell[u, 0] = -1
                continue
            cell[u, 0], cell[u, 1] = i, j
            if explored_map[i, j] != 1.0:  # newly explored: the box may grow
                explored_map[i, j] = 1.0
                r0, r1, c0, c1 = min(r0, i), max(r1, i + 1), min(c0, j), max(c1, j + 1)
        if obstacle[p] and obstacle_map[i, j] == 0.0:
            obstacle_map[i, j] = 1.0
            new_cells[k, 0] = i
            new_cells[k, 1] = j
            k += 1
    box[0], box[1], box[2], box[3] = r0, r1, c0, c1
    return k
