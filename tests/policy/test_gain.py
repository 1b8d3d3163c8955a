"""The frontier gain: its box filter, its label carried through the pose, its utility, and an explorer that with the
gain off is `frontier`, step for step."""

import numpy as np
import pytest

from symnav.errors import SymnavError
from symnav.eval.evaluate import EvalConfig, replay
from symnav.planning import Window
from symnav.policy import PRIVILEGED, make_policy
from symnav.policy.base import DecisionContext, GroundTruth
from symnav.policy.gain import GainUtility
from symnav.policy.unseen import box_gain, cast_gain, coarse_cast, truth_label, unseen_label


def test_box_gain_is_the_sum_over_the_square_around_each_cell():
    label = np.random.default_rng(0).random((23, 31)) < 0.3
    got = box_gain(label, 4, 0.25)
    for i, j in [(0, 0), (5, 7), (22, 30), (11, 3)]:
        expected = label[max(i - 4, 0) : i + 5, max(j - 4, 0) : j + 5].sum() * 0.25
        assert got[i, j] == pytest.approx(expected)


def truth_and_context(pose_estimate, true_pose, size=60):
    obstacle = np.zeros((size, size), bool)
    obstacle[:, 40:] = True  # a solid block from column 40: only column 40 touches free floor
    seen = np.zeros((size, size), bool)
    seen[:20] = True
    truth = GroundTruth(obstacle=obstacle, navigable=~obstacle, seen=seen, res=0.05, pose=np.array(true_pose),
                        near_m=1.0, range_m=3.25)
    maps = np.zeros((4, size, size), np.float32)
    return truth, DecisionContext(maps=maps, pose=np.array(pose_estimate), agent_cell=(30, 30), local_size=16,
                                  truth=truth)


def test_the_label_is_the_true_floors_unseen_cells_carried_through_the_pose_estimate():
    truth, ctx = truth_and_context([1.5, 1.5, 0.0], [1.5, 1.5, 0.0])
    window = Window(0, 0, 60, 60)
    np.testing.assert_array_equal(unseen_label(ctx, window, "visible", 0.05) > 0.5, truth_label(truth, "visible"))
    free = unseen_label(ctx, window, "free", 0.05) > 0.5
    assert free[30, 39] and not free[30, 40] and not free[10, 10]  # seen rows and the wall are not free unseen
    # the estimate believes it faces +y while it truly faces +x: map cell ahead (+y) is the true cell ahead (+x)
    _, turned = truth_and_context([1.5, 1.5, np.pi / 2], [1.5, 1.5, 0.0])
    label = unseen_label(turned, window, "visible", 0.05)
    assert label[30 + 5, 30] == truth_label(truth, "visible")[30, 30 + 5]
    assert label[30 + 15, 30] == 0.0  # 15 cells ahead (+x) lies in the solid block, away from free floor


def test_the_utility_weighs_gain_against_path_as_documented():
    gain, path = np.array([1.0, 30.0, 8.0]), np.array([1.0, 12.0, 2.0])
    assert GainUtility("ratio", c_m=3.0).choose(gain, path) == 1  # 30/15 > 8/5 > 1/4
    assert GainUtility("linear", beta=0.3).choose(gain, path) == 2  # 2 - 2.4 < 1 - 0.3 < 12 - 9
    assert GainUtility("linear", beta=0.0).choose(gain, path) == 0  # no weight: the nearest
    # adaptive: with little left to see the margin is near 1, so the best ratio must double the nearest's
    assert GainUtility("adaptive", scale_m2=1e6).choose(gain, path) == 1  # 2.0 > 2 x 0.25
    assert GainUtility("adaptive", scale_m2=1e6).choose(np.array([1.0, 1.5]), np.array([1.0, 1.0])) == 0
    with pytest.raises(SymnavError, match="unknown gain utility 'best'"):
        GainUtility("best")
    with pytest.raises(SymnavError, match="c_m > 0"):
        GainUtility("ratio", c_m=0.0)


