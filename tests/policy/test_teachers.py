"""Teachers and their labels (symnav.policy.teachers) and the privileged oracle (symnav.policy.oracle)."""

import numpy as np
import pytest

from symnav.errors import SymnavError
from symnav.planning import PlannerConfig
from symnav.policy import GRID, DecisionContext, goal_cell, make_policy
from symnav.policy.base import GroundTruth
from symnav.policy.oracle import OracleScorer
from symnav.policy.teachers import OracleTeacher, make_teacher, window_action, window_cell

RES = 0.05
M = 320  # a 16 m map, larger than the 240-cell local window


def context(obstacle, explored, agent, truth=None) -> DecisionContext:
    maps = np.zeros((4, M, M), np.float32)
    maps[0], maps[1] = obstacle, explored
    pose = np.array([(agent[1] + 0.5) * RES, (agent[0] + 0.5) * RES, 0.0])
    return DecisionContext(maps=maps, pose=pose, agent_cell=agent, truth=truth)


def two_rooms():
    """Room A (rows 100-200, cols 60-160) and room B (cols 170-310) share a wall at cols 160-170 with a door at
    rows 145-160. The agent stands in A, which it has seen; B is unknown to its map and unseen."""
    solid = np.ones((M, M), bool)
    solid[100:200, 60:160] = False
    solid[100:200, 170:310] = False
    solid[145:160, 160:170] = False  # the door
    seen = np.zeros((M, M), bool)
    seen[95:205, 55:165] = True  # room A and its walls
    explored = seen.copy()
    known_obstacle = solid & seen
    truth = GroundTruth(obstacle=solid, navigable=~solid, seen=seen, res=RES, pose=np.zeros(3), near_m=1.26,
                        range_m=3.25)
    return known_obstacle, explored, truth


def test_the_label_of_a_target_inside_the_window_is_its_own_grid_cell():
    ctx = context(np.zeros((M, M), bool), np.ones((M, M), bool), (160, 160))
    i0, j0 = ctx.window_origin
    target = (i0 + 15 * 3 + 2, j0 + 15 * 11 + 14)
    assert window_cell(ctx, target) == 16 * 3 + 11
    assert window_action(ctx, target, PlannerConfig()) == 16 * 3 + 11
    assert window_action(ctx, goal_cell(200, ctx.window_origin), PlannerConfig()) == 200


def test_a_target_outside_the_window_is_labelled_where_the_path_to_it_leaves_the_window():
    """A wall along the window's bottom edge with one gap on the far left: the path to a target below the window
    runs through the gap, so the label is a bottom-row cell on the left, not the cell straight below the agent."""
    obstacle = np.zeros((M, M), bool)
    agent = (120, 160)
    ctx = context(obstacle, np.ones((M, M), bool), agent)
    i0, j0 = ctx.window_origin
    wall_row = i0 + 237  # its last three rows
    obstacle[wall_row : wall_row + 3, :] = True
    obstacle[wall_row : wall_row + 3, j0 + 5 : j0 + 25] = False  # the gap, in grid column 0 or 1
    ctx = context(obstacle, np.ones((M, M), bool), agent)
    target = (i0 + 240 + 30, agent[1])
    row, col = divmod(window_action(ctx, target, PlannerConfig()), GRID)
    assert row == GRID - 1 and col <= 2
    # without any path (the target is walled off), the straight line from the agent decides: straight down
    obstacle[wall_row : wall_row + 3, :] = True
    ctx = context(obstacle, np.ones((M, M), bool), agent)
    row, col = divmod(window_action(ctx, target, PlannerConfig()), GRID)
    assert row == GRID - 1 and col == (agent[1] - j0) // 15


def test_the_oracle_scores_the_unseen_room_behind_the_door_highest():
    obstacle, explored, truth = two_rooms()
    agent = (150, 100)
    truth = GroundTruth(**{**truth.__dict__, "pose": np.array([(agent[1] + 0.5) * RES, (agent[0] + 0.5) * RES, 0.0])})
    ctx = context(obstacle, explored, agent, truth)
    scores = OracleScorer().score(ctx).scores
    centres = [goal_cell(a, ctx.window_origin, M) for a in range(GRID * GRID)]
    in_b = [a for a, (i, j) in enumerate(centres) if 100 <= i < 200 and 170 <= j < 310]
    in_a = [a for a, (i, j) in enumerate(centres) if 100 <= i < 200 and 60 <= j < 160]
    assert np.isfinite(scores[in_b]).all()  # reachable through the door (unknown space is passable)
    assert scores[in_b].max() > 3 * scores[in_a].max()  # cells of A see into B only by the door
    best = int(np.argmax(scores))
    i, j = centres[best]
    assert 100 <= i < 200 and 165 <= j < 310
    label = OracleTeacher().label(ctx)
    assert label.action == best and label.logits[best] == 0 and label.logits.max() == 0


def test_with_nothing_left_to_see_the_oracle_heads_for_the_nearest_unseen_floor():
    obstacle, explored, truth = two_rooms()
    agent = (150, 100)
    seen = np.ones((M, M), bool)
    seen[100:200, 300:310] = False  # only the far strip of room B, over 4 m beyond every goal cell's centre
    truth = GroundTruth(**{**truth.__dict__, "seen": seen,
                           "pose": np.array([(agent[1] + 0.5) * RES, (agent[0] + 0.5) * RES, 0.0])})
    ctx = context(obstacle, explored, agent, truth)
    label = OracleTeacher().label(ctx)  # every score is 0: the fallback
    row, col = divmod(label.action, GRID)
    assert col == GRID - 1  # toward the strip, through the right edge of the window
    assert np.isfinite(label.logits).all() and label.logits[label.action] == 0


def test_the_oracle_needs_the_ground_truth_and_unknown_teachers_are_refused():
    obstacle, explored, _ = two_rooms()
    with pytest.raises(SymnavError, match="sees the true floor"):
        OracleTeacher().label(context(obstacle, explored, (150, 100)))
    with pytest.raises(SymnavError, match="unknown teacher 'sage'; choose one of: frontier, oracle"):
        make_teacher("sage")
    assert make_policy("oracle").privileged and not make_policy("frontier-labels").privileged
