"""The depth camera: exact 2.5-D ray casting of a scene's obstacle prisms and its floor (docs/design.md, "Simulator").

Obstacle cells are square prisms from the floor (z = 0) to ``WALL_HEIGHT_M``; the floor is flat; there is no
ceiling. All pixels of one image column share one horizontal direction, so one exact grid traversal per column
(Amanatides & Woo's DDA) finds the first obstacle-cell boundary along it; each pixel then hits the floor (if its
floor point comes first), that wall face (if the ray's height there is within [0, WALL_HEIGHT_M]), or nothing: a
ray passing over the wall tops never comes down again (the camera is below them), and reads ``max_depth_m``.

Ray parameter: a pixel ray is ``C + t (D_u, -s_v)`` with ``D_u`` the column's horizontal direction scaled so that
its forward component is 1 and ``s_v`` the row's downward slope, so ``t`` is the z-depth (along the optical axis)
that the camera returns, as Habitat's depth sensor does. Cells outside the grid count as solid (as in ``Scene``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numba
import numpy as np

from symnav.errors import SymnavError
from symnav.world.scene import WALL_HEIGHT_M

#: What a pixel ray hits (:func:`pixel_hit`).
HIT_NONE, HIT_FLOOR, HIT_WALL = 0, 1, 2


@dataclass(frozen=True)
class CameraConfig:
    """A forward-looking pinhole depth camera without tilt (docs/architecture.md, "Simulator").

    Its rays come from ``hfov_deg`` (square pixels, centred principal point), or from a calibrated camera's
    ``fx, fy, cx, cy`` in pixels when all four are given (OpenCV's convention: the centre of pixel column ``u`` is
    at ``u``, so the centred camera has ``cx = W / 2 - 0.5``); see docs/robot.md.
    """

    height_m: float = 1.25  # above the floor
    hfov_deg: float = 90.0
    width: int = 128  # pixels
    height: int = 128  # pixels
    max_depth_m: float = 10.0
    depth_noise_std: float = 0.0  # of the multiplicative Gaussian depth noise, 0 = exact depth
    fx: float | None = None  # focal lengths and principal point in pixels: all four, or none (= from hfov_deg)
    fy: float | None = None
    cx: float | None = None
    cy: float | None = None

    def __post_init__(self) -> None:
        checks = [
            (0.0 < self.height_m < WALL_HEIGHT_M, f"height_m must lie in (0, {WALL_HEIGHT_M}) m (below wall tops)"),
            (0.0 < self.hfov_deg < 180.0, "hfov_deg must lie in (0, 180)"),
            (self.width >= 1 and self.height >= 1, "width and height must be at least 1 pixel"),
            (self.max_depth_m > 0.0, "max_depth_m must be positive"),
            (self.depth_noise_std >= 0.0, "depth_noise_std must be zero or positive"),
            (self.calibrated or (self.fx, self.fy, self.cx, self.cy) == (None,) * 4,
             "give all four of fx, fy, cx, cy (a calibration) or none of them (rays from hfov_deg)"),
            (not self.calibrated or (self.fx > 0.0 and self.fy > 0.0), "fx and fy must be positive"),
            (not self.calibrated or math.isfinite(self.cx + self.cy), "cx and cy must be finite"),
        ]
        for ok, rule in checks:
            if not ok:
                raise SymnavError(f"camera config {self} is invalid: {rule}; fix that key.")

    @property
    def calibrated(self) -> bool:
        """Whether ``fx, fy, cx, cy`` are given (and replace ``hfov_deg``)."""
        return None not in (self.fx, self.fy, self.cx, self.cy)

    @property
    def focal_px(self) -> float:
        """``f = (W / 2) / tan(hfov / 2)`` in pixels; pixels are square."""
        return (self.width / 2.0) / math.tan(math.radians(self.hfov_deg) / 2.0)

    def intrinsics(self) -> tuple[float, float, float, float]:
        """``(fx, fy, cx, cy)`` in pixels (OpenCV's convention): the calibration, or the ``hfov_deg`` camera's."""
        if self.calibrated:
            return float(self.fx), float(self.fy), float(self.cx), float(self.cy)
        return self.focal_px, self.focal_px, self.width / 2.0 - 0.5, self.height / 2.0 - 0.5

    def column_offsets(self) -> np.ndarray:
        """Rightward slope ``(u + 0.5 - W / 2) / f`` of each column's centre ray (``(u - cx) / fx`` calibrated)."""
        if self.calibrated:
            return (np.arange(self.width) - self.cx) / self.fx
        return (np.arange(self.width) + 0.5 - self.width / 2.0) / self.focal_px

    @property
    def nearest_floor_m(self) -> float:
        """The distance of the nearest floor the camera sees: its height over the slope of its lowest pixel row."""
        return self.height_m / float(self.row_slopes().max())

    def row_slopes(self) -> np.ndarray:
        """Downward slope ``(v + 0.5 - H / 2) / f`` of each row's centre ray, row 0 the top (``(v - cy) / fy``
        calibrated)."""
        if self.calibrated:
            return (np.arange(self.height) - self.cy) / self.fy
        return (np.arange(self.height) + 0.5 - self.height / 2.0) / self.focal_px


class ColumnHits(NamedTuple):
    """Per image column: direction ``D_u`` (dir_x, dir_y), z-depth ``t_wall`` of the first obstacle boundary
    (inf if none within max depth) and that obstacle cell (cell_i, cell_j; possibly outside the grid).
    A named tuple, so that numba kernels take it whole."""

    dir_x: np.ndarray
    dir_y: np.ndarray
    t_wall: np.ndarray
    cell_i: np.ndarray
    cell_j: np.ndarray


@numba.njit(cache=True)
def first_obstacle(obstacle, res, x, y, dx, dy, t_limit):
    """Amanatides-Woo traversal from (x, y) along (dx, dy): ``(t, i, j)`` where the segment first enters an
    obstacle cell (i, j), ``t`` in units of (dx, dy); ``(inf, -1, -1)`` if that is beyond ``t_limit``."""
    h, w = obstacle.shape
    i = int(math.floor(y / res))
    j = int(math.floor(x / res))
    if i < 0 or j < 0 or i >= h or j >= w or obstacle[i, j]:
        return 0.0, i, j
    step_i = 1 if dy > 0 else -1
    step_j = 1 if dx > 0 else -1
    far_i = 1 if dy > 0 else 0  # which boundary of the current cell the ray leaves through
    far_j = 1 if dx > 0 else 0
    tx = ((j + far_j) * res - x) / dx if dx != 0 else math.inf
    ty = ((i + far_i) * res - y) / dy if dy != 0 else math.inf
    while True:
        if tx <= ty:
            t = tx
            j += step_j
            tx = ((j + far_j) * res - x) / dx
        else:
            t = ty
            i += step_i
            ty = ((i + far_i) * res - y) / dy
        if t > t_limit:
            return math.inf, -1, -1
        if i < 0 or j < 0 or i >= h or j >= w or obstacle[i, j]:
            return t, i, j


@numba.njit(cache=True)
def pixel_hit(t_wall, slope, t_floor, cam_h, wall_h):
    """``(t, kind)`` for the ray of downward ``slope`` in a column whose first obstacle boundary is at
    z-depth ``t_wall``: the floor, the wall face, or nothing (``(inf, HIT_NONE)``). ``t_floor`` is the row's
    floor depth (:func:`floor_depths`)."""
    if slope > 0.0 and t_floor <= t_wall:
        return t_floor, HIT_FLOOR
    if t_wall < math.inf and cam_h - t_wall * slope <= wall_h:
        return t_wall, HIT_WALL
    return math.inf, HIT_NONE


def floor_depths(slopes: np.ndarray, cam_h: float) -> np.ndarray:
    """Per row of downward ``slopes``, the z-depth ``cam_h / slope`` at which its ray meets the floor (inf for the
    rows that never do): constants of the camera, which :func:`pixel_hit` takes rather than divides per pixel."""
    depths = np.full(slopes.shape, np.inf)
    np.divide(cam_h, slopes, out=depths, where=slopes > 0.0)
    return depths


@numba.njit(cache=True)
def _cast_columns(obstacle, res, x, y, theta, offsets, t_limit, hits):
    c, s = math.cos(theta), math.sin(theta)
    for u in range(offsets.shape[0]):
        # heading (c, s) plus offset times the rightward unit vector (s, -c)
        dx = c + offsets[u] * s
        dy = s - offsets[u] * c
        hits.dir_x[u], hits.dir_y[u] = dx, dy
        hits.t_wall[u], hits.cell_i[u], hits.cell_j[u] = first_obstacle(obstacle, res, x, y, dx, dy, t_limit)


@numba.njit(cache=True)
def _shade(t_wall, slopes, t_floor, cam_h, wall_h, max_depth, depth):
    for v in range(slopes.shape[0]):
        for u in range(t_wall.shape[0]):
            t, _ = pixel_hit(t_wall[u], slopes[v], t_floor[v], cam_h, wall_h)
            depth[v, u] = min(t, max_depth)


class DepthCamera:
    """Renders z-depth images (float32, metres, in (0, max_depth]) of a scene from a pose."""

    def __init__(self, cfg: CameraConfig):
        self.cfg = cfg
        self.offsets = cfg.column_offsets()
        self.slopes = cfg.row_slopes()
        self.floor_depths = floor_depths(self.slopes, cfg.height_m)
        w = cfg.width
        self._hits = ColumnHits(np.empty(w), np.empty(w), np.empty(w), np.empty(w, np.int64), np.empty(w, np.int64))

    def cast(self, obstacle: np.ndarray, res: float, pose: np.ndarray) -> ColumnHits:
        """One grid traversal per image column from the camera at ``pose`` (x, y, theta). The hits are the
        camera's buffers: the next :meth:`cast` overwrites them."""
        x, y, theta = float(pose[0]), float(pose[1]), float(pose[2])
        _cast_columns(obstacle, res, x, y, theta, self.offsets, self.cfg.max_depth_m, self._hits)
        return self._hits

    def shade(self, hits: ColumnHits, rng: np.random.Generator | None = None) -> np.ndarray:
        """The depth image of ``hits``; with ``depth_noise_std`` > 0 every return is scaled by 1 + std N(0, 1)
        drawn from ``rng`` (rays without a return keep ``max_depth_m``)."""
        cfg = self.cfg
        depth = np.empty((cfg.height, cfg.width), dtype=np.float32)
        _shade(hits.t_wall, self.slopes, self.floor_depths, cfg.height_m, WALL_HEIGHT_M, cfg.max_depth_m, depth)
        if cfg.depth_noise_std > 0.0:
            if rng is None:
                raise SymnavError("depth noise needs a random generator; pass rng to DepthCamera.shade.")
            noisy = depth * (1.0 + cfg.depth_noise_std * rng.standard_normal(depth.shape, dtype=np.float32))
            depth = np.where(depth < cfg.max_depth_m, np.clip(noisy, 1e-3, cfg.max_depth_m), depth)
        return depth

    def render(self, obstacle: np.ndarray, res: float, pose: np.ndarray, rng=None) -> np.ndarray:
        """``shade(cast(...))``: the depth image seen from ``pose``."""
        return self.shade(self.cast(obstacle, res, pose), rng)
