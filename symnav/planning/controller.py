"""The deterministic local controller (docs/design.md, "Planner and local controller"; it stands in for ANS's
learned local policy, as the heuristic policies of Neural-SLAM and OccAnt do).

Turn toward the short-term goal while the heading error exceeds ``align`` (half a turn: with exact 10 degree turns
the heading then ends within 5 degrees of the goal's bearing), else step forward; once moving, keep stepping
forward while the error stays within ``keep`` (hysteresis). Headings come in 10 degree steps, so a bearing between
two of them leaves an error near 5 degrees that a plain threshold turns away from and back to every other step;
``keep`` = ``align`` is that plain rule. A real turn is not exact either (LoCoBot's are 10.5-12 degrees) and can
jump over the band and back, forever; so right after a turn the other way, an error under one turn means the last
turn overshot, and the controller steps forward.
"""

from __future__ import annotations

import math

import numpy as np

from symnav.sim.actions import Action
from symnav.sim.motion import wrap_angle


def heading_error(pose: np.ndarray, point: tuple[float, float]) -> float:
    """The angle (radians, in [-pi, pi), positive = to the left) from the heading of ``pose`` to ``point``."""
    x, y, theta = pose.tolist()
    return wrap_angle(math.atan2(point[1] - y, point[0] - x) - theta)


def steer(
    pose: np.ndarray, point: tuple[float, float], turn: float, align: float, keep: float, last: Action | None
) -> Action:
    """The action that brings ``pose`` toward ``point`` (x, y) after action ``last``; angles in radians, a left
    turn increases theta."""
    error = heading_error(pose, point)
    side = Action.TURN_LEFT if error > 0 else Action.TURN_RIGHT
    overshot = last not in (side, Action.FORWARD, None) and abs(error) < turn  # right after a turn the other way
    if abs(error) <= (keep if last == Action.FORWARD else align) or overshot:
        return Action.FORWARD
    return side
