"""The navigator: goal statuses, re-planning rules, collision marks, windows, and reaching goals on known maps and
through the real stack (symnav.planning.navigator)."""

import math

import numpy as np
import pytest
from planning_helpers import RES, cell_centre, drive, rooms_scene, stack_to_goal

from symnav.errors import SymnavError
from symnav.planning import Navigator, PlannerConfig
from symnav.planning.collision import CollisionMarks
from symnav.sim.actions import Action

ZERO = np.zeros(3)


def pose_at(cell: tuple[int, int], theta: float = 0.0) -> np.ndarray:
    return np.array([*cell_centre(cell), theta])


def test_it_reaches_a_goal_in_unknown_space_and_then_looks_around():
    obstacle = np.zeros((120, 120), bool)  # nothing mapped yet: unknown space is free
    navigator = Navigator()
    pose, actions, statuses = drive(navigator, obstacle, pose_at((20, 20), 0.0), (90, 70), 200)
    assert statuses[-1].goal_reached and statuses[-1].target == (90, 70)
    assert math.hypot(*(pose[:2] - cell_centre((90, 70)))) <= 0.25
    assert actions.count(Action.FORWARD) <= math.ceil(math.hypot(70, 50) * RES / 0.25) + 1
    action, status = navigator.act(obstacle, pose, (90, 70), ZERO)
    assert status.goal_reached and action == Action.TURN_LEFT


def test_it_replans_only_when_it_must():
    obstacle = np.zeros((120, 120), bool)
    navigator = Navigator()
    _, _, statuses = drive(navigator, obstacle, pose_at((20, 60), 0.0), (100, 60), 8)
    assert [s.replanned for s in statuses] == [True] + [False] * 7
    navigator, pose, moved = Navigator(), pose_at((20, 60), math.pi / 2), np.array([0.25, 0.0, 0.0])
    assert navigator.act(obstacle, pose, (100, 60), ZERO)[0] == Action.FORWARD
    obstacle[5, 110] = True  # far from the path: the plan holds
    assert not navigator.act(obstacle, pose, (100, 60), moved)[1].replanned
    obstacle[70, 58:63] = True  # across the path: re-plan around it
    assert navigator.act(obstacle, pose, (100, 60), moved)[1].replanned
    assert navigator.act(obstacle, pose, (100, 61), moved)[1].replanned  # a new goal


def test_a_goal_on_an_obstacle_is_blocked_and_snapped_next_to_it():
    obstacle = np.zeros((80, 80), bool)
    obstacle[40:44, :] = True
    _, status = Navigator().act(obstacle, pose_at((20, 20)), (41, 50), ZERO)
    assert status.goal_blocked and not status.goal_unreachable and status.plan_failures == 0
    assert status.target == (39, 50)


def test_an_enclosed_goal_is_unreachable_and_the_nearest_reachable_cell_is_the_target():
    obstacle = np.zeros((100, 100), bool)
    obstacle[40:61, 40:61] = True
    obstacle[42:59, 42:59] = False  # a closed room
    navigator = Navigator()
    pose, _, statuses = drive(navigator, obstacle, pose_at((50, 10)), (50, 48), 200)
    first, last = statuses[0], statuses[-1]
    assert first.goal_unreachable and first.plan_failures == 1 and not first.goal_blocked
    assert first.target == (50, 39)  # the free cell nearest to the goal on the agent's side of the wall
    assert last.goal_reached and math.hypot(*(pose[:2] - cell_centre((50, 39)))) <= 0.25


def test_the_plan_window_grows_only_when_the_way_leaves_it():
    obstacle = np.zeros((400, 400), bool)
    navigator = Navigator()
    navigator.act(obstacle, pose_at((200, 150)), (200, 250), ZERO)
    margin = round(PlannerConfig().crop_margin_m / RES)
    assert navigator.plan_window.shape == (1 + 2 * margin, 101 + 2 * margin)
    obstacle[100:300, 200] = True  # a long wall: the way round it leaves the first window
    _, status = navigator.act(obstacle, pose_at((200, 150)), (200, 251), ZERO)
    assert not status.goal_unreachable
    assert navigator.plan_window.shape[0] > 200
    pose, _, statuses = drive(navigator, obstacle, pose_at((200, 150)), (200, 251), 400)
    assert statuses[-1].goal_reached


def test_an_agent_that_the_map_puts_on_an_obstacle_still_gets_out():
    obstacle = np.zeros((100, 100), bool)
    obstacle[48:52, :] = True  # a pose error has put the agent on a 0.2 m wall
    pose, _, statuses = drive(Navigator(), obstacle, pose_at((50, 30), 0.3), (20, 30), 100)
    assert not statuses[0].goal_unreachable and math.isfinite(statuses[0].distance_m)
    assert statuses[-1].goal_reached


def test_a_short_forward_step_marks_a_patch_ahead_that_widens_while_stuck():
    cfg = PlannerConfig()
    marks = CollisionMarks(cfg)
    marks.reset((100, 100))
    pose = pose_at((50, 50), 0.0)
    assert not marks.update(Action.TURN_LEFT, np.array([0.0, 0.0, 0.17]), pose)
    assert not marks.update(Action.FORWARD, np.array([0.2, 0.0, 0.0]), pose)
    assert not marks.grid.any()
    widths = []
    for _ in range(6):
        assert marks.update(Action.FORWARD, np.array([0.03, 0.0, 0.0]), pose)
        rows, cols = np.nonzero(marks.grid)
        widths.append(rows.max() - rows.min() + 1)
        assert cols.min() == 50 + round(cfg.agent_radius_m / RES) and cols.max() <= 50 + 6  # ahead, +x
    assert widths == sorted(widths) and widths[0] == 1 and widths[-1] == 9
    assert not marks.update(Action.FORWARD, np.array([0.25, 0.0, 0.0]), pose)
    assert marks.width_m == cfg.collision_width_m[0]