def test_the_privileged_twin_is_privileged_and_needs_the_truth():
    policy = make_policy("frontier-gain-oracle", target="free", utility="linear", beta=0.2)
    assert policy.privileged and "frontier-gain-oracle" in PRIVILEGED and policy.name == "frontier-gain-oracle"
    with pytest.raises(SymnavError, match="unknown gain target 'walls'"):
        make_policy("frontier-gain-oracle", target="walls")


def test_the_cast_gain_counts_what_rays_reach_before_a_wall_where_the_square_counts_through_it():
    obstacle = np.zeros((60, 60), bool)
    obstacle[20:25, 20:25] = True
    obstacle[21:24, 21:24] = False  # a 3 x 3 room inside a ring of wall, 5 x 5 in all
    seen = np.zeros((60, 60), bool)
    truth = GroundTruth(obstacle=obstacle, navigable=~obstacle, seen=seen, res=0.05, pose=np.array([1.5, 1.5, 0.0]),
                        near_m=1.0, range_m=3.25)
    ctx = DecisionContext(maps=np.zeros((4, 60, 60), np.float32), pose=np.array([1.5, 1.5, 0.0]),
                          agent_cell=(30, 30), local_size=16, truth=truth)
    area, room = Window(0, 0, 60, 60), np.array([[22, 22]])
    assert cast_gain(ctx, area, room, 1.0, 0.05) == pytest.approx(25 * 0.0025)  # the room and its wall, once each
    square = box_gain(unseen_label(ctx, area, "visible", 0.05), 20, 0.0025)[22, 22]
    assert square == pytest.approx(41 * 41 * 0.0025)  # the square of 1 m counts the floor beyond the wall
    seen[21:24, 21:24] = True
    assert cast_gain(ctx, area, room, 1.0, 0.05) == pytest.approx(16 * 0.0025)  # seen cells count no more
    policy = make_policy("frontier-gain-cast-oracle")
    assert policy.privileged and "frontier-gain-cast-oracle" in PRIVILEGED


def test_the_cast_target_of_a_block_is_the_exact_gain_of_its_explored_free_cell_nearest_the_centre():
    obstacle = np.zeros((60, 60), bool)
    obstacle[20:25, 20:25] = True
    obstacle[21:24, 21:24] = False
    truth = GroundTruth(obstacle=obstacle, navigable=~obstacle, seen=np.zeros((60, 60), bool), res=0.05,
                        pose=np.array([1.5, 1.5, 0.0]), near_m=1.0, range_m=3.25)
    maps = np.zeros((4, 60, 60), np.float32)
    maps[0], maps[1, 20:25, 20:25] = obstacle, 1.0  # the agent has mapped the room and its wall
    ctx = DecisionContext(maps=maps, pose=np.array([1.5, 1.5, 0.0]), agent_cell=(22, 22), local_size=16,
                          truth=truth)
    target = coarse_cast(ctx, Window(16, 16, 32, 32), 8, 0.05)
    # block (0, 0) holds the room's cells 21-23 (its centre is the corner of cell 20); the others hold no free cell
    assert target.shape == (2, 2) and np.isnan(target[[0, 1, 1], [1, 0, 1]]).all()
    assert target[0, 0] == pytest.approx(cast_gain(ctx, Window(0, 0, 60, 60), np.array([[21, 21]]), 3.25, 0.05)[0])
    assert 9 * 0.0025 < target[0, 0] <= 25 * 0.0025  # the room and part of its wall, nothing beyond


def test_with_the_gain_off_the_explorer_is_frontier_step_for_step():
    cfg = EvalConfig(policy="frontier", scenes="procedural-small/val", seeds=1, steps=300)
    for index in (0, 1, 2):
        _, frontier = replay(cfg, 0, index)
        _, off = replay(cfg, 0, index, make_policy("frontier-gain-oracle", utility="off"))
        np.testing.assert_array_equal(off.true_path, frontier.true_path)
        assert off.goals == frontier.goals
    _, on = replay(cfg, 0, 0, make_policy("frontier-gain-oracle"))
    _, frontier = replay(cfg, 0, 0)
    assert on.goals != frontier.goals  # the gain changes the choice: the test above can fail
