"""The map-frame pose estimate: oracle, odometry dead reckoning, or odometry corrected by scan matching.

ANS corrects the noisy odometry with a learned pose estimator (paper Sec. 3.1); symnav uses a classical
correction instead (docs/design.md, "Mapping"): correlative scan matching (Olson, ICRA 2009) of the current frame's
obstacle points against the map built so far, over a small window around the odometry prediction.

- Map side: a likelihood field ``exp(-d^2 / 2 sigma^2)`` of the distance ``d`` (cells) to the nearest mapped
  obstacle cell centre, truncated at ``3 sigma``. Obstacle cells are sticky, so the field is kept up to date
  incrementally: each newly mapped obstacle cell stamps its kernel with a max, which equals the field computed
  from a distance transform, at a cost proportional to the new cells only.
- Scan side: the frame's obstacle-band points up to ``match_range_m`` (5 m: beyond the 3.25 m that is mapped, walls
  mapped earlier from closer still constrain the pose), reduced to one keypoint (their centroid) per egocentric
  cell so that near walls, which cover many pixels, do not outweigh far ones.
- Each keypoint is weighted by its field value at the prediction. Keypoints on geometry the map does not hold yet
  weigh nothing (they would otherwise pull the pose toward the nearest old wall, along the directions the old
  walls leave free), and the count of supported keypoints decides whether the view can be matched at all.
- Objective: the weighted sum of the bilinearly interpolated field (in matched keypoints) minus a quadratic prior
  on the offset from the prediction, ``prior_weight`` keypoints at the window's edge. The prior holds the
  directions a scan leaves unconstrained (along a corridor, a lone wall) at the prediction; being fixed while the
  sum grows with the keypoints, it weighs little against a rich scan and much against a sparse one. Search: every
  pose of the lattice +-``window_cells`` x +-``window_deg`` in steps of one cell and one degree, then
  ``refinements`` times the 3 x 3 x 3 lattice of half the step around the best (2 refinements: 1/4 cell, 1/4 deg).
- Guard: the correction is taken only when ``min_points`` keypoints are supported and the objective beats the
  prediction's by ``min_gain`` keypoints; otherwise (empty or novel views, degenerate scans) the odometry
  prediction stands.

Matching every step (``every = 1``, the default) costs about 0.3 ms a step and pays: over 12 noisy 1000-step
episodes of the test rooms the median final position error was 0.10 m matching every step, 0.28 m every 2nd step
and 0.80 m every 3rd (odometry alone: about 3 m).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
from numba import njit

from symnav.errors import SymnavError
from symnav.mapping.projection import Scan
from symnav.sim.motion import compose, wrap_angle

PoseMode = Literal["oracle", "odometry", "scanmatch"]
POSE_MODES: tuple[str, ...] = ("oracle", "odometry", "scanmatch")


@dataclass
class ScanMatchConfig:
    """Settings of the scan-matching correction (``pose_mode = "scanmatch"``); see the module docs for each."""

    window_cells: int = 2
    window_deg: int = 2
    refinements: int = 2
    sigma_cells: float = 1.0
    prior_weight: float = 2.0
    min_points: int = 20
    min_gain: float = 0.5
    match_range_m: float = 5.0
    every: int = 1

    def __post_init__(self) -> None:
        if min(self.window_cells, self.window_deg, self.refinements, self.min_points) < 0 or self.every < 1:
            raise SymnavError(
                "scanmatch window_cells, window_deg, refinements and min_points must be >= 0 and every >= 1; got "
                f"{self.window_cells}, {self.window_deg}, {self.refinements}, {self.min_points}, {self.every}."
            )
        if self.sigma_cells <= 0 or self.prior_weight < 0 or self.match_range_m < 0:
            raise SymnavError(
                "scanmatch sigma_cells must be positive and prior_weight, match_range_m >= 0; got "
                f"{self.sigma_cells}, {self.prior_weight}, {self.match_range_m}."
            )


@dataclass(frozen=True)
class Match:
    """One scan match: the pose to use, the objective's gain over the prediction, whether the match was taken."""

    pose: np.ndarray
    gain: float
    accepted: bool