def test_navigator_infers_collisions_from_odometry_and_replans():
    obstacle = np.zeros((100, 100), bool)
    navigator = Navigator()
    pose = pose_at((50, 20), 0.0)
    action, _ = navigator.act(obstacle, pose, (50, 80), ZERO)
    assert action == Action.FORWARD
    action, status = navigator.act(obstacle, pose, (50, 80), np.array([0.01, 0.0, 0.0]))
    assert status.collided and status.replanned and navigator.collisions.grid[50, 24]
    assert action != Action.FORWARD  # the way ahead is now blocked


def test_goals_off_the_map_are_clamped_and_bad_inputs_are_refused():
    obstacle = np.zeros((60, 60), bool)
    navigator = Navigator()
    assert navigator.act(obstacle, pose_at((30, 30)), (-5, 200), ZERO)[1].target == (0, 59)
    with pytest.raises(SymnavError, match="obstacle"):
        navigator.act(np.zeros(60), pose_at((30, 30)), (10, 10), ZERO)
    with pytest.raises(SymnavError, match="pose"):
        navigator.act(obstacle, np.array([1.0, np.nan, 0.0]), (10, 10), ZERO)
    with pytest.raises(SymnavError, match="goal_cell"):
        navigator.act(obstacle, pose_at((30, 30)), "up", ZERO)
    with pytest.raises(SymnavError, match="last_odometry"):
        navigator.act(obstacle, pose_at((30, 30)), (10, 10), np.zeros(2))


def test_planner_config_is_checked():
    with pytest.raises(SymnavError, match="agent_radius_m"):
        PlannerConfig(agent_radius_m=0.0)
    with pytest.raises(SymnavError, match="agent_radius_m.*at least one map cell"):
        PlannerConfig(res=0.25, agent_radius_m=0.18)
    with pytest.raises(SymnavError, match="collision_width_m"):
        PlannerConfig(collision_width_m=(0.3, 0.1))


def test_it_reaches_almost_every_goal_on_known_maps():
    """Noise-free unicycle on 20 walled room grids with doors and furniture, the full map given, 3 goals each."""
    reached, total, collisions = 0, 0, 0
    for seed in range(20):
        scene = rooms_scene(seed)
        rng = np.random.default_rng(seed)
        cells = np.argwhere(scene.navigable)
        for _ in range(3):
            start, goal = (tuple(int(v) for v in cells[rng.integers(len(cells))]) for _ in range(2))
            navigator = Navigator()
            _, actions, statuses = drive(navigator, scene.obstacle, pose_at(start, rng.uniform(-np.pi, np.pi)), goal,
                                         1500)
            reached += statuses[-1].goal_reached
            collisions += sum(s.collided for s in statuses)
            total += 1
    assert reached >= 0.95 * total
    assert collisions <= 0.5 * total


@pytest.mark.slow
def test_it_reaches_almost_every_goal_through_the_real_stack():
    """Noise-free simulator and oracle-pose mapper on 20 procedural buildings: the map is learnt on the way."""
    from symnav.world.procedural import generate_scene

    results = [stack_to_goal(generate_scene("small", seed), seed, 800) for seed in range(20)]
    assert sum(reached and distance <= 0.3 for reached, distance, _ in results) >= 19


def test_benchmark_reports_its_figures(capsys):
    from symnav.planning.bench import bench_planner

    result = bench_planner(60)
    assert set(result) == {"act_ms", "replan_ms", "follow_ms", "replan_share"}
    assert 0 < result["replan_share"] < 1 and result["act_ms"] > 0
    assert "ms per step" in capsys.readouterr().out


def test_an_unreachable_goal_whose_nearest_reachable_cell_cannot_be_connected_gets_a_defined_fallback():
    # The issue-19 crash, built by hand: the pose lies 1 m off the map's left edge, so the agent's cell (clamped
    # onto the map) is a wall cell outside the cleared disk; the goal is inside a closed room. Before the fix the
    # agent's "region" was the lethal cells, the nearest reachable cell could not be connected either, and
    # target=None went into distance_field.
    obstacle = np.zeros((100, 100), bool)
    obstacle[:, 0:3] = True  # a wall along the map's left edge, under the clamped agent cell
    obstacle[40:61, 40:61] = True
    obstacle[42:59, 42:59] = False  # a closed room around the goal
    navigator = Navigator()
    pose = np.array([-1.0, 50 * RES, 0.0])
    action, status = navigator.act(obstacle, pose, (50, 48), ZERO)
    assert status.goal_unreachable and status.off_map and status.plan_failures == 1
    assert status.target == (50, 39)  # the reachable cell nearest the goal, on the agent's side of the room wall
    assert math.isfinite(status.distance_m) and action in (Action.TURN_LEFT, Action.TURN_RIGHT, Action.FORWARD)
    # back on the map the same goal still gets the same, connected fallback target
    _, status = navigator.act(obstacle, pose_at((50, 10)), (50, 48), ZERO)
    assert status.goal_unreachable and not status.off_map and status.target == (50, 39)
    assert math.isfinite(status.distance_m)
