"""The map-frame pose estimate: oracle, odometry dead reckoning, or odometry corrected by scan matching.

ANS corrects the noisy odometry with a learned pose estimator (paper Sec. 3.1); symnav uses a classical
correction instead (design doc, "Mapping"): correlative scan matching (Olson, ICRA 2009) of the current frame's
obstacle points against the map built so far, over a small window around the odometry prediction.

- The map side is a likelihood field ``exp(-d^2 / 2 sigma^2)`` of the distance ``d`` (cells) to the nearest
  mapped obstacle cell, truncated at ``3 sigma``. Obstacle cells are sticky, so the field is kept up to date
  incrementally: each newly mapped obstacle cell stamps its kernel with a max, which equals the field computed
  from a distance transform, at a cost proportional to the new cells only.
- The scan side is the frame's obstacle points reduced to one point (their centroid) per egocentric cell, so near
  walls, which cover many pixels, do not outweigh far ones.
- The search maximises the mean bilinearly interpolated field over the keypoints minus a quadratic prior on the
  distance from the prediction, on a lattice of +-``window_cells`` x +-``window_deg`` in steps of one cell and one
  degree, then ``refinements`` times on the 3 x 3 x 3 lattice of half the step around the best pose.
- The prior pulls the directions a scan does not constrain (along a corridor, a lone wall) back to the
  prediction, and the correction is accepted only when the scan has ``min_points`` keypoints and beats the
  prediction's score by ``min_gain``; otherwise the odometry prediction stands.

One match costs about 0.1 ms, so it runs at every step by default (``every = 1``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
from numba import njit

from symnav.errors import SymnavError
from symnav.mapping.projection import Scan
from symnav.sim.motion import compose

PoseMode = Literal["oracle", "odometry", "scanmatch"]
POSE_MODES: tuple[str, ...] = ("oracle", "odometry", "scanmatch")


@dataclass
class ScanMatchConfig:
    """Settings of the scan-matching correction (``pose_mode = "scanmatch"``)."""

    window_cells: int = 2
    window_deg: int = 2
    refinements: int = 2
    sigma_cells: float = 1.0
    prior_weight: float = 0.05
    min_points: int = 40
    inlier_field: float = 0.0
    min_gain: float = 0.01
    every: int = 1

    def __post_init__(self) -> None:
        if self.window_cells < 0 or self.window_deg < 0 or self.refinements < 0 or self.every < 1:
            raise SymnavError(
                "scan-matching settings window_cells, window_deg and refinements must be >= 0 and every >= 1; "
                f"got {self.window_cells}, {self.window_deg}, {self.refinements}, {self.every}."
            )
        if self.sigma_cells <= 0:
            raise SymnavError(f"scanmatch.sigma_cells must be positive, got {self.sigma_cells}.")


@dataclass(frozen=True)
class Match:
    """The outcome of one scan match: the pose to use, the score gain over the prediction, whether it was taken."""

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
        ego = int(np.ceil(vision_range_m / res)) + 1
        self._ego_sums = np.zeros((ego, 2 * ego, 2), dtype=np.float64)
        self._ego_counts = np.zeros((ego, 2 * ego), dtype=np.int32)

    def reset(self) -> None:
        self.field.fill(0.0)

    def add_obstacles(self, cells: np.ndarray) -> None:
        """Stamp newly mapped obstacle cells (K, 2) into the likelihood field."""
        _stamp(self.field, cells, self._kernel)

    def keypoints(self, scan: Scan) -> np.ndarray:
        """The obstacle points of ``scan`` reduced to their centroid per egocentric cell, (K, 2) agent frame."""
        out = np.empty((self._ego_counts.size, 2), dtype=np.float64)
        k = _cell_centroids(scan.points, scan.obstacle, self.res, self._ego_sums, self._ego_counts, out)
        return out[:k]

    def match(self, scan: Scan, predicted: np.ndarray) -> Match:
        """Correct the odometry prediction ``predicted`` (map-frame pose) with ``scan``."""
        cfg = self.cfg
        keypoints = self.keypoints(scan)
        at_prediction = _field_values(self.field, keypoints, float(predicted[0]), float(predicted[1]),
                                      float(predicted[2]), 1.0 / self.res)
        keypoints = keypoints[at_prediction > cfg.inlier_field]
        if len(keypoints) < cfg.min_points:
            return Match(predicted, 0.0, False)
        step_xy, step_th = self.res, np.radians(1.0)
        window_xy = max(cfg.window_cells, 1) * step_xy
        window_th = max(cfg.window_deg, 1) * step_th
        dx, dy, dth, best, at_prediction = _search(
            self.field, keypoints, float(predicted[0]), float(predicted[1]), float(predicted[2]), self.res,
            step_xy, step_th, cfg.window_cells, cfg.window_deg, cfg.refinements,
            cfg.prior_weight / window_xy**2, cfg.prior_weight / window_th**2,
        )
        gain = best - at_prediction
        if gain < cfg.min_gain:
            return Match(predicted, gain, False)
        return Match(predicted + np.array([dx, dy, dth]), gain, True)


class PoseEstimator:
    """The agent's map-frame pose over one episode, in one of the :data:`POSE_MODES`."""

    def __init__(self, mode: str, cfg: ScanMatchConfig, map_shape: tuple[int, int], res: float,
                 vision_range_m: float):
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
        """Advance the estimate by one step's motion (body-frame ``(fwd, left, dtheta)``) and return it."""
        self.steps += 1
        if self.mode == "oracle":
            if true_delta is None:
                raise SymnavError("pose_mode 'oracle' needs the true body-frame motion; pass true_delta to update.")
            self.pose = compose(self.pose, np.asarray(true_delta, dtype=np.float64))
            return self.pose
        self.pose = compose(self.pose, np.asarray(odometry, dtype=np.float64))
        if self.matcher is not None and self.steps % self.matcher.cfg.every == 0:
            self.pose = self.matcher.match(scan, self.pose).pose
        return self.pose

    def observe_obstacles(self, cells: np.ndarray) -> None:
        """Tell the estimator which obstacle cells the last registration added to the map."""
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
def _cell_centroids(points, obstacle, res, sums, counts, out):
    depth_cells, width_cells = counts.shape
    half = width_cells // 2
    counts[:] = 0
    sums[:] = 0.0
    k = 0
    for p in range(points.shape[0]):
        if not obstacle[p]:
            continue
        a = int(points[p, 0] / res)
        b = int(np.floor(points[p, 1] / res)) + half
        if a < 0 or a >= depth_cells or b < 0 or b >= width_cells:
            continue
        counts[a, b] += 1
        sums[a, b, 0] += points[p, 0]
        sums[a, b, 1] += points[p, 1]
    for a in range(depth_cells):
        for b in range(width_cells):
            n = counts[a, b]
            if n > 0:
                out[k, 0] = sums[a, b, 0] / n
                out[k, 1] = sums[a, b, 1] / n
                k += 1
    return k