class ScanMatcher:
    """Correlative scan matching against a likelihood field of the mapped obstacles (see the module docs)."""

    def __init__(self, cfg: ScanMatchConfig, map_shape: tuple[int, int], res: float, vision_range_m: float):
        self.cfg = cfg
        self.res = res
        self.field = np.zeros(map_shape, dtype=np.float32)
        radius = int(np.ceil(3 * cfg.sigma_cells))
        offsets = np.arange(-radius, radius + 1)
        dist_sq = offsets[:, None] ** 2 + offsets[None, :] ** 2
        kernel = np.exp(-dist_sq / (2 * cfg.sigma_cells**2))
        self._kernel = np.where(dist_sq <= radius**2, kernel, 0.0).astype(np.float32)
        ego = int(np.ceil(max(vision_range_m, cfg.match_range_m) / res)) + 1
        self._ego_sums = np.zeros((ego, 2 * ego, 2), dtype=np.float64)
        self._ego_counts = np.zeros((ego, 2 * ego), dtype=np.int32)  # all zero between calls
        self._ego_touched = np.empty(ego * 2 * ego, dtype=np.int64)
        self._keypoints = np.empty((ego * 2 * ego, 2), dtype=np.float64)
        self._weights = np.empty(ego * 2 * ego, dtype=np.float64)
        self._step_th = np.radians(1.0)

    def reset(self) -> None:
        self.field.fill(0.0)

    def add_obstacles(self, cells: np.ndarray) -> None:
        """Stamp newly mapped obstacle cells (K, 2) into the likelihood field."""
        _stamp(self.field, cells, self._kernel)

    def match(self, scan: Scan, predicted: np.ndarray) -> Match:
        """Correct the odometry prediction ``predicted`` (map-frame pose) with ``scan``: its obstacle points reduced
        to their centroid per egocentric cell, those the field supports weighted by it."""
        cfg = self.cfg
        x, y, theta = predicted.tolist()
        k = _cell_centroids(
            scan.points, scan.obstacle, self.res, self._ego_sums, self._ego_counts, self._ego_touched, self._keypoints
        )
        n = _supported(self.field, self._keypoints, k, x, y, theta, 1.0 / self.res, self._weights)
        if n < max(cfg.min_points, 1):
            return Match(predicted, 0.0, False)
        keypoints, weights = self._keypoints[:n], self._weights[:n]
        step_xy, step_th = self.res, self._step_th
        edge_xy = max(cfg.window_cells, 1) * step_xy
        edge_th = max(cfg.window_deg, 1) * step_th
        dx, dy, dth, best, at_prediction = _search(
            self.field, keypoints, weights, x, y, theta, self.res, step_xy, step_th,
            cfg.window_cells, cfg.window_deg, cfg.refinements,
            cfg.prior_weight / edge_xy**2, cfg.prior_weight / edge_th**2,
        )
        gain = best - at_prediction
        if gain < cfg.min_gain:
            return Match(predicted, gain, False)
        return Match(np.array([x + dx, y + dy, wrap_angle(theta + dth)]), gain, True)


class PoseEstimator:
    """The agent's map-frame pose over one episode, in one of the :data:`POSE_MODES`."""

    def __init__(
        self, mode: str, cfg: ScanMatchConfig, map_shape: tuple[int, int], res: float, vision_range_m: float
    ):
        if mode not in POSE_MODES:
            raise SymnavError(f"pose_mode '{mode}' is unknown; use one of {', '.join(POSE_MODES)}.")
        self.mode = mode
        self.matcher = ScanMatcher(cfg, map_shape, res, vision_range_m) if mode == "scanmatch" else None
        self.pose = np.zeros(3)
        self.steps = 0

    def reset(self, start: np.ndarray) -> None:
        self.pose = np.asarray(start, dtype=np.float64).copy()
        self.steps = 0
        if self.matcher is not None:
            self.matcher.reset()

    def step(self, scan: Scan, odometry: np.ndarray, true_delta: np.ndarray | None) -> np.ndarray:
        """Advance the estimate by one step's body-frame motion ``(fwd, left, dtheta)`` and return it."""
        self.steps += 1
        if self.mode == "oracle":
            if true_delta is None:
                raise SymnavError("pose_mode 'oracle' needs the true body-frame motion; pass true_delta to update.")
            self.pose = compose(self.pose, true_delta)
            return self.pose
        self.pose = compose(self.pose, odometry)
        if self.matcher is not None and self.steps % self.matcher.cfg.every == 0:
            self.pose = self.matcher.match(scan, self.pose).pose
        return self.pose

    def observe_obstacles(self, cells: np.ndarray) -> None:
        """Take the obstacle cells (K, 2) that the last registration added to the map."""
        if self.matcher is not None:
            self.matcher.add_obstacles(cells)


