"""Planning windows and the agent's planning position (symnav.planning.costmap)."""

import numpy as np

from symnav.planning import PlannerConfig, Window, build_costmap, distance_field, planning_position

CFG = PlannerConfig()


def test_the_known_world_stands_for_the_whole_map():
    """Around walls whose way round leaves the agent-goal box, the field on the known world's box gives the whole
    map's travel cost, far cheaper; a goal unreachable on it is unreachable on the whole map."""
    rng = np.random.default_rng(0)
    for _ in range(4):
        obstacle, marks = np.zeros((400, 400), bool), np.zeros((400, 400), bool)
        obstacle[150:250, 200] = True
        obstacle[150, 120:201] = True
        obstacle[249, 150:260] = True
        for _ in range(5):
            i, j = rng.integers(140, 260, 2)
            obstacle[i : i + rng.integers(2, 30), j : j + 3] = True
        marks[140:143, 300:303] = True  # a collision mark counts as known too
        agent, goal = (200, 190), (200, 215)
        known = Window.known(obstacle, marks, [agent, goal], 30)
        assert (known.i0, known.j0, known.j1) == (110, 90, 333)  # the mark at rows 140-142, columns 300-302
        assert known.shape[0] * known.shape[1] < 0.3 * 400 * 400
        whole = distance_field(build_costmap(obstacle, Window.whole(obstacle.shape), CFG, marks), goal)
        part = distance_field(build_costmap(obstacle, known, CFG, marks), goal)
        assert part.at(agent) == whole.at(agent) and 200 < part.at(agent) < 500
    sealed = obstacle.copy()
    sealed[190:211, 205] = True
    sealed[190, 205:225] = sealed[210, 205:225] = True
    sealed[190:211, 225] = True  # the goal in a closed box: unreachable on both
    assert not np.isfinite(distance_field(build_costmap(sealed, known, CFG, marks), agent).at(goal))


def test_a_map_with_nothing_known_gives_the_agent_goal_box():
    empty = np.zeros((100, 100), bool)
    assert Window.known(empty, empty, [(10, 10), (20, 30)], 5) == Window(5, 5, 26, 36)


def test_the_planning_position_of_a_pose_off_the_map_is_the_nearest_cell_centre():
    assert planning_position(np.array([1.0, 2.0, 0.0]), 0.05, (100, 100)) == ((40.0, 20.0), (40, 20), False)
    position, cell, off_map = planning_position(np.array([-1.0, 7.0, 0.3]), 0.05, (100, 100))
    assert off_map and cell == (99, 0) and position == (99.5, 0.5)
