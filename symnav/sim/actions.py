"""The simulator's discrete actions (docs/design.md, "Simulator"; ANS's action space: forward 0.25 m, turns 10 deg)."""

from __future__ import annotations

from enum import IntEnum


class Action(IntEnum):
    """One low-level action; a left turn increases theta (docs/architecture.md, "Frames and units")."""

    FORWARD = 0
    TURN_LEFT = 1
    TURN_RIGHT = 2


FORWARD, TURN_LEFT, TURN_RIGHT = Action.FORWARD, Action.TURN_LEFT, Action.TURN_RIGHT