@njit(cache=True, nogil=True)
def _stamp(field, cells, kernel):
    rows, cols = field.shape
    radius = kernel.shape[0] // 2
    for c in range(cells.shape[0]):
        ci, cj = cells[c, 0], cells[c, 1]
        for a in range(-radius, radius + 1):
            i = ci + a
            if i < 0 or i >= rows:
                continue
            for b in range(-radius, radius + 1):
                j = cj + b
                if 0 <= j < cols:
                    value = kernel[a + radius, b + radius]
                    if value > field[i, j]:
                        field[i, j] = value


@njit(cache=True, nogil=True)
def _cell_centroids(points, obstacle, res, sums, counts, touched, out):
    """The centroids of the obstacle ``points`` per egocentric cell, in row-major cell order, into ``out``; returns
    their count. ``counts`` must be all zero on entry and is left so; only the cells hit are visited."""
    depth_cells, width_cells = counts.shape
    half = width_cells // 2
    m = 0
    for p in range(points.shape[0]):
        if not obstacle[p]:
            continue
        a = int(points[p, 0] / res)
        b = int(np.floor(points[p, 1] / res)) + half
        if a < 0 or a >= depth_cells or b < 0 or b >= width_cells:
            continue
        if counts[a, b] == 0:
            touched[m] = a * width_cells + b
            m += 1
            sums[a, b, 0] = 0.0
            sums[a, b, 1] = 0.0
        counts[a, b] += 1
        sums[a, b, 0] += points[p, 0]
        sums[a, b, 1] += points[p, 1]
    order = np.sort(touched[:m])
    for k in range(m):
        a, b = order[k] // width_cells, order[k] % width_cells
        n = counts[a, b]
        out[k, 0] = sums[a, b, 0] / n
        out[k, 1] = sums[a, b, 1] / n
        counts[a, b] = 0
    return m


@njit(cache=True, nogil=True, inline="always")
def _field_at(field, gx, gy):
    """Bilinear interpolation of ``field`` at grid coordinates (gx, gy); 0 off the grid."""
    j = int(np.floor(gx))
    i = int(np.floor(gy))
    if i < 0 or i >= field.shape[0] - 1 or j < 0 or j >= field.shape[1] - 1:
        return 0.0
    fx = gx - j
    fy = gy - i
    top = (1.0 - fx) * field[i, j] + fx * field[i, j + 1]
    bottom = (1.0 - fx) * field[i + 1, j] + fx * field[i + 1, j + 1]
    return (1.0 - fy) * top + fy * bottom


@njit(cache=True, nogil=True)
def _supported(field, points, count, x, y, theta, inv_res, weights):
    """Move the first ``count`` of ``points`` (agent frame) whose field value at pose (x, y, theta) is positive to
    the front, in order, with those values into ``weights``; returns how many there are. field[i, j] is at the
    centre of cell (i, j), hence the half-cell shift of the grid coordinates."""
    c, s = np.cos(theta), np.sin(theta)
    n = 0
    for p in range(count):
        fwd, left = points[p, 0], points[p, 1]
        value = _field_at(field, (x + fwd * c - left * s) * inv_res - 0.5, (y + fwd * s + left * c) * inv_res - 0.5)
        if value > 0:
            points[n, 0], points[n, 1] = fwd, left
            weights[n] = value
            n += 1
    return n


@njit(cache=True, nogil=True)
def _rotate(points, theta, out):
    """The products (fwd cos, left sin, fwd sin, left cos) of ``points`` at heading ``theta``, into ``out`` (4, K)."""
    c, s = np.cos(theta), np.sin(theta)
    for p in range(points.shape[0]):
        out[0, p], out[1, p] = points[p, 0] * c, points[p, 1] * s
        out[2, p], out[3, p] = points[p, 0] * s, points[p, 1] * c


