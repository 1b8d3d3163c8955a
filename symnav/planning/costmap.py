"""The cost map the planner works on: a window of the obstacle map with its cells classed free, inflated or lethal
(docs/design.md, "Planner and local controller": the obstacle map dilated by the agent's radius, unknown space free).

Lethal cells are obstacle cells (and the navigator's collision marks); a path never enters them. Inflated cells
lie within ``PlannerConfig.inflation_radius_cells`` of a lethal cell (centre to centre), where the agent's disk
would touch the obstacle: passable at ``inflation_cost`` per cell, so that a path crosses them only when there is
no other way (a doorway the map draws too narrow, an agent the pose estimate puts next to a wall). Everything else,
explored or not, is free.

Planning runs on a :class:`Window` of the map around the agent and the goal, not on the whole 961 x 961 map (at
most on :meth:`Window.known`, the box of what is mapped, which stands for the whole map); the
inflation is computed on the window grown by the inflation radius, so that obstacles just outside still count.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
from numba import njit

from symnav.planning.config import PlannerConfig

FREE, INFLATED, LETHAL = 0, 1, 2


@dataclass(frozen=True)
class Window:
    """The map cells [i0, i1) x [j0, j1)."""

    i0: int
    j0: int
    i1: int
    j1: int

    @staticmethod
    def around(cells: Iterable[tuple[int, int]], margin: int, shape: tuple[int, int]) -> Window:
        """The bounding box of ``cells`` grown by ``margin`` cells, clipped to a map of ``shape``."""
        rows, cols = (list(map(int, axis)) for axis in zip(*cells, strict=True))
        return Window(
            max(min(rows) - margin, 0), max(min(cols) - margin, 0),
            min(max(rows) + margin + 1, int(shape[0])), min(max(cols) + margin + 1, int(shape[1])),
        )  # fmt: skip

    @staticmethod
    def whole(shape: tuple[int, int]) -> Window:
        return Window(0, 0, shape[0], shape[1])

    @staticmethod
    def known(
        obstacle: np.ndarray, extra: np.ndarray, cells: Iterable[tuple[int, int]], margin: int
    ) -> Window:
        """The bounding box of every obstacle cell, every ``extra`` cell (collision marks) and ``cells``, grown by
        ``margin`` (more than the inflation radius) and clipped to the map: the known world.

        It stands for the whole map in planning (docs/planner.md, "Steady speed"): outside it every cell is free,
        so projecting a path onto the box (convex) never makes it longer and lands it on the box's free rim. A goal
        is reachable on the whole map exactly when it is on this box, the shortest path runs inside it, and the
        agent's region comes as near the goal inside it as anywhere.
        """
        solid_rows = np.flatnonzero(obstacle.any(axis=1) | extra.any(axis=1))
        solid_cols = np.flatnonzero(obstacle.any(axis=0) | extra.any(axis=0))
        corners = list(cells)
        if len(solid_rows):
            corners += [(int(solid_rows[0]), int(solid_cols[0])), (int(solid_rows[-1]), int(solid_cols[-1]))]
        return Window.around(corners, margin, obstacle.shape)

    @property
    def slices(self) -> tuple[slice, slice]:
        return slice(self.i0, self.i1), slice(self.j0, self.j1)

    @property
    def shape(self) -> tuple[int, int]:
        return self.i1 - self.i0, self.j1 - self.j0

    def contains(self, cell: tuple[int, int]) -> bool:
        return self.i0 <= cell[0] < self.i1 and self.j0 <= cell[1] < self.j1

    def local(self, cell: tuple[int, int]) -> tuple[int, int]:
        """``cell`` (map frame) as an index into window arrays."""
        return cell[0] - self.i0, cell[1] - self.j0

    def within(self, outer: Window) -> tuple[slice, slice]:
        """This window's cells as slices into the arrays of ``outer``, which holds it."""
        return slice(self.i0 - outer.i0, self.i1 - outer.i0), slice(self.j0 - outer.j0, self.j1 - outer.j0)

    def grown(self, margin: int, shape: tuple[int, int]) -> Window:
        return Window(
            max(self.i0 - margin, 0), max(self.j0 - margin, 0),
            min(self.i1 + margin, shape[0]), min(self.j1 + margin, shape[1]),
        )  # fmt: skip


