"""The non-learned global policies: ``fbe`` (the paper's FBE baseline), ``frontier`` (the classical nearest-frontier
explorer) and ``random`` (paper Sec. 4.2; docs/background.md, "Frontier-based exploration" and "A calibration
prototype").
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np
from scipy import ndimage

from symnav.mapping.frontier import frontier_components, frontier_mask
from symnav.planning import (
    DistanceField,
    NavStatus,
    PlannerConfig,
    Window,
    build_costmap,
    distance_field,
    planning_position,
)
from symnav.planning.costmap import FREE
from symnav.policy.base import GRID, Cell, DecisionContext, GlobalPolicy


def random_goal(ctx: DecisionContext, rng: np.random.Generator) -> Cell:
    """The centre of a uniformly drawn cell of the 16 x 16 goal grid over the local window, clamped onto the map."""
    return ctx.goal_cell(int(rng.integers(GRID * GRID)))


@dataclass(eq=False)
class RandomGoalPolicy(GlobalPolicy):
    """A uniformly random goal-grid cell at every decision, kept until the next one."""

    name: ClassVar[str] = "random"

    def decide(self, ctx: DecisionContext) -> Cell:
        return random_goal(ctx, self.rng)


@dataclass(eq=False)
class FBEPolicy(GlobalPolicy):
    """Frontier-based exploration as the paper's code runs it (the benchmark of Ramakrishnan et al. 2021).

    At every decision: a random cell of a curve drawn uniformly among the ``candidates`` longest frontier curves of
    the whole map (the paper says "the longest"; the benchmark draws among three). Between decisions it re-targets
    the same way when the navigator reports the target reached (within its ``goal_radius_m``, 0.25 m, where the
    benchmark says about 3 cells: 0.25 m forward steps cannot promise less), occupied, or failed to plan
    ``max_plan_failures`` times. With no frontier left it draws a random goal-grid cell (as ``random``).
    """

    name: ClassVar[str] = "fbe"
    candidates: int = 3
    max_plan_failures: int = 2

    def decide(self, ctx: DecisionContext) -> Cell:
        curves = frontier_components(ctx.global_frontier)
        if curves.count == 0:
            return random_goal(ctx, self.rng)
        cells = curves.cells(int(self.rng.choice(curves.largest(self.candidates))))
        i, j = cells[self.rng.integers(len(cells))]
        return int(i), int(j)

    def retarget(self, ctx: DecisionContext, status: NavStatus) -> Cell | None:
        if status.goal_reached or status.goal_blocked or status.plan_failures >= self.max_plan_failures:
            return self.decide(ctx)
        return None


@dataclass(eq=False)
class NearestFrontierPolicy(GlobalPolicy):
    """The classical frontier explorer (Yamauchi 1997) done well: the nearest reachable frontier cell, kept until
    it is reached or no longer a frontier.

    - Frontiers: :func:`~symnav.mapping.frontier.frontier_mask` with unexplored pockets under
      ``min_unknown_cells`` filled (gaps between far depth points) and curves under ``min_frontier_cells``
      dropped. Frontier cells within ``visited_clearance_m`` of the agent's visited path are taken only when no
      other is reachable: the camera sees no floor within 1.25 m of itself, so unknown cells along its own path
      are its blind zone, which it sees anyway when it looks back from farther on, not unexplored rooms.
    - Nearest: by the planner's distance field from the agent (:func:`~symnav.planning.distance_field`, the
      navigator's inflation costs) plus the turn steps to face the cell (``turn_weight`` forward steps of path
      each: the time to get going), first on a square of radius ``search_radius_m`` around the agent, then on the
      explored area (its bounding box grown by the planner's crop margin). The best cell on the square is the
      nearest on the area when it costs no more than the cheapest cell of the square's border, which every path
      leaving the square crosses; the area's march stops at the best cost found so far.
    - Giving up: a goal reached yet still a frontier, blocked, unreachable for the navigator (e.g. behind a
      collision mark), or whose route the navigator finds over ``detour_factor`` times the cost it was chosen at
      (at least ``search_radius_m``; the way it assumed has closed) is barred for the episode with the cells
      within ``bar_radius_m`` of it. After ``max_unreachable_retargets`` goals in a row that the navigator finds
      unreachable (an agent its collision marks wall in, to which every frontier is unreachable), it keeps heading
      for the navigator's fallback target and chooses again at the next decision, not at every step.
    - Fallback, with no reachable frontier left: the reachable explored free cell farthest from the agent, a long
      sweep through known space that sees it again from new viewpoints, kept until reached or until a usable
      frontier cell appears.
    """

    name: ClassVar[str] = "frontier"
    min_frontier_cells: int = 5
    min_unknown_cells: int = 25
    search_radius_m: float = 3.0
    bar_radius_m: float = 0.5
    visited_clearance_m: float = 1.5
    turn_weight: float = 1.0
    detour_factor: float = 3.0
    max_unreachable_retargets: int = 3
    planner: PlannerConfig = field(default_factory=PlannerConfig)
    _goal: Cell | None = field(default=None, init=False, repr=False)
    _chosen_m: float = field(default=0.0, init=False, repr=False)  # the goal's path cost when chosen
    _unreachable_run: int = field(default=0, init=False, repr=False)  # goals in a row found unreachable
    _fallback: bool = field(default=False, init=False, repr=False)
    _barred: np.ndarray | None = field(default=None, init=False, repr=False)

    def reset(self, rng: np.random.Generator) -> None:
        super().reset(rng)
        self._goal, self._fallback, self._barred, self._unreachable_run = None, False, None, 0

    def decide(self, ctx: DecisionContext) -> Cell:
        if self._goal is None or (self._barred is not None and self._barred[self._goal]):
            return self._choose(ctx)
        if self._fallback:
            frontier_left = self._frontier(ctx, self._explored_area(ctx), off_path=False).any()
            return self._choose(ctx) if frontier_left else self._goal
        return self._goal if self._is_frontier(ctx, self._goal) else self._choose(ctx)

    def retarget(self, ctx: DecisionContext, status: NavStatus) -> Cell | None:
        if self._goal is not None and not self._give_up(ctx, status):
            return None
        return self._choose(ctx)

    def teacher_target(self, ctx: DecisionContext, arrived: bool) -> Cell:
        """The target to label a decision with (:mod:`symnav.policy.teachers`): the nearest usable frontier
        cell from where the agent stands now, after barring the previous target when the agent ``arrived`` where
        that label sent it and it is still a frontier (as :meth:`retarget` bars a goal reached in vain)."""
        if arrived and self._goal is not None and not self._fallback and self._is_frontier(ctx, self._goal):
            self._bar(self._goal, ctx.maps.shape[1:])
        return self._choose(ctx)

    def _give_up(self, ctx: DecisionContext, status: NavStatus) -> bool:
        """Whether to leave the current goal now; a frontier goal the agent cannot use is barred."""
        route_m = status.distance_m  # inf before the navigator's first plan for this goal: no verdict yet
        detour = math.isfinite(route_m) and route_m > self.detour_factor * max(self._chosen_m, self.search_radius_m)
        self._unreachable_run = self._unreachable_run + 1 if status.goal_unreachable else 0
        if status.goal_blocked or status.goal_unreachable or (detour and not self._fallback):
            self._bar(self._goal, ctx.maps.shape[1:])
            return self._unreachable_run <= self.max_unreachable_retargets
        if self._fallback:
            return status.goal_reached
        if not self._is_frontier(ctx, self._goal):
            return True
        if status.goal_reached:  # reached, yet still a frontier: nothing more to see from here
            self._bar(self._goal, ctx.maps.shape[1:])
            return True
        return False

    def _choose(self, ctx: DecisionContext) -> Cell:
        """The nearest usable frontier cell, else the nearest one next to the path, else the fallback."""
        area = self._explored_area(ctx)
        ai, aj = ctx.agent_cell
        r = int(round(self.search_radius_m / self.planner.res))
        near = Window(max(ai - r, area.i0), max(aj - r, area.j0), min(ai + r + 1, area.i1), min(aj + r + 1, area.j1))
        costs: dict[Window, tuple[DistanceField, np.ndarray]] = {}
        bound = math.inf  # the cost of the best frontier cell found so far: the larger window stops there
        for off_path in (True, False):
            frontier = self._frontier(ctx, area, off_path)
            for window in dict.fromkeys([near, area]):
                if window not in costs:
                    field_ = self._field(ctx, window, bound)
                    costs[window] = field_, field_.cost + self._turn_cost(ctx, window)
                field_, cost = costs[window]
                cost = np.where(frontier[window.within(area)], cost, np.inf)
                best = np.unravel_index(int(np.argmin(cost)), cost.shape)
                bound = float(cost[best])
                if math.isfinite(bound) and bound <= _exit_cost(field_, area):
                    self._goal, self._fallback = (int(best[0]) + window.i0, int(best[1]) + window.j0), False
                    self._chosen_m = float(field_.cost[best]) * self.planner.res
                    return self._goal
        self._goal, self._fallback = self._farthest_known(ctx, costs[area][0]), True
        return self._goal

    def _turn_cost(self, ctx: DecisionContext, window: Window) -> np.ndarray | float:
        """The turn steps to face each cell of ``window`` (by its bearing), in cells of path: a turn step takes
        the time of a forward step."""
        if self.turn_weight == 0:
            return 0.0
        rows = np.arange(window.i0, window.i1)[:, None] + 0.5 - ctx.pose[1] / self.planner.res
        cols = np.arange(window.j0, window.j1)[None, :] + 0.5 - ctx.pose[0] / self.planner.res
        error = np.abs((np.arctan2(rows, cols) - ctx.pose[2] + np.pi) % (2 * np.pi) - np.pi)
        steps = np.maximum(np.ceil((error - self.planner.turn_rad / 2) / self.planner.turn_rad), 0.0)
        return self.turn_weight * steps * self.planner.forward_m / self.planner.res

    def _frontier(self, ctx: DecisionContext, area: Window, off_path: bool) -> np.ndarray:
        """The usable frontier cells of ``area`` (bool, the window's shape); with ``off_path`` only those farther
        than ``visited_clearance_m`` from the agent's path."""
        mask = frontier_mask(ctx.maps[0][area.slices], ctx.maps[1][area.slices], self.min_unknown_cells)
        curves = frontier_components(mask)
        short = np.concatenate([[True], curves.sizes < self.min_frontier_cells])
        mask &= ~short[curves.labels]
        visited = ctx.maps[3][area.slices] > 0.5
        if off_path and visited.any():
            mask &= ndimage.distance_transform_edt(~visited) * self.planner.res > self.visited_clearance_m
        if self._barred is not None:
            mask &= ~self._barred[area.slices]
        return mask

    def _explored_area(self, ctx: DecisionContext) -> Window:
        """The bounding box of the explored cells and the agent, grown by the planner's crop margin."""
        explored = ctx.maps[1]
        rows, cols = np.flatnonzero(explored.any(axis=1)), np.flatnonzero(explored.any(axis=0))
        corners = [ctx.agent_cell] + ([(rows[0], cols[0]), (rows[-1], cols[-1])] if len(rows) else [])
        margin = int(round(self.planner.crop_margin_m / self.planner.res))
        return Window.around(corners, margin, explored.shape)

    def _field(self, ctx: DecisionContext, window: Window, limit: float) -> DistanceField:
        position, agent, _ = planning_position(ctx.pose, self.planner.res, ctx.maps.shape[1:])
        costmap = build_costmap(ctx.maps[0], window, self.planner, clear_around=position)
        return distance_field(costmap, agent, limit)

    def _farthest_known(self, ctx: DecisionContext, field_: DistanceField) -> Cell:
        window = field_.costmap.window
        known = (ctx.maps[1][window.slices] > 0.5) & (field_.costmap.classes == FREE) & np.isfinite(field_.cost)
        if self._barred is not None:  # a sweep goal the navigator could not use is not drawn again
            known &= ~self._barred[window.slices]
        if not known.any():
            return random_goal(ctx, self.rng)
        best = np.unravel_index(int(np.argmax(np.where(known, field_.cost, -1.0))), known.shape)
        return int(best[0]) + window.i0, int(best[1]) + window.j0

    @staticmethod
    def _is_frontier(ctx: DecisionContext, cell: Cell) -> bool:
        """Whether ``cell`` is still a frontier cell (judged on its 3 x 3 neighbourhood)."""
        i, j = cell
        rows, cols = slice(max(i - 1, 0), i + 2), slice(max(j - 1, 0), j + 2)
        local = frontier_mask(ctx.maps[0, rows, cols], ctx.maps[1, rows, cols])
        return bool(local[i - rows.start, j - cols.start])

    def _bar(self, cell: Cell, shape: tuple[int, int]) -> None:
        if self._barred is None:
            self._barred = np.zeros(shape, dtype=bool)
        r = int(math.ceil(self.bar_radius_m / self.planner.res))
        rows = np.arange(max(cell[0] - r, 0), min(cell[0] + r + 1, shape[0]))
        cols = np.arange(max(cell[1] - r, 0), min(cell[1] + r + 1, shape[1]))
        disk = (rows[:, None] - cell[0]) ** 2 + (cols[None, :] - cell[1]) ** 2 <= r * r
        self._barred[rows[0] : rows[-1] + 1, cols[0] : cols[-1] + 1] |= disk


def _exit_cost(field_: DistanceField, area: Window) -> float:
    """The least cost of the cells on the sides of ``field_``'s window that lie inside ``area`` (inf if none): a
    lower bound on the cost of any path that leaves the window within the area."""
    window, cost = field_.costmap.window, field_.cost
    sides = [
        cost[0] if window.i0 > area.i0 else None,
        cost[-1] if window.i1 < area.i1 else None,
        cost[:, 0] if window.j0 > area.j0 else None,
        cost[:, -1] if window.j1 < area.j1 else None,
    ]
    return min((float(side.min()) for side in sides if side is not None), default=math.inf)
