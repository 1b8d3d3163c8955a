"""Planning: shortest paths on the dilated obstacle map, short-term goals and the local controller (paper Sec.
3.1; docs/design.md, "Planner and local controller"; interface in docs/architecture.md, "Planning")."""

from symnav.planning.config import PlannerConfig
from symnav.planning.costmap import CostMap, Window, build_costmap, planning_position
from symnav.planning.geodesic import DistanceField, distance_field
from symnav.planning.navigator import Navigator, NavStatus

__all__ = [
    "CostMap", "DistanceField", "NavStatus", "Navigator", "PlannerConfig", "Window", "build_costmap",
    "distance_field", "planning_position",
]  # fmt: skip
