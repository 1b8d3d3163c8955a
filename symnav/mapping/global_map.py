"""The global map ``h_t`` (paper Sec. 3.1) and the mapper that builds it from depth frames and odometry.

``Mapper.maps`` is float32 (4, M, M) with values in {0, 1}: obstacle, explored, current location, visited. The map
frame is the episode's start frame with the agent starting at the centre cell, heading 0 (docs/architecture.md,
"Mapping"). Each step the pose estimate advances (:mod:`symnav.mapping.pose`), the frame is registered with it
(:mod:`symnav.mapping.projection`; obstacle and explored are sticky, as in ANS), the current-location channel is
the 3 x 3 block of cells around the agent's cell (as ANS draws it) and the visited channel gains the line of cells
from the previous estimated cell to the new one. The registration also keeps the bounding box of the explored
cells, so that the frontier need not scan the whole map for it (:func:`~symnav.mapping.frontier.frontier_mask`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from symnav.errors import SymnavError
from symnav.mapping.pose import PoseEstimator, PoseMode, ScanMatchConfig
from symnav.mapping.projection import DepthProjector, Scan, register
from symnav.sim.camera import CameraConfig

OBSTACLE, EXPLORED, LOCATION, VISITED = range(4)


@dataclass
class MapperConfig:
    """Global map size and resolution, the projection's range and obstacle band, and how the pose is estimated."""

    map_size: int = 961
    res: float = 0.05
    vision_range_m: float = 3.25
    obstacle_band_m: tuple[float, float] = (0.2, 1.5)
    pose_mode: PoseMode = "scanmatch"
    scanmatch: ScanMatchConfig = field(default_factory=ScanMatchConfig)

    def __post_init__(self) -> None:
        if self.map_size < 3 or self.res <= 0 or self.vision_range_m <= 0:
            raise SymnavError(
                f"mapper map_size must be >= 3 and res, vision_range_m positive; got {self.map_size}, {self.res}, "
                f"{self.vision_range_m}."
            )
        low, high = self.obstacle_band_m
        if not 0 <= low < high:
            raise SymnavError(f"mapper obstacle_band_m must be (low, high) with 0 <= low < high, got {low, high}.")

    def start_pose(self) -> np.ndarray:
        """The map-frame pose of the episode's start: the centre of cell (M // 2, M // 2), heading 0."""
        centre = (self.map_size // 2 + 0.5) * self.res
        return np.array([centre, centre, 0.0])


class Mapper:
    """Builds the 4-channel global map and the pose estimate of one episode from depth and odometry.

    ``maps`` (4, M, M) float32, ``pose`` the map-frame estimate (a copy), ``agent_cell`` its (i, j) cell, clamped
    to the map should the estimate leave it, ``explored_box`` the box of the explored cells.
    """

    def __init__(self, cfg: MapperConfig, camera: CameraConfig):
        self.cfg = cfg
        shape = (cfg.map_size, cfg.map_size)
        self.maps = np.zeros((4, *shape), dtype=np.float32)
        match_range = cfg.scanmatch.match_range_m if cfg.pose_mode == "scanmatch" else 0.0
        self._projector = DepthProjector(camera, cfg.vision_range_m, cfg.obstacle_band_m, match_range)
        self._estimator = PoseEstimator(cfg.pose_mode, cfg.scanmatch, shape, cfg.res, cfg.vision_range_m)
        self.agent_cell = (cfg.map_size // 2, cfg.map_size // 2)
        self._explored_box = np.array([cfg.map_size, 0, cfg.map_size, 0])  # rows r0:r1, columns c0:c1

    @property
    def pose(self) -> np.ndarray:
        """The estimated map-frame pose (x, y, theta)."""
        return self._estimator.pose.copy()

    @property
    def explored_box(self) -> tuple[slice, slice] | None:
        """The rows and columns of the smallest box holding every explored cell; None before any."""
        r0, r1, c0, c1 = self._explored_box.tolist()
        return (slice(r0, r1), slice(c0, c1)) if r0 < r1 else None

    def reset(self, depth: np.ndarray) -> None:
        """Start a new episode at the map centre and map its first frame."""
        self.maps.fill(0.0)
        self._explored_box[:] = (self.cfg.map_size, 0, self.cfg.map_size, 0)
        self._estimator.reset(self.cfg.start_pose())
        self._register(self._projector.project(depth))
        self.agent_cell = self._cell_of(self._estimator.pose)
        self._mark_location(self.agent_cell)
        self.maps[VISITED][self.agent_cell] = 1.0

    def update(self, depth: np.ndarray, odometry: np.ndarray, true_delta: np.ndarray | None = None) -> None:
        """One step: move the pose estimate by this step's motion, then map the new frame."""
        scan = self._projector.project(depth)
        self._estimator.step(scan, odometry, true_delta)
        self._register(scan)
        (i0, j0), (i1, j1) = self.agent_cell, self._cell_of(self._estimator.pose)
        self.agent_cell = (i1, j1)
        _move_marks(self.maps[LOCATION], self.maps[VISITED], i0, j0, i1, j1)

    def _register(self, scan: Scan) -> None:
        new_obstacles = register(
            scan, self._estimator.pose, self.cfg.res, self.maps[OBSTACLE], self.maps[EXPLORED], self._explored_box
        )
        self._estimator.observe_obstacles(new_obstacles)

    def _cell_of(self, pose: np.ndarray) -> tuple[int, int]:
        """The map cell of a pose, clamped to the map so that the marks stay on it."""
        last = self.cfg.map_size - 1
        x, y, _ = pose.tolist()
        i = math.floor(y / self.cfg.res)
        j = math.floor(x / self.cfg.res)
        return min(max(i, 0), last), min(max(j, 0), last)

    def _mark_location(self, cell: tuple[int, int]) -> None:
        i, j = cell
        self.maps[LOCATION][max(i - 1, 0) : i + 2, max(j - 1, 0) : j + 2] = 1.0


@njit(cache=True, nogil=True)
def _move_marks(location, visited, i0, j0, i1, j1):
    """One step's marks in one call: the 3 x 3 location block moves from cell (i0, j0) to (i1, j1) and the visited
    channel gains the line between them."""
    rows, cols = location.shape
    location[max(i0 - 1, 0) : min(i0 + 2, rows), max(j0 - 1, 0) : min(j0 + 2, cols)] = 0.0
    location[max(i1 - 1, 0) : min(i1 + 2, rows), max(j1 - 1, 0) : min(j1 + 2, cols)] = 1.0
    _draw_line(visited, i0, j0, i1, j1)


@njit(cache=True, nogil=True)
def _draw_line(grid, i0, j0, i1, j1):
    """Set the cells of the Bresenham line from (i0, j0) to (i1, j1), both ends included."""
    di, dj = abs(i1 - i0), -abs(j1 - j0)
    si = 1 if i0 < i1 else -1
    sj = 1 if j0 < j1 else -1
    err = di + dj
    i, j = i0, j0
    while True:
        grid[i, j] = 1.0
        if i == i1 and j == j1:
            return
        e2 = 2 * err
        if e2 >= dj:
            err += dj
            i += si
        if e2 <= di:
            err += di
            j += sj
