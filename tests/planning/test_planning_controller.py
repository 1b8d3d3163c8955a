"""The local controller: which way it turns, when it steps forward (symnav.planning.controller)."""

import math

import numpy as np
import pytest

from symnav.planning.controller import heading_error, steer
from symnav.sim.actions import Action
from symnav.sim.motion import compose

TURN, ALIGN, KEEP = math.radians(10), math.radians(5), math.radians(10)


def aim_at(bearing_deg: float, theta: float = 0.3) -> tuple[np.ndarray, tuple[float, float]]:
    pose = np.array([2.0, 3.0, theta])
    bearing = theta + math.radians(bearing_deg)
    return pose, (2.0 + math.cos(bearing), 3.0 + math.sin(bearing))


SIDES = [
    (30, Action.TURN_LEFT), (-30, Action.TURN_RIGHT), (4, Action.FORWARD), (-4, Action.FORWARD),
    (179, Action.TURN_LEFT), (-179, Action.TURN_RIGHT),
]  # fmt: skip


@pytest.mark.parametrize("bearing, action", SIDES)
def test_it_turns_toward_the_goal_side(bearing, action):
    pose, point = aim_at(bearing)
    assert steer(pose, point, TURN, ALIGN, KEEP, None) == action


def test_a_left_turn_increases_theta_and_each_turn_shrinks_the_error():
    rng = np.random.default_rng(0)
    for _ in range(200):
        pose, point = aim_at(float(rng.uniform(-180, 180)), theta=float(rng.uniform(-math.pi, math.pi)))
        action = steer(pose, point, TURN, ALIGN, KEEP, None)
        if action == Action.FORWARD:
            assert abs(heading_error(pose, point)) <= ALIGN
            continue
        turn = TURN if action == Action.TURN_LEFT else -TURN
        turned = compose(pose, np.array([0.0, 0.0, turn]))
        assert (turned[2] - pose[2]) % (2 * math.pi) == pytest.approx(turn % (2 * math.pi))
        assert abs(heading_error(turned, point)) < abs(heading_error(pose, point))


def test_a_forward_run_keeps_going_within_one_turn():
    pose, point = aim_at(8)
    assert steer(pose, point, TURN, ALIGN, KEEP, Action.FORWARD) == Action.FORWARD
    assert steer(pose, point, TURN, ALIGN, KEEP, Action.TURN_LEFT) == Action.TURN_LEFT
    assert steer(*aim_at(12), TURN, ALIGN, KEEP, Action.FORWARD) == Action.TURN_LEFT
    assert steer(*aim_at(8), TURN, ALIGN, ALIGN, Action.FORWARD) == Action.TURN_LEFT  # keep = align: the plain rule


def test_an_overshooting_turn_is_not_undone():
    # A noisy 11.5 degree left turn from +5.5 leaves -6: turning back right would overshoot again.
    assert steer(*aim_at(-6), TURN, ALIGN, KEEP, Action.TURN_LEFT) == Action.FORWARD
    assert steer(*aim_at(-6), TURN, ALIGN, KEEP, Action.TURN_RIGHT) == Action.TURN_RIGHT
    assert steer(*aim_at(-40), TURN, ALIGN, KEEP, Action.TURN_LEFT) == Action.TURN_RIGHT