@njit(cache=True, nogil=True)
def _grid_coords(offset, along, across, sign, inv_res, last, cells, fracs):
    """Split the grid coordinates ``(offset + along -/+ across) * inv_res - 0.5`` (``sign`` -1 / +1; the half-cell
    shift because field[i, j] is at the centre of cell (i, j)) into cells and fractions, as :func:`_field_at`
    does; cell -1 where it is off [0, last). One translation along one axis, shared by every translation along
    the other."""
    for p in range(along.shape[0]):
        if sign < 0:
            g = (offset + along[p] - across[p]) * inv_res - 0.5
        else:
            g = (offset + along[p] + across[p]) * inv_res - 0.5
        c = int(np.floor(g))
        cells[p] = c if 0 <= c < last else -1
        fracs[p] = g - c


@njit(cache=True, nogil=True)
def _weighted_score(field, rows, fys, cols, fxs, weights):
    """The ``weights``-weighted sum of the field bilinearly interpolated (as :func:`_field_at`) at the points
    whose grid cells and fractions :func:`_grid_coords` gave; 0 off the grid."""
    total = 0.0
    for p in range(weights.shape[0]):
        i, j = rows[p], cols[p]
        value = 0.0
        if i >= 0 and j >= 0:
            fx, fy = fxs[p], fys[p]
            top = (1.0 - fx) * field[i, j] + fx * field[i, j + 1]
            bottom = (1.0 - fx) * field[i + 1, j] + fx * field[i + 1, j + 1]
            value = (1.0 - fy) * top + fy * bottom
        total += weights[p] * value
    return total


@njit(cache=True, nogil=True)
def _search(field, points, weights, x, y, theta, res, step_xy, step_th, half_xy, half_th, refinements,
            prior_xy, prior_th):
    """Coarse-to-fine lattice search; returns the best offset (dx, dy, dtheta), its objective and the prediction's.

    Per heading, the points are rotated once and their grid rows (columns) computed once per translation along
    y (x): a pose's score then costs the interpolation only."""
    inv_res = 1.0 / res
    last_row, last_col = field.shape[0] - 1, field.shape[1] - 1
    k, side = points.shape[0], 2 * max(half_xy, 1) + 1
    rotated = np.empty((4, k))
    rows, cols = np.empty((side, k), dtype=np.int64), np.empty((side, k), dtype=np.int64)
    fys, fxs = np.empty((side, k)), np.empty((side, k))
    _rotate(points, theta, rotated)
    _grid_coords(y, rotated[2], rotated[3], 1, inv_res, last_row, rows[0], fys[0])
    _grid_coords(x, rotated[0], rotated[1], -1, inv_res, last_col, cols[0], fxs[0])
    at_prediction = _weighted_score(field, rows[0], fys[0], cols[0], fxs[0], weights)
    best = at_prediction
    best_dx, best_dy, best_dth = 0.0, 0.0, 0.0
    for level in range(refinements + 1):
        if level > 0:
            step_xy *= 0.5
            step_th *= 0.5
            half_xy, half_th = 1, 1
        cx, cy, cth = best_dx, best_dy, best_dth
        for t in range(-half_th, half_th + 1):
            dth = cth + t * step_th
            _rotate(points, theta + dth, rotated)
            for a in range(-half_xy, half_xy + 1):
                dy = cy + a * step_xy
                _grid_coords(y + dy, rotated[2], rotated[3], 1, inv_res, last_row, rows[a + half_xy], fys[a + half_xy])
            for b in range(-half_xy, half_xy + 1):
                dx = cx + b * step_xy
                _grid_coords(x + dx, rotated[0], rotated[1], -1, inv_res, last_col, cols[b + half_xy], fxs[b + half_xy])
            for a in range(-half_xy, half_xy + 1):
                dy = cy + a * step_xy
                for b in range(-half_xy, half_xy + 1):
                    if t == 0 and a == 0 and b == 0:
                        continue  # the centre: the prediction or the best so far, whose score is known
                    dx = cx + b * step_xy
                    score = _weighted_score(
                        field, rows[a + half_xy], fys[a + half_xy], cols[b + half_xy], fxs[b + half_xy], weights
                    )
                    score -= prior_xy * (dx * dx + dy * dy) + prior_th * dth * dth
                    if score > best:
                        best = score
                        best_dx, best_dy, best_dth = dx, dy, dth
    return best_dx, best_dy, best_dth, best, at_prediction
