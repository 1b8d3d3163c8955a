"""The global-policy interface and the non-learned policies fbe, frontier and random (symnav.policy)."""

import numpy as np
import pytest

from symnav.errors import SymnavError
from symnav.planning import NavStatus, PlannerConfig, Window, build_costmap, distance_field
from symnav.policy import GRID, POLICIES, DecisionContext, goal_cell, make_policy
from symnav.policy.classical import FBEPolicy, NearestFrontierPolicy, RandomGoalPolicy

RES = 0.05


def context(obstacle, explored, agent, theta=0.0, visited=None, local_size=240) -> DecisionContext:
    maps = np.zeros((4, *obstacle.shape), np.float32)
    maps[0], maps[1] = obstacle, explored
    if visited is not None:
        maps[3] = visited
    pose = np.array([(agent[1] + 0.5) * RES, (agent[0] + 0.5) * RES, theta])
    return DecisionContext(maps=maps, pose=pose, agent_cell=agent, local_size=local_size)


def walled_block(size: int, block: tuple[int, int, int, int], gaps: list[tuple[int, int, int]]):
    """An explored block [r0, r1) x [c0, c1) whose rim is wall except ``gaps`` (row, first col, length) in its
    top and bottom rims: each gap is one straight frontier curve."""
    r0, r1, c0, c1 = block
    obstacle, explored = np.zeros((size, size), bool), np.zeros((size, size), bool)
    explored[r0:r1, c0:c1] = True
    obstacle[r0:r1, c0:c1] = True
    obstacle[r0 + 1 : r1 - 1, c0 + 1 : c1 - 1] = False
    for row, col, length in gaps:
        obstacle[row, col : col + length] = False
    return obstacle, explored


def test_goal_cell_is_the_centre_pixel_of_the_grid_cell():
    assert goal_cell(0, (100, 200)) == (107, 207)
    assert goal_cell(16 * 3 + 5, (100, 200)) == (100 + 45 + 7, 200 + 75 + 7)
    assert goal_cell(255, (0, 0)) == (232, 232)
    assert goal_cell(255, (800, -300), map_size=961) == (960, 0)


def test_registry_names_policies_and_refuses_unknown_names_and_options():
    assert set(POLICIES) >= {"fbe", "frontier", "random"}
    assert isinstance(make_policy("fbe"), FBEPolicy)
    assert isinstance(make_policy("random", checkpoint=None), RandomGoalPolicy)  # None options are left out
    assert make_policy("fbe", candidates=1).candidates == 1
    with pytest.raises(SymnavError, match="choose one of: .*fbe.*frontier.*random"):
        make_policy("greedy")
    with pytest.raises(SymnavError, match="no option colour.*candidates"):
        make_policy("fbe", colour="red")


def test_context_views():
    obstacle, explored = walled_block(300, (100, 200, 100, 200), [(100, 120, 30)])
    ctx = context(obstacle, explored, (150, 150))
    assert ctx.obstacle.dtype == bool and ctx.explored.sum() == 100 * 100
    assert ctx.window_origin == (150 - 119, 150 - 119)
    assert ctx.state.shape == (8, 240, 240)
    assert ctx.global_frontier.sum() == 30 and ctx.frontier.sum() == 30
    edge = context(obstacle, explored, (5, 5))  # the window reaches past the map: False there
    assert edge.frontier.shape == (240, 240) and not edge.frontier[:100].any()


