"""The coverage ratio (symnav.eval.coverage): a floor's seeable area, kept once per floor and sensor, and the ratio
given to records written before it existed."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from symnav.eval import coverage
from symnav.eval.coverage import seeable_m2, with_coverage
from symnav.eval.evaluate import completed
from symnav.sim import SimConfig
from symnav.world import load_scene
from symnav.world.scene import Scene


@pytest.fixture(autouse=True)
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("SYMNAV_CACHE", str(tmp_path / "cache"))
    return tmp_path / "cache"


def room() -> Scene:
    """A 5 x 3 m room inside 1-cell walls, the rest of the grid solid, and a sealed 1 x 1 m closet beside it."""
    solid = np.ones((80, 140), bool)
    solid[10:70, 10:110] = False
    solid[30:50, 115:135] = False
    return Scene(name="hand-made room", source="test", obstacle=solid)


def test_the_seeable_area_of_a_room_is_its_floor_and_walls_and_is_computed_once(cache, monkeypatch):
    area = seeable_m2(room(), SimConfig())
    floor_and_walls = 62 * 102 * 0.05**2  # the room's floor and its ring of wall cells, not the closet
    assert floor_and_walls * 0.97 < area <= floor_and_walls
    files = list(cache.rglob("*.json"))
    assert len(files) == 1 and json.loads(files[0].read_text())["scene"] == "hand-made room"

    def never(*args, **kwargs):
        raise AssertionError("the seeable area was computed again")

    monkeypatch.setattr(coverage, "seeable_mask", never)
    assert seeable_m2(room(), SimConfig()) == area  # read from the cache
    with pytest.raises(AssertionError, match="computed again"):  # another sensor is another entry
        seeable_m2(room(), dataclasses.replace(SimConfig(), vision_range_m=2.0))
    walled = room()
    walled.obstacle[40, 60] = True
    with pytest.raises(AssertionError, match="computed again"):  # and so is another grid of the same name
        seeable_m2(walled, SimConfig())


def test_records_written_without_the_ratio_get_it_from_their_floor():
    scene = "procedural:small:4"
    seeable = seeable_m2(load_scene(scene), SimConfig())
    old = [{"scene": scene, "seed": s, "final_area_m2": a} for s, a in ((0, 30.0), (0, 40.0), (1, 50.0))]
    records = with_coverage(old, SimConfig())
    assert [r["final_coverage"] for r in records] == pytest.approx([30 / seeable, 40 / seeable, 50 / seeable],
                                                                   abs=1e-6)
    assert all(r["seeable_m2"] == pytest.approx(seeable, abs=1e-4) for r in records)
    result = completed({"config": {"seeds": 2, "agent": {}}, "episodes": old,
                        "summary": {"mean": 42.5, "std": 10.6, "failed": 0}})
    ratio = result["summary"]["coverage"]
    assert ratio["per_seed_mean"] == pytest.approx([35 / seeable, 50 / seeable], abs=1e-6)
    assert ratio["std"] == pytest.approx(np.std([35 / seeable, 50 / seeable], ddof=1), abs=1e-6)
    assert result["summary"]["mean"] == pytest.approx(42.5)