@dataclass(frozen=True, eq=False)
class CostMap:
    """Window arrays, ``[i, j]`` for map cell ``(window.i0 + i, window.j0 + j)``: ``classes`` (int8: FREE,
    INFLATED, LETHAL) and ``clearance`` (float64: cells from the centre to the nearest lethal cell's centre, 0 on
    lethal cells, inf where that is over the inflation radius + 1: the planner compares clearances with thresholds
    up to the radius only)."""

    window: Window
    classes: np.ndarray
    clearance: np.ndarray
    inflation_cost: float
    res: float

    def class_of(self, cell: tuple[int, int]) -> int:
        return int(self.classes[self.window.local(cell)])


def planning_position(
    pose: np.ndarray, res: float, shape: tuple[int, int]
) -> tuple[tuple[float, float], tuple[int, int], bool]:
    """Where the planner puts the agent on a map of ``shape``, from its map-frame ``pose`` (x, y, theta; metres):
    its position (row, column) in cells, fractional; its cell; and whether the pose lies off the map.

    A pose off the map (a floor larger than the map, or a pose estimate that drifted past its edge) is planned
    from the centre of the map cell nearest to it. The disk that :func:`build_costmap` clears around the
    position then always holds the agent's cell (``PlannerConfig`` keeps the agent's radius at least one cell),
    so the agent's passable region is never empty (docs/planner.md, "Unreachable goals").
    """
    row, col = float(pose[1]) / res, float(pose[0]) / res
    raw = (int(math.floor(row)), int(math.floor(col)))
    cell = (min(max(raw[0], 0), int(shape[0]) - 1), min(max(raw[1], 0), int(shape[1]) - 1))
    if cell == raw:
        return (row, col), cell, False
    return (cell[0] + 0.5, cell[1] + 0.5), cell, True


def inflation_disk(radius_cells: float) -> np.ndarray:
    """The (K, 2) int64 offsets (di, dj) with di^2 + dj^2 <= radius^2: the cells one obstacle cell inflates."""
    r = int(math.floor(radius_cells))
    di, dj = np.mgrid[-r : r + 1, -r : r + 1]
    inside = di**2 + dj**2 <= radius_cells**2
    return np.stack([di[inside], dj[inside]], axis=1).astype(np.int64)


def build_costmap(
    obstacle: np.ndarray,
    window: Window,
    cfg: PlannerConfig,
    extra: np.ndarray | None = None,
    clear_around: tuple[float, float] | None = None,
) -> CostMap:
    """The cost map of ``window``: lethal = ``obstacle`` (bool or {0, 1}) or ``extra`` (e.g. collision marks).

    ``clear_around`` is a position (row, column) in cells, fractional: the cells whose centres lie within the
    agent's radius of it are never lethal, because the agent standing there proves them free; a pose error or a
    mapping error that puts obstacles under the agent then cannot wall it in.
    """
    radius = cfg.inflation_radius_cells
    padded = window.grown(int(math.ceil(radius)), obstacle.shape)
    ci, cj, clear_r2 = (0.0, 0.0, -math.inf) if clear_around is None else (
        float(clear_around[0]), float(clear_around[1]), (cfg.agent_radius_m / cfg.res) ** 2
    )  # fmt: skip
    lethal = _lethal_cells(
        obstacle, obstacle if extra is None else extra, padded.i0, padded.j0, padded.i1, padded.j1, ci, cj, clear_r2
    )
    clearance = _clearance(lethal, (radius + 1.0) ** 2)
    classes = _classes(lethal, clearance, radius)
    inner = window.within(padded)
    return CostMap(
        window=window, classes=classes[inner], clearance=clearance[inner], inflation_cost=cfg.inflation_cost,
        res=cfg.res,
    )  # fmt: skip


