"""The privileged twin scoring each frontier cell by ray casting (a probe for docs/design.md, "Frontier gain").

The shipped gain counts the unseen floor in the square around a frontier cell, through walls: an upper bound of
what a full turn there sees. This probe counts it exactly on the true floor. From the cell, ``rays`` rays march
to the vision range, each stopping at the first true obstacle, and every unseen cell a ray crosses counts once.
It scores only the candidate cells the explorer reads, and it is privileged. It is a policy plugin:

    PYTHONPATH=scripts .venv/bin/symnav evaluate --policy probe_raycast_gain:RaycastOracle \\
        --scenes mp3d/val --seeds 3 --out runs/raycast-mp3d-val
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from numba import njit

from symnav.policy.gain import GainFrontierPolicy, GainUtility
from symnav.policy.unseen import padded_window


@njit(cache=True)
def cast(blocked: np.ndarray, unseen: np.ndarray, ci: np.ndarray, cj: np.ndarray, radius: int,
         rays: int) -> np.ndarray:
    """The unseen cells (count) that ``rays`` rays of ``radius`` cells from each cell ``(ci, cj)`` cross before
    their first blocked cell (which counts too), each cell once per source."""
    h, w = blocked.shape
    stamp = np.zeros((h, w), np.int64)
    out = np.zeros(len(ci))
    for k in range(len(ci)):
        total = 0.0
        for r in range(rays):
            a = 2.0 * math.pi * r / rays
            di, dj = 0.5 * math.sin(a), 0.5 * math.cos(a)
            fi, fj = ci[k] + 0.5, cj[k] + 0.5
            for _ in range(2 * radius):
                fi += di
                fj += dj
                i, j = int(math.floor(fi)), int(math.floor(fj))
                if i < 0 or j < 0 or i >= h or j >= w:
                    break
                if stamp[i, j] != k + 1:
                    stamp[i, j] = k + 1
                    total += unseen[i, j]
                if blocked[i, j]:
                    break
        out[k] = total
    return out


class CastField:
    """The gain field over ``area``, cast only where the explorer reads it (``field[candidates]``)."""

    def __init__(self, source: RaycastGain, ctx, area, radius_m: float, res: float):
        self.source, self.ctx, self.area, self.radius_m, self.res = source, ctx, area, radius_m, res

    def __getitem__(self, mask: np.ndarray) -> np.ndarray:
        return self.source.cast_at(self.ctx, self.area, mask, self.radius_m, self.res)


@dataclass(eq=False)
class RaycastGain:
    """The exact gain from the ground truth, carried into the map frame as the shipped label is."""

    privileged: ClassVar[bool] = True
    rays: int = 120

    def gain(self, ctx, area, radius_m: float, res: float) -> CastField:
        return CastField(self, ctx, area, radius_m, res)

    def cast_at(self, ctx, area, mask: np.ndarray, radius_m: float, res: float) -> np.ndarray:
        truth = ctx.truth
        radius = int(math.ceil(radius_m / res))
        pad = padded_window(area, radius + 1)
        rows = (np.arange(pad.i0, pad.i1) + 0.5) * res
        cols = (np.arange(pad.j0, pad.j1) + 0.5) * res
        angle = truth.pose[2] - ctx.pose[2]
        c, s = math.cos(angle), math.sin(angle)
        dx, dy = cols[None, :] - ctx.pose[0], rows[:, None] - ctx.pose[1]
        i = np.floor((truth.pose[1] + s * dx + c * dy) / truth.res).astype(np.int64)
        j = np.floor((truth.pose[0] + c * dx - s * dy) / truth.res).astype(np.int64)
        h, w = truth.obstacle.shape
        inside = (i >= 0) & (i < h) & (j >= 0) & (j < w)
        i, j = np.clip(i, 0, h - 1), np.clip(j, 0, w - 1)
        blocked = np.where(inside, truth.obstacle[i, j], True)
        unseen = (inside & ~truth.seen[i, j]).astype(np.float64)
        cells = np.argwhere(mask)
        ci = (cells[:, 0] + area.i0 - pad.i0).astype(np.int64)
        cj = (cells[:, 1] + area.j0 - pad.j0).astype(np.int64)
        return cast(blocked, unseen, ci, cj, radius, self.rays) * res * res


class RaycastOracle(GainFrontierPolicy):
    """``frontier-gain-oracle`` with the ray-cast gain."""

    name: ClassVar[str] = "raycast-oracle"
    privileged: ClassVar[bool] = True

    def __init__(self, c_m: float = 3.0):
        super().__init__(source=RaycastGain(), utility=GainUtility("ratio", c_m))
