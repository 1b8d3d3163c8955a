"""Collisions inferred from odometry, and the obstacle patches they leave (docs/background.md, "Collisions": ANS and
OccAnt mark a patch in front of an agent whose forward step fell short, wider while it stays stuck).

The agent stack never reads the simulator's collision flag: a forward step whose sensed displacement is under
``collision_share * forward_m`` was blocked by something the map may not show (an obstacle below the camera's
view, a mapping gap). The cells in front of the agent, from the rim of its disk out to ``collision_length_m``
further, become obstacles for the rest of the episode. The patch starts ``collision_width_m[0]`` wide and widens
by ``collision_growth_m`` with each further collided forward step (turns in between do not count), until a
forward step gets through.
"""

from __future__ import annotations

import math

import numpy as np

from symnav.planning.config import PlannerConfig
from symnav.sim.actions import Action


class CollisionMarks:
    """The collision-patch grid of one episode (``grid`` bool (M, M), map frame) and the stuck-width state."""

    def __init__(self, cfg: PlannerConfig):
        self.cfg = cfg
        self.grid = np.zeros((0, 0), dtype=bool)
        self.width_m = cfg.collision_width_m[0]

    def reset(self, shape: tuple[int, int]) -> None:
        self.grid = np.zeros(shape, dtype=bool)
        self.width_m = self.cfg.collision_width_m[0]

    def update(self, last_action: Action | None, odometry: np.ndarray, pose: np.ndarray) -> bool:
        """Infer whether ``last_action`` collided from its ``odometry`` (fwd, left, dtheta); if so mark the patch
        in front of ``pose`` (map frame) and return True."""
        if last_action != Action.FORWARD:
            return False
        cfg = self.cfg
        if math.hypot(float(odometry[0]), float(odometry[1])) >= cfg.collision_share * cfg.forward_m:
            self.width_m = cfg.collision_width_m[0]
            return False
        self._mark(pose, self.width_m)
        self.width_m = min(self.width_m + cfg.collision_growth_m, cfg.collision_width_m[1])
        return True

    def _mark(self, pose: np.ndarray, width_m: float) -> None:
        """Set the cells under the rectangle ahead of ``pose``, sampled at the centres of half-cell tiles."""
        cfg = self.cfg
        ahead = cfg.agent_radius_m + _tile_centres(cfg.collision_length_m, cfg.res / 2)
        side = _tile_centres(width_m, cfg.res / 2) - width_m / 2
        fwd, left = (a.ravel() for a in np.meshgrid(ahead, side))
        x, y, theta = (float(v) for v in pose)
        c, s = math.cos(theta), math.sin(theta)
        i = np.floor((y + fwd * s + left * c) / cfg.res).astype(np.int64)
        j = np.floor((x + fwd * c - left * s) / cfg.res).astype(np.int64)
        on_map = (i >= 0) & (i < self.grid.shape[0]) & (j >= 0) & (j < self.grid.shape[1])
        self.grid[i[on_map], j[on_map]] = True


def _tile_centres(length: float, step: float) -> np.ndarray:
    """The centres of the tiles, about ``step`` long, that split [0, length]."""
    n = max(int(round(length / step)), 1)
    return (np.arange(n) + 0.5) * (length / n)