@njit(cache=True, nogil=True)
def _clearance(lethal, reach_sq):
    """The Euclidean distance (cells, centre to centre) from each cell to the nearest ``lethal`` one where its
    square is at most ``reach_sq``, inf beyond: ``distance_transform_edt(~lethal)`` cut off at the reach, at a cost
    proportional to the lethal cells on the rim (those with a passable 4-neighbour), which alone stamp their disk:
    the nearest lethal cell of a passable cell is one (its 4-neighbour toward that cell is nearer still)."""
    h, w = lethal.shape
    nearest_sq = np.full((h, w), np.inf)
    r = int(math.floor(math.sqrt(reach_sq)))
    for i in range(h):
        for j in range(w):
            if not lethal[i, j]:
                continue
            nearest_sq[i, j] = 0.0
            rim = (
                (i > 0 and not lethal[i - 1, j]) or (i + 1 < h and not lethal[i + 1, j])
                or (j > 0 and not lethal[i, j - 1]) or (j + 1 < w and not lethal[i, j + 1])
            )  # fmt: skip
            if not rim:
                continue
            for a in range(max(i - r, 0), min(i + r + 1, h)):
                for b in range(max(j - r, 0), min(j + r + 1, w)):
                    d_sq = float((a - i) ** 2 + (b - j) ** 2)
                    if d_sq <= reach_sq and d_sq < nearest_sq[a, b]:
                        nearest_sq[a, b] = d_sq
    return np.sqrt(nearest_sq)


@njit(cache=True, nogil=True)
def _lethal_cells(obstacle, extra, i0, j0, i1, j1, ci, cj, clear_r2):
    """:func:`is_lethal` over the map cells [i0, i1) x [j0, j1)."""
    lethal = np.empty((i1 - i0, j1 - j0), dtype=np.bool_)
    for a in range(i1 - i0):
        for b in range(j1 - j0):
            lethal[a, b] = is_lethal(obstacle, extra, i0 + a, j0 + b, ci, cj, clear_r2)
    return lethal


@njit(cache=True, nogil=True)
def _classes(lethal, clearance, radius):
    """int8 LETHAL on ``lethal`` cells, else INFLATED where the clearance is at most ``radius``, else FREE."""
    h, w = lethal.shape
    classes = np.empty((h, w), dtype=np.int8)
    for i in range(h):
        for j in range(w):
            classes[i, j] = LETHAL if lethal[i, j] else (INFLATED if clearance[i, j] <= radius else FREE)
    return classes


@njit(cache=True, nogil=True)
def is_lethal(obstacle, extra, i, j, ci, cj, clear_r2):
    """Whether map cell (i, j) is an obstacle or a mark and lies outside the cleared disk around (ci, cj)."""
    solid = obstacle[i, j] != 0 or extra[i, j] != 0
    return solid and (i + 0.5 - ci) ** 2 + (j + 0.5 - cj) ** 2 >= clear_r2


@njit(cache=True, nogil=True)
def class_at(obstacle, extra, i, j, disk, ci, cj, clear_r2):
    """The class of map cell (i, j) in the current maps ``obstacle`` and ``extra``, inflated over ``disk``, with
    the cells whose centres lie within sqrt(clear_r2) of (ci, cj) cleared as :func:`build_costmap` clears them."""
    if is_lethal(obstacle, extra, i, j, ci, cj, clear_r2):
        return LETHAL
    h, w = obstacle.shape
    for k in range(disk.shape[0]):
        a, b = i + disk[k, 0], j + disk[k, 1]
        if 0 <= a < h and 0 <= b < w and is_lethal(obstacle, extra, a, b, ci, cj, clear_r2):
            return INFLATED
    return FREE


@njit(cache=True, nogil=True)
def segment_clear(clearance, i0, j0, y0, x0, y1, x1, required):
    """Whether every window cell the segment from (y0, x0) to (y1, x1) (map positions in cells) passes through,
    after the one it starts in, has a clearance of at least ``required``. Sampled every quarter cell."""
    h, w = clearance.shape
    start_i, start_j = int(math.floor(y0)), int(math.floor(x0))
    n = int(math.ceil(4.0 * max(abs(y1 - y0), abs(x1 - x0)))) + 1
    for k in range(n + 1):
        t = k / n
        i, j = int(math.floor(y0 + t * (y1 - y0))), int(math.floor(x0 + t * (x1 - x0)))
        if i == start_i and j == start_j:
            continue
        a, b = i - i0, j - j0
        if a < 0 or a >= h or b < 0 or b >= w or clearance[a, b] < required:
            return False
    return True
