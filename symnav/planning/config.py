"""Planner and local-controller settings (docs/design.md, "Planner and local controller"; docs/background.md,
"Planner", "Collisions").

The motion figures (``forward_m``, ``turn_deg``, ``res``) must match the simulator's and the mapper's; the defaults
are the paper's (ANS's LoCoBot: forward 0.25 m, turns 10 degrees, 5 cm cells).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from symnav.errors import SymnavError


@dataclass(frozen=True)
class PlannerConfig:
    """How the navigator plans, steers and marks collisions."""

    res: float = 0.05  # metres per map cell
    agent_radius_m: float = 0.18
    # Extra clearance beyond the radius: obstacle cells are 5 cm squares, not points, and poses are noisy.
    clearance_m: float = 0.05
    # Cells within agent_radius_m + clearance_m of an obstacle are "inflated": passable, but each one costs this
    # many free cells, so paths keep clear of obstacles wherever they can and the agent is never walled in by its
    # own dilation (a pose error or a collision mark next to it).
    inflation_cost: float = 50.0
    short_term_goal_m: float = 0.5  # how far along the path the local controller aims (OccAnt: 0.5 m)
    goal_radius_m: float = 0.25  # the goal counts as reached within one forward step of it
    crop_margin_m: float = 1.5  # the planning window is the agent-goal box grown by this much (then 4x, then all)
    # Re-plan when a path cell within this path length gets closer to an obstacle than when planned; beyond it,
    # only when a path cell becomes an obstacle.
    replan_horizon_m: float = 2.0
    forward_m: float = 0.25
    turn_deg: float = 10.0
    # The controller turns until the heading error is at most align_deg (half a turn), then keeps stepping
    # forward while it stays at most keep_deg (symnav.planning.controller).
    align_deg: float = 5.0
    keep_deg: float = 10.0
    # A forward step whose sensed displacement is under collision_share * forward_m was blocked (ANS, OccAnt):
    # the cells ahead of the agent, from its rim out to collision_length_m further, become obstacles over a width
    # that starts at collision_width_m[0] and grows by collision_growth_m per consecutive collision up to
    # collision_width_m[1].
    collision_share: float = 0.7
    collision_length_m: float = 0.1
    collision_width_m: tuple[float, float] = (0.05, 0.45)
    collision_growth_m: float = 0.1

    def __post_init__(self) -> None:
        for name in (
            "res", "agent_radius_m", "inflation_cost", "short_term_goal_m", "goal_radius_m", "forward_m",
            "turn_deg", "align_deg", "keep_deg", "collision_share", "collision_length_m",
        ):  # fmt: skip
            if not getattr(self, name) > 0.0:
                raise SymnavError(f"planner config key '{name}' must be positive, got {getattr(self, name)!r}.")
        for name in ("clearance_m", "crop_margin_m", "replan_horizon_m", "collision_growth_m"):
            if not getattr(self, name) >= 0.0:
                raise SymnavError(f"planner config key '{name}' must be >= 0, got {getattr(self, name)!r}.")
        if self.agent_radius_m < self.res:
            raise SymnavError(
                f"planner config key 'agent_radius_m' ({self.agent_radius_m!r}) must be at least one map cell "
                f"(res = {self.res!r}): the planner clears the agent's own cell by its radius."
            )
        first, widest = self.collision_width_m
        if not 0.0 < first <= widest:
            raise SymnavError(
                f"planner config key 'collision_width_m' must be (first, widest) with 0 < first <= widest, "
                f"got {self.collision_width_m!r}."
            )

    @property
    def inflation_radius_cells(self) -> float:
        """Cells whose centre lies within this many cells of an obstacle cell's centre are inflated."""
        return (self.agent_radius_m + self.clearance_m) / self.res

    @property
    def turn_rad(self) -> float:
        return math.radians(self.turn_deg)

    @property
    def align_rad(self) -> float:
        return math.radians(self.align_deg)

    @property
    def keep_rad(self) -> float:
        return math.radians(self.keep_deg)
