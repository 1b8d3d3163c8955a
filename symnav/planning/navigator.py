"""The navigator: from the mapper's obstacle map, the pose estimate and a long-term goal to one action (paper
Sec. 3.1, ANS's planner and local policy; docs/design.md, "Planner and local controller").

Each :meth:`Navigator.act`:

1. infers from the odometry whether the last forward step collided, and if so marks the patch ahead
   (:mod:`symnav.planning.collision`);
2. re-plans only when it must: the goal changed, there is no plan yet, the last step collided, the agent left the
   plan's window or its reachable cells, or newly seen obstacles spoil the path ahead (a cell within
   ``replan_horizon_m`` of it now inflated or lethal where it was not, or any cell of it now lethal). Obstacles
   are only ever added, so a path that no new obstacle touches stays the shortest one; re-planning whenever the
   short-term goal is reached (OccAnt's rule) would find the same path, because the field from the goal already
   holds the shortest path from every cell;
3. a plan snaps the goal to the nearest passable cell, checks that the agent can reach it on a window around
   both, widening the window (4x margin, then the known world's box, which stands for the whole map:
   :meth:`~symnav.planning.costmap.Window.known`) before it calls the goal unreachable and heads for
   the cell of the agent's reachable region nearest to it instead, then solves one distance field from that
   target (:mod:`symnav.planning.geodesic`). The agent's own cell is always passable (a pose off the map is
   planned from the nearest map cell, :func:`~symnav.planning.costmap.planning_position`), so every plan has a
   target the agent is connected to (docs/planner.md, "Unreachable goals");
4. walks down the field from the agent's cell, takes the short-term goal about ``short_term_goal_m`` along the
   path (:mod:`symnav.planning.lookahead`) and steers toward it (:mod:`symnav.planning.controller`). Within
   ``goal_radius_m`` of the target it turns left on the spot, looking around, until it gets another goal.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np
from numba import njit
from scipy import ndimage

from symnav.errors import SymnavError
from symnav.planning.collision import CollisionMarks
from symnav.planning.config import PlannerConfig
from symnav.planning.controller import steer
from symnav.planning.costmap import (
    FREE,
    LETHAL,
    CostMap,
    Window,
    build_costmap,
    class_at,
    inflation_disk,
    is_lethal,
    planning_position,
)
from symnav.planning.geodesic import DistanceField, distance_field
from symnav.planning.lookahead import short_term_goal_point
from symnav.sim.actions import Action

Cell = tuple[int, int]
_FOUR = ndimage.generate_binary_structure(2, 1)  # ndimage.label's default connectivity, built once


@dataclass(frozen=True)
class NavStatus:
    """What the navigator tells the global policy after each step (its ``retarget`` reads it).

    ``goal_reached``: the agent stands within ``goal_radius_m`` of the target (the goal, or the reachable cell
    nearest to it when ``goal_unreachable``). ``goal_unreachable``: no path reaches the goal on the current map
    (unknown space counted free). ``goal_blocked``: the goal cell itself is an obstacle (mapped or a collision
    mark). ``plan_failures``: how many plans for the current goal found it unreachable. ``off_map``: the pose
    lies off the map, and the agent is planned from the map cell nearest to it.
    """

    goal_reached: bool = False
    goal_unreachable: bool = False
    goal_blocked: bool = False
    plan_failures: int = 0
    collided: bool = False  # the last forward step fell short (inferred from the odometry)
    replanned: bool = False
    target: Cell | None = None
    short_term_goal: Cell | None = None
    distance_m: float = math.inf  # travel cost left to the target, in metres of free path
    off_map: bool = False


@dataclass(frozen=True, eq=False)
class _Plan:
    goal: Cell
    target: Cell
    unreachable: bool
    field: DistanceField


class Navigator:
    """Planner + local controller of one agent; call :meth:`reset` at each episode start."""

    def __init__(self, cfg: PlannerConfig | None = None):
        self.cfg = cfg or PlannerConfig()
        self.collisions = CollisionMarks(self.cfg)
        self._disk = inflation_disk(self.cfg.inflation_radius_cells)
        self._clear_r2 = (self.cfg.agent_radius_m / self.cfg.res) ** 2
        self.reset()

    def reset(self) -> None:
        self.collisions.reset((0, 0))
        self._plan: _Plan | None = None
        self._goal: Cell | None = None
        self._failures = 0
        self._last_action: Action | None = None

    @property
    def plan_window(self) -> Window | None:
        """The window the current plan was solved on (for figures and tests)."""
        return None if self._plan is None else self._plan.field.costmap.window

    def act(
        self, obstacle: np.ndarray, pose: np.ndarray, goal_cell: Cell, last_odometry: np.ndarray
    ) -> tuple[Action, NavStatus]:
        """One action toward ``goal_cell`` (map cell; clamped onto the map) from ``pose`` (map frame, metres).

        ``obstacle`` is the mapper's (M, M) obstacle channel (bool or {0, 1}); ``last_odometry`` the sensed
        (fwd, left, dtheta) of the previous step (zeros after a reset).
        """
        pose, goal, last_odometry = self._check(obstacle, pose, goal_cell, last_odometry)
        cfg = self.cfg
        if self.collisions.grid.shape != obstacle.shape:
            self.collisions.reset(obstacle.shape)
        if goal != self._goal:
            self._goal, self._failures, self._plan = goal, 0, None
        collided = self.collisions.update(self._last_action, last_odometry, pose)
        position, agent, off_map = planning_position(pose, cfg.res, obstacle.shape)
        path = None if self._plan is None or collided else self._follow(obstacle, agent, position)
        replanned = path is None
        if path is None:
            self._plan = self._make_plan(obstacle, agent, position, goal)
            path = self._plan.field.path_from(agent)
        plan = self._plan
        target_xy = ((plan.target[1] + 0.5) * cfg.res, (plan.target[0] + 0.5) * cfg.res)
        reached = math.hypot(target_xy[0] - pose[0], target_xy[1] - pose[1]) <= cfg.goal_radius_m
        if reached:
            action, short_term_goal = Action.TURN_LEFT, plan.target
        else:
            row, col = short_term_goal_point(plan.field, path, position, cfg)
            short_term_goal = self._clamp((int(math.floor(row)), int(math.floor(col))), obstacle.shape)
            aim = (col * cfg.res, row * cfg.res)
            action = steer(pose, aim, cfg.turn_rad, cfg.align_rad, cfg.keep_rad, self._last_action)
        self._last_action = action
        return action, NavStatus(
            goal_reached=reached,
            goal_unreachable=plan.unreachable,
            goal_blocked=bool(obstacle[goal] != 0 or self.collisions.grid[goal]),
            plan_failures=self._failures,
            collided=collided,
            replanned=replanned,
            target=plan.target,
            short_term_goal=short_term_goal,
            distance_m=plan.field.metres(agent),
            off_map=off_map,
        )

    def _follow(self, obstacle: np.ndarray, agent: Cell, position: tuple[float, float]) -> np.ndarray | None:
        """The current plan's path from ``agent``, or None when the plan no longer holds."""
        field = self._plan.field
        if not math.isfinite(field.at(agent)):
            return None
        path = field.path_from(agent)
        window = field.costmap.window
        if _path_worsened(
            path, field.costmap.classes, window.i0, window.j0, obstacle, self.collisions.grid, self._disk,
            position[0], position[1], self._clear_r2, self.cfg.replan_horizon_m / self.cfg.res,
        ):  # fmt: skip
            return None
        return path

    def _make_plan(self, obstacle: np.ndarray, agent: Cell, position: tuple[float, float], goal: Cell) -> _Plan:
        costmap, target, connected = self._connect(obstacle, agent, position, goal)
        if not connected:  # head for the reachable cell nearest to the goal, on the smallest window that holds a path
            self._failures += 1
            costmap, target, _ = self._connect(obstacle, agent, position, target)
        return _Plan(goal=goal, target=target, unreachable=not connected, field=distance_field(costmap, target))

    def _connect(
        self, obstacle: np.ndarray, agent: Cell, position: tuple[float, float], goal: Cell
    ) -> tuple[CostMap, Cell, bool]:
        """The smallest of the growing windows on which the agent reaches ``goal`` (snapped to the nearest passable
        cell), the snapped goal and True; if it reaches it on none, the known world's cost map, the cell of the
        agent's passable region nearest to ``goal`` (which the agent reaches on that map) and False."""
        for window in self._windows(obstacle, agent, goal):
            costmap = build_costmap(obstacle, window, self.cfg, self.collisions.grid, clear_around=position)
            passable = costmap.classes != LETHAL
            labels, _ = ndimage.label(passable, _FOUR)
            target = goal
            if not passable[window.local(goal)]:
                _, nearest = ndimage.distance_transform_edt(~passable, return_indices=True)
                a, b = window.local(goal)
                target = (int(nearest[0, a, b]) + window.i0, int(nearest[1, a, b]) + window.j0)
            if labels[window.local(target)] == labels[window.local(agent)]:
                return costmap, target, True
        return costmap, _nearest_reachable(labels, costmap.window, agent, goal), False

    def _windows(self, obstacle: np.ndarray, agent: Cell, goal: Cell) -> Iterator[Window]:
        """The growing planning windows, duplicates dropped: the agent-goal box grown by the crop margin, by 4x
        that, then the known world (which stands for the whole map), built only if the smaller ones fail."""
        margin = int(round(self.cfg.crop_margin_m / self.cfg.res))
        tried = [Window.around([agent, goal], margin, obstacle.shape)]
        yield tried[0]
        wider = Window.around([agent, goal], 4 * margin, obstacle.shape)
        if wider not in tried:
            tried.append(wider)
            yield wider
        rim = max(margin, int(math.ceil(self.cfg.inflation_radius_cells)) + 2)  # a free rim beyond the inflation
        known = Window.known(obstacle, self.collisions.grid, [agent, goal], rim)
        if known not in tried:
            yield known

    @staticmethod
    def _clamp(cell: Cell, shape: tuple[int, int]) -> Cell:
        return min(max(cell[0], 0), shape[0] - 1), min(max(cell[1], 0), shape[1] - 1)

    def _check(
        self, obstacle: np.ndarray, pose: np.ndarray, goal_cell: Cell, last_odometry: np.ndarray
    ) -> tuple[np.ndarray, Cell, np.ndarray]:
        if not isinstance(obstacle, np.ndarray) or obstacle.ndim != 2 or 0 in obstacle.shape:
            raise SymnavError(
                f"obstacle must be the mapper's 2-D (M, M) obstacle grid, got {getattr(obstacle, 'shape', obstacle)}."
            )
        pose = np.asarray(pose, dtype=np.float64).reshape(-1)
        if pose.shape != (3,) or not all(map(math.isfinite, pose.tolist())):
            raise SymnavError(f"pose must be a finite (x, y, theta) in the map frame, got {pose.tolist()}.")
        odometry = np.asarray(last_odometry, dtype=np.float64).reshape(-1)
        if odometry.shape != (3,) or not all(map(math.isfinite, odometry.tolist())):
            raise SymnavError(f"last_odometry must be a finite (fwd, left, dtheta), got {odometry.tolist()}.")
        try:
            i, j = (int(v) for v in goal_cell)
        except (TypeError, ValueError):
            raise SymnavError(f"goal_cell must be a map cell (i, j) of two integers, got {goal_cell!r}.") from None
        return pose, self._clamp((i, j), obstacle.shape), odometry


