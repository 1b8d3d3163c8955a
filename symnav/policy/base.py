"""The global-policy interface every policy implements, and what it sees at a decision (paper Sec. 3.1-3.2;
docs/architecture.md, "Global policies").

A global policy picks a long-term goal (a map cell) every ``decision_period`` low-level steps (the task's, 25:
:mod:`symnav.task`) (:meth:`GlobalPolicy.decide`) and
may replace it at the steps in between (:meth:`GlobalPolicy.retarget`, given the navigator's
:class:`~symnav.planning.NavStatus`). The learned policies act on the 16 x 16 goal grid over the agent's local
G x G window: action ``a = 16 row + col`` is window pixel ``(s row + s // 2, s col + s // 2)`` with the cell
size ``s = G // 16`` (15 and ``(15 row + 7, 15 col + 7)`` for the paper's G = 240; :func:`goal_cell`). A window
that the grid does not divide is refused.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass
from functools import cached_property
from typing import ClassVar

import numpy as np

from symnav.errors import SymnavError
from symnav.mapping.frontier import frontier_mask
from symnav.mapping.state import policy_state, window_origin
from symnav.planning import NavStatus
from symnav.task import TASK, task_field, task_value

GRID = TASK.goal_grid  # the goal grid is GRID x GRID cells over the local window

Cell = tuple[int, int]


def grid_step(local_size: int) -> int:
    """Window pixels per goal-grid cell, ``local_size // GRID`` (15 for G = 240); a window the goal grid does not
    divide into whole cells is refused."""
    if local_size < GRID or local_size % GRID:
        raise SymnavError(f"the local window size local_size = {local_size} is not a multiple of the {GRID} x "
                          f"{GRID} goal grid; use a multiple of {GRID} (the paper's is 240).")
    return local_size // GRID


def goal_cell(action: int, window_origin: Cell, map_size: int | None = None, local_size: int | None = None) -> Cell:
    """The map cell of goal-grid ``action`` over the ``local_size`` window whose pixel (0, 0) is map cell
    ``window_origin``: ``(i0 + s row + s // 2, j0 + s col + s // 2)`` with ``row, col = divmod(action, 16)`` and
    ``s = grid_step(local_size)``; clamped onto an ``map_size`` x ``map_size`` map when ``map_size`` is given (a
    window near the map's edge reaches past it); ``local_size`` defaults to the task's window."""
    step = grid_step(task_value("window", local_size))
    row, col = divmod(int(action), GRID)
    i = window_origin[0] + step * row + step // 2
    j = window_origin[1] + step * col + step // 2
    if map_size is not None:
        i, j = min(max(i, 0), map_size - 1), min(max(j, 0), map_size - 1)
    return i, j


@dataclass(frozen=True, eq=False)
class GroundTruth:
    """Privileged facts of the simulator at a decision, for the oracle and its labels only (never part of a
    policy's state): the true floor, the cells seen so far, the true pose, and the sensor's floor range."""

    obstacle: np.ndarray  # bool (H, W) scene cells, row index growing with y
    navigable: np.ndarray  # bool (H, W)
    seen: np.ndarray  # bool (H, W): the ground-truth seen grid so far (the area-seen metric)
    res: float  # metres per scene cell
    pose: np.ndarray  # the true pose (x, y, theta), scene frame
    near_m: float  # the nearest floor the camera sees (its lowest pixel row)
    range_m: float  # the vision range of the seen grid


def carry(xy: np.ndarray, source: np.ndarray, target: np.ndarray) -> np.ndarray:
    """Points (N, 2) placed relative to pose ``source`` carried over to pose ``target``: from the map frame to the
    world with ``(pose estimate, true pose)`` (where the agent reaches a map cell through its estimate), back
    with ``(true pose, pose estimate)``."""
    angle = target[2] - source[2]
    c, s = math.cos(angle), math.sin(angle)
    d = xy - source[:2]
    return np.stack([target[0] + c * d[:, 0] - s * d[:, 1], target[1] + s * d[:, 0] + c * d[:, 1]], axis=1)


@dataclass(frozen=True, eq=False)
class DecisionContext:
    """What a global policy sees: the mapper's (4, M, M) ``maps``, pose estimate and cell; derived views are
    computed on first use and kept."""

    maps: np.ndarray  # float32 (4, M, M): obstacle, explored, current location, visited
    pose: np.ndarray  # map-frame (x, y, theta)
    agent_cell: Cell
    local_size: int = task_field("window")  # G
    truth: GroundTruth | None = None  # given to privileged policies and teachers only
    explored_box: tuple[slice, slice] | None = None  # the mapper's box of the explored cells (None: not known)

    def __post_init__(self) -> None:
        grid_step(self.local_size)

    def goal_cell(self, action: int) -> Cell:
        """The map cell of goal-grid ``action`` over this context's window, clamped onto the map."""
        return goal_cell(action, self.window_origin, self.map_size, self.local_size)

    @property
    def map_size(self) -> int:
        return self.maps.shape[1]

    @cached_property
    def obstacle(self) -> np.ndarray:
        """Bool (M, M)."""
        return self.maps[0] > 0.5

    @cached_property
    def explored(self) -> np.ndarray:
        """Bool (M, M)."""
        return self.maps[1] > 0.5

    @cached_property
    def window_origin(self) -> Cell:
        """The map cell at pixel (0, 0) of the local G x G window."""
        return window_origin(self.agent_cell, self.local_size)

    @cached_property
    def state(self) -> np.ndarray:
        """The float32 (8, G, G) policy state (docs/design.md, "Global policy")."""
        return policy_state(self.maps, self.agent_cell, self.local_size)

    @cached_property
    def global_frontier(self) -> np.ndarray:
        """Bool (M, M) frontier cells of the whole map."""
        return frontier_mask(self.maps[0], self.maps[1], explored_box=self.explored_box)

    @cached_property
    def frontier(self) -> np.ndarray:
        """Bool (G, G) frontier cells of the local window (False outside the map), for FBE-RL."""
        g, size = self.local_size, self.map_size
        i0, j0 = self.window_origin
        local = np.zeros((g, g), dtype=bool)
        rows = slice(max(i0, 0), min(i0 + g, size))
        cols = slice(max(j0, 0), min(j0 + g, size))
        if rows.start < rows.stop and cols.start < cols.stop:
            local[rows.start - i0 : rows.stop - i0, cols.start - j0 : cols.stop - j0] = self.global_frontier[rows, cols]
        return local


class GlobalPolicy(ABC):
    """A long-term goal picker; ``name`` is its registry name (:func:`symnav.policy.make_policy`)."""

    name: ClassVar[str]
    privileged: ClassVar[bool] = False  # it needs ``ctx.truth`` (the oracle): an upper reference, not a baseline

    @classmethod
    def privileged_with(cls, *leading) -> bool:
        """Whether the policy this class makes from a registry line's leading arguments is privileged: the class
        flag (a class whose instances take the flag from an argument says so from the same argument)."""
        return cls.privileged

    def reset(self, rng: np.random.Generator) -> None:
        """Start an episode; ``rng`` is the policy's only source of randomness."""
        self.rng = rng

    @abstractmethod
    def decide(self, ctx: DecisionContext) -> Cell:
        """The long-term goal (a map cell inside the map) at a global decision, every ``decision_period`` steps."""

    def retarget(self, ctx: DecisionContext, status: NavStatus) -> Cell | None:
        """A new goal between decisions, or None to keep the current one (the default)."""
        return None
