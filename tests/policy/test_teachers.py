"""Teachers and their labels (symnav.policy.teachers) and the privileged oracles (symnav.policy.oracle)."""

from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from symnav.errors import SymnavError
from symnav.planning import PlannerConfig
from symnav.policy import GRID, DecisionContext, goal_cell, make_policy
from symnav.policy.base import GroundTruth
from symnav.policy.labels import agent_field, line_exit, window_action, window_cell
from symnav.policy.oracle import OracleScorer
from symnav.policy.teachers import ORACLE_TEMPERATURE, OracleTeacher, make_teacher
from symnav.sim.seen import NO_MASK, full_turn_view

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


def truth_at(truth: GroundTruth, agent) -> GroundTruth:
    """``truth`` with the true pose at ``agent``'s cell centre (the map frame is the scene's here)."""
    return GroundTruth(**{**truth.__dict__, "pose": np.array([(agent[1] + 0.5) * RES, (agent[0] + 0.5) * RES, 0.0])})


def room_beyond_the_window():
    """A 28 m map: room A (rows 140-420, cols 60-460) holds the agent's whole window and is seen; a walled closet
    in it (interior rows 270-290, cols 120-150, just left of the window) and room B beyond A's right wall (cols
    470-550, through a door at rows 300-320) are not. Every window cell's centre is over 3.25 m from B and walled
    off from the closet, so no window cell sees anything new."""
    size = 560
    solid = np.ones((size, size), bool)
    solid[140:420, 60:460] = False  # room A
    solid[300:320, 460:470] = False  # the door
    solid[140:420, 470:550] = False  # room B
    solid[262:298, 112:158] = True  # the closet's walls
    solid[270:290, 120:150] = False  # the closet
    seen = np.ones((size, size), bool)
    seen[270:290, 120:150] = seen[140:420, 470:550] = False
    agent = (280, 280)
    maps = np.zeros((4, size, size), np.float32)
    maps[0], maps[1] = solid & seen, seen
    truth = truth_at(GroundTruth(obstacle=solid, navigable=~solid, seen=seen, res=RES, pose=np.zeros(3),
                                 near_m=1.26, range_m=3.25), agent)
    pose = truth.pose.copy()
    return DecisionContext(maps=maps, pose=pose, agent_cell=agent, truth=truth)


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


