import math

import numpy as np

from symnav.sim.actions import FORWARD, TURN_LEFT, TURN_RIGHT, Action
from symnav.sim.motion import compose, relative, wrap_angle


def test_action_values_follow_the_architecture():
    assert (FORWARD, TURN_LEFT, TURN_RIGHT) == (0, 1, 2)
    assert Action(1) is Action.TURN_LEFT


def test_compose_moves_along_the_heading_and_left_is_positive():
    np.testing.assert_allclose(compose([1.0, 2.0, math.pi / 2], [0.25, 0.0, 0.0]), [1.0, 2.25, math.pi / 2])
    np.testing.assert_allclose(compose([1.0, 2.0, 0.0], [0.0, 0.5, 0.1]), [1.0, 2.5, 0.1])


def test_wrap_angle_range():
    assert wrap_angle(math.pi) == -math.pi
    assert math.isclose(wrap_angle(3 * math.pi / 2), -math.pi / 2)
    assert math.isclose(wrap_angle(-7.0), -7.0 + 2 * math.pi)


def test_relative_inverts_compose():
    rng = np.random.default_rng(0)
    for _ in range(200):
        a = np.array([*rng.uniform(-5, 5, 2), rng.uniform(-np.pi, np.pi)])
        d = np.array([*rng.uniform(-1, 1, 2), rng.uniform(-3, 3)])
        b = compose(a, d)
        np.testing.assert_allclose(relative(a, b), d, atol=1e-12)
        np.testing.assert_allclose(compose(a, relative(a, b)), b, atol=1e-12)
