"""The deterministic local controller (design doc, "Planner and local controller"; it stands in for ANS's
learned local policy, as the heuristic policies of Neural-SLAM and OccAnt do).

Turn toward the short-term goal while the heading error exceeds half a turn, else step forward: with exact
10 degree turns the heading ends within 5 degrees of the goal's bearing before every forward step. A real turn is
not exact (LoCoBot's are 10.5-12 degrees), so a turn can jump over that 10 degree band and the next one back
over it again, forever; hence the one exception: right after a turn the other way, an error under one turn means
the last turn overshot, and the controller steps forward (its error is then below a turn, not half a turn).
"""

from __future__ import annotations

import math

import numpy as np

from symnav.sim.actions import Action
from symnav.sim.motion import wrap_angle


def heading_error(pose: np.ndarray, point: tuple[float, float]) -> float:
    """The angle (radians, in [-pi, pi), positive = to the left) from the heading of ``pose`` to ``point``."""
    x, y, theta = (float(v) for v in pose)
    return wrap_angle(math.atan2(point[1] - y, point[0] - x) - theta)


def steer(pose: np.ndarray, point: tuple[float, float], turn_rad: float, last_action: Action | None = None) -> Action:
    """The action that brings ``pose`` toward ``point`` (x, y): a left turn increases theta."""
    error = heading_error(pose, point)
    turn = Action.TURN_LEFT if error > 0 else Action.TURN_RIGHT
    overshot = {turn, last_action} == {Action.TURN_LEFT, Action.TURN_RIGHT} and abs(error) < turn_rad
    if abs(error) <= turn_rad / 2 or overshot:
        return Action.FORWARD
    return turn