def test_the_straight_line_to_a_walled_off_target_always_leaves_by_the_window_edge_it_crosses():
    """The soak run's crash (issue 19): ``frontier-labels`` on mp3d:house45_floor_0 labelled a target 175 rows
    above the agent with no path to it, and in floats the line's crossing of the window's top edge,
    ``119 / 175 * 175``, rounded to just past the edge: no grid cell. Every row distance up to 200 is tried here,
    up and left, the target cut off by a wall across the whole map."""
    size, agent = 400, (200, 200)
    obstacle = np.zeros((size, size), bool)
    obstacle[60:64, :] = True
    maps = np.zeros((4, size, size), np.float32)
    pose = np.array([(agent[1] + 0.5) * RES, (agent[0] + 0.5) * RES, 0.0])
    for wall, edge in ((obstacle, lambda a: a // GRID), (obstacle.T, lambda a: a % GRID)):
        maps[0], maps[1] = wall, 1.0
        ctx = DecisionContext(maps=maps.copy(), pose=pose, agent_cell=agent)
        for far in range(60):
            target = (far, agent[1] + 7) if wall is obstacle else (agent[0] + 7, far)
            action = window_action(ctx, target, PlannerConfig())
            assert action is not None and edge(action) == 0, (target, action)


@settings(derandomize=True, database=None, max_examples=500, deadline=None)
@given(st.integers(-500, 500), st.integers(-500, 500), st.sampled_from([2, 15, 240]), st.data())
def test_the_straight_line_leaves_the_window_on_its_border_and_on_the_line(i0, j0, size, data):
    """:func:`line_exit` for any agent in any window and any target: the target itself inside the window, else a
    border cell of the window, the floor of a point of the line from the agent to the target."""
    agent = (i0 + data.draw(st.integers(0, size - 1)), j0 + data.draw(st.integers(0, size - 1)))
    target = (data.draw(st.integers(-3000, 3000)), data.draw(st.integers(-3000, 3000)))
    i, j = line_exit(agent, target, (i0, j0), size)
    assert i0 <= i < i0 + size and j0 <= j < j0 + size
    if i0 <= target[0] < i0 + size and j0 <= target[1] < j0 + size:
        assert (i, j) == target
        return
    assert i in (i0, i0 + size - 1) or j in (j0, j0 + size - 1)
    # (i, j) is the floor of agent + s (target - agent) for one s in [0, 1]
    (ai, aj), (di, dj) = agent, (target[0] - agent[0], target[1] - agent[1])
    low = max(Fraction(i - ai, di) if di > 0 else 0, Fraction(i + 1 - ai, di) if di < 0 else 0,
              Fraction(j - aj, dj) if dj > 0 else 0, Fraction(j + 1 - aj, dj) if dj < 0 else 0)
    high = min(Fraction(i + 1 - ai, di) if di > 0 else 1, Fraction(i - ai, di) if di < 0 else 1,
               Fraction(j + 1 - aj, dj) if dj > 0 else 1, Fraction(j - aj, dj) if dj < 0 else 1)
    assert low <= high and (di or ai == i) and (dj or aj == j)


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
    with pytest.raises(SymnavError, match="unknown teacher 'sage'; choose one of: frontier, frontier-gain, oracle, "
                                          "oracle-map"):
        make_teacher("sage")
    with pytest.raises(SymnavError, match="unknown oracle scope 'room'; choose one of: window, map"):
        OracleScorer(scope="room")
    assert make_policy("oracle").privileged and not make_policy("frontier-labels").privileged
    assert not make_policy("frontier-gain-labels").privileged
    assert make_policy("oracle-map").privileged and make_policy("oracle-map").name == "oracle-map"


def test_the_privileged_policies_are_those_whose_own_flag_is_set():
    from symnav.policy import LEARNED, POLICIES, PRIVILEGED

    flags = {name: make_policy(name).privileged for name in POLICIES if name not in LEARNED}
    assert PRIVILEGED == {name for name, flag in flags.items() if flag} == {
        "oracle", "oracle-map", "frontier-gain-oracle", "frontier-gain-cast-oracle"}


def test_beyond_an_explored_window_the_whole_map_oracle_heads_for_the_unseen_room():
    ctx = room_beyond_the_window()
    assert OracleScorer().score(ctx).scores.max() == 0  # nothing new from any window cell
    # the window oracle falls back to the nearest unseen floor by straight line: the closet, out of the window's
    # left edge (walled in, so its label follows the straight line)
    window = OracleTeacher().label(ctx)
    assert divmod(window.action, GRID)[1] == 0 and np.isfinite(window.logits).all()
    # the whole-map oracle sees room B's area from a viewpoint beyond the door, past the window's right edge,
    # and its label is where the planned path there leaves the window
    beyond = OracleScorer(scope="map").score(ctx).beyond
    assert beyond is not None and beyond.score > 0 and beyond.cell[1] >= 460
    label = make_teacher("oracle-map").label(ctx)
    assert label.action == beyond.action == window_action(ctx, beyond.cell, PlannerConfig())
    assert divmod(label.action, GRID)[1] == GRID - 1
    assert label.logits[label.action] == 0 and label.logits.max() == 0
    others = np.delete(label.logits, label.action)
    assert np.allclose(others[np.isfinite(others)], -1 / ORACLE_TEMPERATURE)  # the window cells' own scores: 0


@pytest.mark.parametrize("agent", [(150, 100), (150, 140), (120, 80)])
def test_the_whole_map_oracles_bounded_search_finds_the_best_lattice_viewpoint(agent):
    """Against every lattice viewpoint outside the window, scored on the field over the whole map: the best of
    them where it beats the window's best cell, None where none does."""
    obstacle, explored, truth = two_rooms()
    ctx = context(obstacle, explored, agent, truth_at(truth, agent))
    scores = OracleScorer(scope="map").score(ctx)
    field_ = agent_field(ctx, [(0, 0), (M - 1, M - 1)], PlannerConfig())
    (i0, j0), best, best_cell = ctx.window_origin, max(float(scores.scores.max()), 0.0), None
    for i in range((i0 + 7) % 15, M, 15):
        for j in range((j0 + 7) % 15, M, 15):
            if window_cell(ctx, (i, j)) is not None or not ctx.truth.navigable[i, j]:
                continue
            x, y = np.array([(j + 0.5) * RES]), np.array([(i + 0.5) * RES])
            gain = full_turn_view(ctx.truth.obstacle, ctx.truth.seen, RES, x, y, 1.26, 3.25, 360, NO_MASK)[0]
            score = gain / (field_.metres((i, j)) + 9.0)
            if score > best:
                best, best_cell = score, (i, j)
    if best_cell is None:
        assert scores.beyond is None
    else:
        assert scores.beyond.cell == best_cell and scores.beyond.score == pytest.approx(best)


def test_the_frontier_gain_teacher_labels_the_gain_explorers_target_and_needs_no_ground_truth():
    """Room A seen, room B behind the door unknown: the label is the window cell of the target ``frontier-gain``
    (the shipped predictor) chooses there, from the agent's map alone."""
    from symnav.policy.gain import GainExplorer

    obstacle, explored, _ = two_rooms()
    ctx = context(obstacle, explored, (150, 100))  # no truth: a privileged teacher would refuse
    explorer = GainExplorer()
    explorer.reset(np.random.default_rng(0))
    teacher = make_teacher("frontier-gain")
    teacher.reset(np.random.default_rng(0))
    label = teacher.label(ctx)
    assert label.action == window_action(ctx, explorer.teacher_target(ctx, False), PlannerConfig())
    assert not teacher.privileged and label.logits[label.action] == label.logits.max()