def _nearest_reachable(labels: np.ndarray, window: Window, agent: Cell, goal: Cell) -> Cell:
    """The cell of the agent's connected passable region (``labels`` of the passable cells of ``window``, 0 on
    lethal ones) nearest (Euclidean) to ``goal``; the agent's cell is passable, so the region is never empty."""
    region = labels == labels[window.local(agent)]
    _, nearest = ndimage.distance_transform_edt(~region, return_indices=True)
    a, b = window.local(goal)
    return int(nearest[0, a, b]) + window.i0, int(nearest[1, a, b]) + window.j0


@njit(cache=True, nogil=True)
def _path_worsened(path, classes, i0, j0, obstacle, extra, disk, ci, cj, clear_r2, horizon):
    """Whether a cell of ``path`` (map cells) is now worse than in the plan's ``classes`` (window at (i0, j0)),
    with the agent's disk around (ci, cj) cleared as when planning: any worse class within ``horizon`` cells of
    path length, only a newly lethal cell beyond (a wall farther on that comes closer gets looked at when the
    agent does)."""
    along = 0.0
    for k in range(path.shape[0]):
        i, j = path[k, 0], path[k, 1]
        if k > 0:
            along += math.hypot(i - path[k - 1, 0], j - path[k - 1, 1])
        then = classes[i - i0, j - j0]
        if then == LETHAL:
            continue
        if then == FREE and along <= horizon:  # the only case where an inflated cell counts: look at the disk
            if class_at(obstacle, extra, i, j, disk, ci, cj, clear_r2) != FREE:
                return True
        elif is_lethal(obstacle, extra, i, j, ci, cj, clear_r2):
            return True
    return False
