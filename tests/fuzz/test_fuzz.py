"""The fuzz harness (symnav.fuzz): its floors are what they claim, its checks catch a broken property, and a fast
slice of cases covering every floor, policy, pose mode and both noise settings passes."""

import numpy as np
import pytest
from scipy import ndimage

from symnav import fuzz
from symnav.fuzz import FLOORS, POSE_MODES, AwkwardGoals, FuzzCase, draw_case, draw_floor, draw_start, run_case
from symnav.policy import POLICIES
from symnav.policy.base import DecisionContext


def test_floors_are_what_they_claim():
    rng = np.random.default_rng(3)
    hall = draw_floor("hall", rng)
    assert min(hall.shape) * hall.res >= 29.9  # wider than half the mapper's 48 m map, both ways
    islands = draw_floor("islands", np.random.default_rng(1))
    assert ndimage.label(~islands.obstacle)[1] >= 2  # free floor the start cannot reach
    maze = draw_floor("maze", np.random.default_rng(2))
    widest = ndimage.distance_transform_edt(~maze.obstacle).max() * maze.res
    assert widest < 0.5  # corridors at most 0.9 m wide
    for kind in FLOORS:
        scene = draw_floor(kind, np.random.default_rng(7))
        assert scene.navigable.any()


def test_starts_next_to_walls_and_in_corners_are_navigable_and_close_to_walls():
    scene = draw_floor("speckle", np.random.default_rng(5))
    far = ndimage.distance_transform_edt(scene.navigable) * scene.res
    for kind in ("wall", "corner"):
        x, y, _ = draw_start(scene, kind, np.random.default_rng(0))
        assert scene.is_navigable(x, y) and far[scene.cell_of(x, y)] <= 0.1


def test_awkward_goals_cover_off_map_walls_unknown_and_unreachable_cells():
    maps = np.zeros((4, 241, 241), np.float32)
    maps[1, 100:140, 100:140] = 1.0
    maps[0, 100, 100:140] = 1.0
    ctx = DecisionContext(maps=maps, pose=np.array([6.0, 6.0, 0.0]), agent_cell=(120, 120))
    policy = AwkwardGoals(unreachable=((5, 5),))
    policy.reset(np.random.default_rng(0))
    goals = [policy.decide(ctx) for _ in range(200)]
    off = [g for g in goals if not (0 <= g[0] < 241 and 0 <= g[1] < 241)]
    on = [g for g in goals if g not in off]
    assert off and (5, 5) in goals
    assert any(maps[0][g] for g in on) and any(not maps[1][g] for g in on if g != (5, 5))


def test_a_broken_property_or_an_exception_is_a_failure_with_its_traceback(monkeypatch):
    case = FuzzCase(seed=1, floor="speckle", start="uniform", policy="random", noise=False, pose_mode="oracle",
                    map_size=241, steps=20)
    assert run_case(case).ok
    monkeypatch.setattr(fuzz.Explorer, "area_seen_m2", lambda self: 10.0 - self.steps)
    result = run_case(case)
    assert not result.ok and "area seen fell" in result.failure and result.steps_done == 2
    monkeypatch.undo()
    monkeypatch.setattr(fuzz.Explorer, "step", lambda self, goal: 1 / 0)
    result = run_case(case)
    assert result.failure.startswith("ZeroDivisionError") and "Traceback" in result.traceback


def _slice() -> list[FuzzCase]:
    """Every floor, every policy (and the awkward goals), every pose mode, noise on and off, every start kind."""
    policies = [*sorted(POLICIES), fuzz.AWKWARD]
    n = max(len(FLOORS), len(policies))
    return [FuzzCase(seed=100 + k, floor=FLOORS[k % len(FLOORS)], start=fuzz.STARTS[k % 3],
                     policy=policies[k % len(policies)], noise=k % 2 == 0, pose_mode=POSE_MODES[k % 3],
                     map_size=fuzz.MAP_SIZES[k % len(fuzz.MAP_SIZES)], steps=40) for k in range(n)]  # fmt: skip


@pytest.mark.parametrize("case", _slice(), ids=lambda c: f"{c.floor}-{c.policy}-{c.pose_mode}")
def test_fast_slice(case):
    result = run_case(case)
    assert result.ok, f"{result.failure}\n{result.traceback}"
    assert result.refused or result.steps_done == case.steps


def test_cases_are_drawn_reproducibly_over_every_choice():
    cases = [draw_case(seed) for seed in range(300)]
    assert draw_case(7) == cases[7]
    assert {c.floor for c in cases} == set(FLOORS) and {c.pose_mode for c in cases} == set(POSE_MODES)
    assert {c.policy for c in cases} == {*POLICIES, fuzz.AWKWARD} and {c.noise for c in cases} == {True, False}