@njit(cache=True, nogil=True)
def _mean_field(field, points, x, y, theta, inv_res):
    """Mean of the bilinearly interpolated ``field`` at ``points`` (agent frame) placed at pose (x, y, theta)."""
    return _field_values(field, points, x, y, theta, inv_res).mean()


@njit(cache=True, nogil=True)
def _field_values(field, points, x, y, theta, inv_res):
    """The bilinearly interpolated ``field`` at each of ``points`` (agent frame) placed at pose (x, y, theta)."""
    rows, cols = field.shape
    c, s = np.cos(theta), np.sin(theta)
    values = np.zeros(points.shape[0])
    for p in range(points.shape[0]):
        fwd, left = points[p, 0], points[p, 1]
        gx = (x + fwd * c - left * s) * inv_res - 0.5
        gy = (y + fwd * s + left * c) * inv_res - 0.5
        j = int(np.floor(gx))
        i = int(np.floor(gy))
        if i < 0 or i >= rows - 1 or j < 0 or j >= cols - 1:
            continue
        fx = gx - j
        fy = gy - i
        top = (1.0 - fx) * field[i, j] + fx * field[i, j + 1]
        bottom = (1.0 - fx) * field[i + 1, j] + fx * field[i + 1, j + 1]
        values[p] = (1.0 - fy) * top + fy * bottom
    return values


@njit(cache=True, nogil=True)
def _search(field, points, x, y, theta, res, step_xy, step_th, half_xy, half_th, refinements, prior_xy, prior_th):
    """Coarse-to-fine lattice search; returns the best offset (dx, dy, dtheta), its objective and the prediction's."""
    inv_res = 1.0 / res
    at_prediction = _mean_field(field, points, x, y, theta, inv_res)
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
            for a in range(-half_xy, half_xy + 1):
                dy = cy + a * step_xy
                for b in range(-half_xy, half_xy + 1):
                    dx = cx + b * step_xy
                    if a == 0 and b == 0 and t == 0 and level > 0:
                        continue
                    score = _mean_field(field, points, x + dx, y + dy, theta + dth, inv_res)
                    score -= prior_xy * (dx * dx + dy * dy) + prior_th * dth * dth
                    if score > best:
                        best = score
                        best_dx, best_dy, best_dth = dx, dy, dth
    return best_dx, best_dy, best_dth, best, at_prediction
