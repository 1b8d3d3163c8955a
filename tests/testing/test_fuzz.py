"""The hypothesis fuzz harness (symnav.testing.fuzz): its floors and starts are what they claim, a broken property or an
exception is a finding, a campaign writes its shrunk failures, and a fast slice covering every floor, policy,
pose mode and both noise settings holds the properties of issue 19 (profile ``ci``: derandomized, reproducible)."""

import json

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from scipy import ndimage

from symnav.errors import SymnavError
from symnav.policy import POLICIES
from symnav.policy.base import DecisionContext
from symnav.testing import fuzz
from symnav.testing.fuzz import (
    AWKWARD,
    FLOORS,
    POLICY_CHOICES,
    POSE_MODES,
    RASTERS,
    AwkwardGoals,
    Floor,
    FuzzCase,
    PropertyBroken,
    Start,
    build_floor,
    cases,
    floors,
    place_start,
    run_case,
    starts,
)

CI = settings.get_profile("ci")


def _scene(floor: Floor):
    """The floor's scene; a floor with no room for the agent is refused in one sentence (and skipped here)."""
    try:
        return build_floor(floor)
    except SymnavError as err:
        assert "no navigable area" in str(err)
        assume(False)


CASE = FuzzCase(Floor("speckle", {"res": 0.05, "size_m": (6.0, 5.0), "inner": [(1, 0.5, 0.5, 1.0)],
                                  "speckle": (0.002, 0.002, 1)}),
                Start("uniform", 0.5, 0.0), "random", False, "oracle", 241, 20, 1)  # fmt: skip


@pytest.mark.parametrize("kind", FLOORS)
@settings(CI, max_examples=3)
@given(data=st.data())
def test_floors_are_what_they_claim(kind, data):
    floor = data.draw(floors((kind,)))
    scene = _scene(floor)
    assert scene.navigable.any()
    if kind == "hall":
        assert min(scene.shape) * scene.res >= 29.9  # wider than half the mapper's 48 m map, both ways
    if kind == "islands":
        assert ndimage.label(~scene.obstacle)[1] >= 2  # free floor the start cannot reach
    if kind == "maze":
        widest = ndimage.distance_transform_edt(~scene.obstacle).max() * scene.res  # bends included
        assert widest <= floor.params["corridor_m"] + scene.res <= 1.0  # corridors of 0.45-0.9 m


@settings(CI, max_examples=10)
@given(floor=floors(RASTERS), start=starts())
def test_starts_are_navigable_and_wall_and_corner_starts_are_next_to_a_wall(floor, start):
    scene = _scene(floor)
    x, y, theta = place_start(scene, start)
    assert scene.is_navigable(x, y) and theta == start.heading
    if start.kind != "uniform":  # a solid cell in the 5 x 5 cells around
        assert ndimage.distance_transform_edt(scene.navigable)[scene.cell_of(x, y)] <= 2 * 2**0.5 + 1e-9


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


def test_a_broken_property_or_an_exception_is_a_finding(monkeypatch):
    assert run_case(CASE).steps_done == 20
    monkeypatch.setattr(fuzz.Explorer, "area_seen_m2", lambda self: 10.0 - self.steps)
    with pytest.raises(PropertyBroken, match="area seen fell"):
        run_case(CASE)
    monkeypatch.undo()
    monkeypatch.setattr(fuzz.Explorer, "step", lambda self, goal: 1 / 0)
    with pytest.raises(ZeroDivisionError):
        run_case(CASE)


def test_a_case_round_trips_through_json():
    again = FuzzCase.from_json(json.loads(json.dumps(CASE.to_json())))
    assert again.to_json() == json.loads(json.dumps(CASE.to_json()))
    assert (build_floor(again.floor).obstacle == build_floor(CASE.floor).obstacle).all()


def test_the_campaign_writes_each_failure_shrunk(monkeypatch, tmp_path):
    def run(case):  # an injected bug: an episode from a corner crashes after its second step
        if case.start.kind == "corner" and case.steps > 2:
            raise ValueError("corner")
        return fuzz.Outcome(case.steps)

    monkeypatch.setattr(fuzz, "run_case", run)
    summary = fuzz.campaign(20, 0, tmp_path, max_steps=50, batch=20)
    assert summary["failed"] == 1 and summary["failures"][0]["failure"] == "ValueError: corner"
    shrunk = FuzzCase.from_json(json.loads((tmp_path / "failures" / "0" / "case.json").read_text()))
    assert shrunk.start == Start("corner", 0.0, 0.0) and shrunk.steps == 3 and shrunk.policy == "random"
    assert shrunk.floor.kind == FLOORS[0] and not shrunk.noise and shrunk.pose_mode == "oracle"
    assert (tmp_path / "failures" / "0" / "floor" / "floor.yaml").exists()
    assert "Failing test case" in (tmp_path / "failures" / "0" / "error.txt").read_text()


def test_every_policy_is_fuzzed():
    assert sorted(POLICY_CHOICES) == sorted({*POLICIES, AWKWARD})


@pytest.mark.parametrize("k", range(len(POLICY_CHOICES)), ids=lambda k: POLICY_CHOICES[k])
@settings(CI, max_examples=3)
@given(data=st.data())
def test_fast_slice(k, data):
    """Every policy, floor and pose mode, noise on and off, through the whole stack for up to 40 steps."""
    case = data.draw(cases(40, (FLOORS[k % len(FLOORS)],), (POLICY_CHOICES[k],), (POSE_MODES[k % 3],), (k % 2 == 0,)))
    outcome = run_case(case)
    assert outcome.refused or outcome.steps_done == case.steps