def test_random_goals_are_uniform_over_the_goal_grid():
    obstacle = np.zeros((961, 961), bool)
    ctx = context(obstacle, obstacle, (480, 480))
    policy = make_policy("random")
    policy.reset(np.random.default_rng(0))
    i0, j0 = ctx.window_origin
    draws = 40 * GRID * GRID
    counts = np.zeros((GRID, GRID))
    for _ in range(draws):
        i, j = policy.decide(ctx)
        assert (i - i0 - 7) % 15 == 0 and (j - j0 - 7) % 15 == 0
        counts[(i - i0 - 7) // 15, (j - j0 - 7) // 15] += 1
    expected = draws / GRID**2
    chi2 = ((counts - expected) ** 2 / expected).sum()
    assert 180 < chi2 < 340  # 255 degrees of freedom: mean 255, sd 22.6
    assert policy.retarget(ctx, NavStatus(goal_reached=True)) is None


def test_random_goals_stay_on_the_map_near_its_edge():
    obstacle = np.zeros((300, 300), bool)
    ctx = context(obstacle, obstacle, (3, 296))
    policy = make_policy("random")
    policy.reset(np.random.default_rng(1))
    cells = np.array([policy.decide(ctx) for _ in range(500)])
    assert cells.min() >= 0 and cells.max() <= 299


def test_fbe_draws_a_cell_of_one_of_the_three_longest_frontiers():
    gaps = [(100, 110, 40), (100, 160, 25), (199, 110, 15), (199, 150, 8)]
    obstacle, explored = walled_block(300, (100, 200, 100, 200), gaps)
    ctx = context(obstacle, explored, (150, 150))
    policy = make_policy("fbe")
    policy.reset(np.random.default_rng(0))
    picks = [policy.decide(ctx) for _ in range(600)]
    segment = {(row, col): k for k, (row, c0, n) in enumerate(gaps) for col in range(c0, c0 + n)}
    counts = np.bincount([segment[p] for p in picks], minlength=4)
    assert counts[3] == 0 and all(150 < c < 250 for c in counts[:3])
    longest = [p[1] for p in picks if segment[p] == 0]
    assert min(longest) >= 110 and max(longest) < 150 and abs(np.mean(longest) - 129.5) < 2.0


def test_fbe_retargets_when_the_goal_is_reached_occupied_or_fails_twice():
    obstacle, explored = walled_block(300, (100, 200, 100, 200), [(100, 110, 40)])
    ctx = context(obstacle, explored, (150, 150))
    policy = make_policy("fbe")
    policy.reset(np.random.default_rng(0))
    assert policy.retarget(ctx, NavStatus()) is None
    assert policy.retarget(ctx, NavStatus(plan_failures=1)) is None
    for status in (NavStatus(goal_reached=True), NavStatus(goal_blocked=True), NavStatus(plan_failures=2)):
        assert policy.retarget(ctx, status)[0] == 100
    no_frontier = context(np.zeros((300, 300), bool), np.ones((300, 300), bool), (150, 150))
    i, j = policy.decide(no_frontier)  # no frontier: a random goal-grid cell
    assert 0 <= i < 300 and 0 <= j < 300


def brute_force_nearest(ctx: DecisionContext, frontier: np.ndarray) -> float:
    """The least planner cost from the agent to a cell of ``frontier``, on the whole map."""
    position = (ctx.pose[1] / RES, ctx.pose[0] / RES)
    costmap = build_costmap(ctx.maps[0], Window.whole(frontier.shape), PlannerConfig(), clear_around=position)
    cost = distance_field(costmap, ctx.agent_cell).cost
    return float(cost[frontier].min())


def test_frontier_takes_the_geodesically_nearest_frontier():
    # The agent's room has a door on the right; the nearest frontier by air is behind the left wall.
    obstacle, explored = walled_block(240, (40, 200, 40, 200), [(40, 60, 20), (199, 170, 20)])
    obstacle[40:200, 100] = True
    obstacle[180:190, 100] = False  # the way to the left half
    ctx = context(obstacle, explored, (100, 110))
    policy = NearestFrontierPolicy(turn_weight=0.0)
    policy.reset(np.random.default_rng(0))
    goal = policy.decide(ctx)
    assert goal[0] == 199 and 170 <= goal[1] < 190
    frontier = ctx.global_frontier
    chosen_cost = brute_force_nearest(ctx, np.eye(1, frontier.size, goal[0] * 240 + goal[1], bool).reshape(240, 240))
    assert chosen_cost == pytest.approx(brute_force_nearest(ctx, frontier), abs=1e-9)


def test_frontier_search_windows_agree_with_the_whole_map_on_random_worlds():
    for seed in range(6):
        rng = np.random.default_rng(seed)
        explored = np.zeros((300, 300), bool)
        for _ in range(6):
            r, c = rng.integers(40, 220, size=2)
            explored[r : r + rng.integers(30, 80), c : c + rng.integers(30, 80)] = True
        obstacle = (rng.random((300, 300)) < 0.02) & explored
        for _ in range(4):
            r, c = rng.integers(40, 250, size=2)
            obstacle[r : r + 2, c : c + rng.integers(20, 60)] = True
        free = np.argwhere(explored & ~obstacle)
        agent = tuple(int(v) for v in free[rng.integers(len(free))])
        obstacle[agent] = False
        ctx = context(obstacle, explored, agent)
        policy = NearestFrontierPolicy(turn_weight=0.0, min_frontier_cells=1, min_unknown_cells=1)
        policy.reset(rng)
        goal = policy.decide(ctx)
        if policy._fallback:
            continue
        one = np.zeros((300, 300), bool)
        one[goal] = True
        assert brute_force_nearest(ctx, one) == pytest.approx(brute_force_nearest(ctx, ctx.global_frontier))


def facing_the_upper_gap():
    """A room with gaps in its top and bottom walls, the agent facing the top one; the frontier explorer's goal."""
    obstacle, explored = walled_block(240, (40, 200, 40, 200), [(40, 60, 20), (199, 150, 30)])
    ctx = context(obstacle, explored, (150, 160), theta=np.pi / 2)
    policy = make_policy("frontier")
    policy.reset(np.random.default_rng(0))
    return obstacle, explored, ctx, policy, policy.decide(ctx)


def test_frontier_keeps_its_goal_until_it_is_seen_and_bars_a_reached_one():
    obstacle, explored, ctx, policy, goal = facing_the_upper_gap()
    assert goal[0] == 199 and policy.decide(ctx) == goal
    assert policy.retarget(ctx, NavStatus()) is None
    seen = explored.copy()
    seen[200, goal[1]] = True  # the unknown cell beyond the goal is seen: no longer a frontier
    moved = context(obstacle, seen, (150, 160), theta=np.pi / 2)
    assert policy.retarget(moved, NavStatus()) not in (None, goal)
    reached = policy.retarget(moved, NavStatus(goal_reached=True))  # reached but still a frontier: barred
    again = policy.retarget(moved, NavStatus(goal_reached=True))
    assert again != reached and np.hypot(*np.subtract(again, reached)) > 0.5 / RES


def test_frontier_prefers_what_lies_ahead_and_away_from_its_path():
    obstacle, explored = walled_block(240, (40, 200, 40, 200), [(40, 110, 20), (199, 110, 20)])
    policy = make_policy("frontier")
    policy.reset(np.random.default_rng(0))
    facing_up = context(obstacle, explored, (120, 120), theta=np.pi / 2)  # rows grow with y: "up" is +row
    assert policy.decide(facing_up)[0] == 199
    policy.reset(np.random.default_rng(0))
    assert policy.decide(context(obstacle, explored, (120, 120), theta=-np.pi / 2))[0] == 40
    visited = np.zeros_like(explored)
    visited[170:185, 120] = True  # it came up from near the upper gap
    policy.reset(np.random.default_rng(0))
    assert policy.decide(context(obstacle, explored, (120, 120), theta=np.pi / 2, visited=visited))[0] == 40


def test_frontier_falls_back_to_the_farthest_known_cell():
    obstacle, explored = walled_block(200, (20, 180, 20, 180), [])
    ctx = context(obstacle, explored, (30, 30))
    policy = make_policy("frontier")
    policy.reset(np.random.default_rng(0))
    goal = policy.decide(ctx)
    assert goal[0] > 160 and goal[1] > 160  # the far corner of the room
    assert policy.retarget(ctx, NavStatus()) is None
    assert policy.retarget(ctx, NavStatus(goal_reached=True)) is not None


def test_frontier_plans_from_the_nearest_map_cell_when_the_pose_is_off_the_map():
    # The pose 1 m off the map's left edge: the clamped agent cell is a wall cell, which must still be the
    # passable source of the explorer's distance field (issue 19).
    obstacle, explored = np.zeros((100, 100), bool), np.zeros((100, 100), bool)
    obstacle[:, 0:3] = True
    explored[30:70, 0:40] = True
    ctx = context(obstacle, explored, (50, 0))
    ctx = DecisionContext(maps=ctx.maps, pose=np.array([-1.0, 50.5 * RES, 0.0]), agent_cell=(50, 0), local_size=240)
    policy = NearestFrontierPolicy()
    policy.reset(np.random.default_rng(0))
    goal = policy.decide(ctx)
    assert not policy._fallback and goal[1] >= 39  # a frontier cell on the explored patch's edge


def test_frontier_drops_a_goal_whose_route_grew_far_beyond_its_choice():
    _, _, ctx, policy, goal = facing_the_upper_gap()
    chosen = policy._chosen_m
    assert goal[0] == 199 and chosen == pytest.approx(49 * RES, rel=0.05)  # 49 cells straight up
    assert policy.retarget(ctx, NavStatus(distance_m=2.9 * max(chosen, 3.0))) is None  # a detour: kept
    other = policy.retarget(ctx, NavStatus(distance_m=3.1 * max(chosen, 3.0)))  # the way has closed: barred
    assert other is not None and np.hypot(*np.subtract(other, goal)) > 0.5 / RES  # outside the barred disk
    assert policy._barred[goal] and policy.decide(ctx) == other


def test_frontier_keeps_its_sweep_goal_without_a_frontier_and_never_redraws_a_barred_one(monkeypatch):
    obstacle, explored = walled_block(200, (20, 180, 20, 180), [])
    ctx = context(obstacle, explored, (30, 30))
    policy = make_policy("frontier")
    policy.reset(np.random.default_rng(0))
    sweep = policy.decide(ctx)
    assert policy._fallback
    choices = []
    choose = policy._choose
    monkeypatch.setattr(policy, "_choose", lambda c: choices.append(1) or choose(c))
    assert policy.decide(ctx) == sweep and choices == []  # no frontier appeared: kept, nothing re-solved
    other = policy.retarget(ctx, NavStatus(goal_unreachable=True))  # e.g. behind a collision mark
    assert other is not None and other != sweep and policy._barred[sweep]
    opened = explored.copy()
    opened[20, 100:130] = False  # part of the top wall is unexplored now: a frontier appears
    obstacle[20, 100:130] = False
    assert policy.decide(context(obstacle, opened, (30, 30))) != other and choices == [1, 1]


def test_goal_grid_follows_the_window_size_and_refuses_one_it_does_not_divide():
    assert goal_cell(255, (0, 0), local_size=480) == (30 * 15 + 15, 30 * 15 + 15)
    assert goal_cell(17, (0, 0), local_size=64) == (4 + 2, 4 + 2)
    obstacle, explored = walled_block(600, (200, 400, 200, 400), [(200, 220, 30)])
    ctx = context(obstacle, explored, (300, 300), local_size=480)
    assert ctx.goal_cell(255) == (ctx.window_origin[0] + 465, ctx.window_origin[1] + 465)
    with pytest.raises(SymnavError, match="local_size = 250 is not a multiple of the 16 x 16 goal grid"):
        context(obstacle, explored, (300, 300), local_size=250)


def test_learned_names_come_from_the_architecture_table_and_misspellings_get_a_hint():
    from symnav.policy import LEARNED
    from symnav.policy.architectures import ARCHITECTURES

    assert tuple(ARCHITECTURES) == LEARNED and all(POLICIES[name][1] == (name,) for name in LEARNED)
    with pytest.raises(SymnavError, match=r"unknown global policy 'frontir' \(did you mean 'frontier'\?\)"):
        make_policy("frontir")


def test_frontier_walled_in_chooses_again_at_the_next_decision_not_at_every_step():
    _, _, ctx, policy, goal = facing_the_upper_gap()
    unreachable = NavStatus(goal_unreachable=True)
    goals = [goal] + [policy.retarget(ctx, unreachable) for _ in range(3)]  # three goals in a row: each barred
    assert None not in goals and len(set(goals)) == 4
    assert policy.retarget(ctx, unreachable) is None  # the fourth: keep the navigator's fallback target ...
    assert policy._barred[goals[-1]] and policy.retarget(ctx, unreachable) is None
    fresh = policy.decide(ctx)  # ... until the next decision
    assert fresh not in goals and not policy._barred[fresh]
    assert policy.retarget(ctx, NavStatus()) is None and policy._unreachable_run == 0
