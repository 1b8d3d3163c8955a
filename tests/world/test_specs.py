"""Scene specs (load_scene, episodes) and the committed splits."""

import subprocess
import sys

import numpy as np
import pytest

from symnav.errors import SymnavError
from symnav.world import SPLITS, episodes, gibson, load_scene, read_split
from symnav.world.make_splits import (
    MP3D_EPISODES,
    MP3D_TRAIN_STARTS_PER_FLOOR,
    PROCEDURAL_SMALL,
    S3DIS_STARTS_PER_FLOOR,
)

REAL_DATA = gibson.floor_path("mp3d:house1_floor_0").exists()
needs_data = pytest.mark.skipif(not REAL_DATA, reason="real floors not fetched (run `symnav data fetch`)")


def test_load_scene_is_cached_and_named():
    scene = load_scene("procedural:small:5")
    assert load_scene("procedural:small:5") is scene and scene.name == "procedural:small:5"


@pytest.mark.parametrize(
    ("spec", "match"),
    [
        ("kitchen", "names nothing; use procedural:<small|large>:SEED, mp3d:<floor>"),
        ("procedural:tiny:3", "is not procedural:<small|large>:SEED"),
        ("procedural:small:-1", "whole-number SEED"),
        ("mp3d:", "names nothing"),
        ("mp3d/test", "is a split of many scenes"),
        ("rosmap:/nonexistent/map.yaml", "does not exist"),
    ],
)
def test_bad_specs_give_one_sentence(spec, match):
    with pytest.raises(SymnavError, match=match):
        load_scene(spec)
    if spec not in SPLITS:  # a split is a valid argument of episodes()
        with pytest.raises(SymnavError, match=match):
            episodes(spec)


def test_single_scene_spec_is_one_episode_with_a_start_stable_across_processes():
    (episode,) = episodes("procedural:large:9")
    assert episode.scene == "procedural:large:9" and load_scene("procedural:large:9").is_navigable(*episode.start[:2])
    code = "from symnav.world import episodes; print(repr(episodes('procedural:large:9')[0].start))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                         env={"PYTHONHASHSEED": "123"}).stdout
    assert out.strip() == repr(episode.start)


def test_rosmap_spec(tmp_path):
    from symnav.world.rosmap import save_rosmap

    wall = np.zeros((40, 40), bool)
    wall[0], wall[-1], wall[:, 0], wall[:, -1] = True, True, True, True
    spec = f"rosmap:{save_rosmap(tmp_path, ~wall, wall, 0.05, name='m')}"
    (episode,) = episodes(spec)
    assert load_scene(spec).is_navigable(*episode.start[:2]) and load_scene(spec).source == "rosmap"


# ------------------------------------------------------------------------------------------ committed splits


def test_every_split_is_committed_with_its_count():
    counts = {name: len(read_split(name)["episodes"]) for name in SPLITS}
    for split, n in PROCEDURAL_SMALL.items():
        assert counts[f"procedural-small/{split}"] == n
    assert counts["procedural-large/test"] == 50
    assert counts["mp3d/val"] == MP3D_EPISODES["val"] and counts["mp3d/test"] == MP3D_EPISODES["test"]
    usable = [f for f in gibson.list_floors() if f.excluded is None]
    mp3d_train_houses = set(read_split("mp3d/train")["houses"])
    train_floors = [f for f in usable if f.house in mp3d_train_houses]
    assert counts["mp3d/train"] == MP3D_TRAIN_STARTS_PER_FLOOR * len(train_floors)
    assert counts["s3dis/all"] == S3DIS_STARTS_PER_FLOOR * sum(f.dataset == "s3dis" for f in usable)
    for name in SPLITS:
        split = read_split(name)
        assert split["spec"] == name and isinstance(split["seed"], int)


def test_procedural_small_seeds_are_disjoint_across_splits():
    seeds = {s: {e.scene for e in episodes(f"procedural-small/{s}")} for s in PROCEDURAL_SMALL}
    assert len(seeds["train"]) == PROCEDURAL_SMALL["train"]  # one start per scene
    assert not (seeds["train"] & seeds["val"] or seeds["train"] & seeds["test"] or seeds["val"] & seeds["test"])


def test_mp3d_houses_are_disjoint_usable_and_cover_the_scenes():
    houses = {s: set(read_split(f"mp3d/{s}")["houses"]) for s in ("train", "val", "test")}
    assert (len(houses["val"]), len(houses["test"])) == (8, 13)
    assert not (houses["train"] & houses["val"] or houses["train"] & houses["test"] or houses["val"] & houses["test"])
    catalogue = gibson.catalogue()["floors"]
    for s, hs in houses.items():
        for e in episodes(f"mp3d/{s}"):
            assert gibson.house_of(e.scene) in hs and catalogue[e.scene]["excluded"] is None
    usable_houses = {gibson.house_of(k) for k, v in catalogue.items() if k.startswith("mp3d") and not v["excluded"]}
    assert houses["train"] | houses["val"] | houses["test"] == usable_houses


def _check_starts(eps):
    for e in eps:
        scene = load_scene(e.scene)
        assert scene.is_navigable(e.start[0], e.start[1]), e
        assert -np.pi <= e.start[2] <= np.pi


def test_procedural_starts_are_navigable():
    _check_starts(episodes("procedural-small/val") + episodes("procedural-small/test"))
    train = episodes("procedural-small/train")
    _check_starts([train[int(k)] for k in np.random.default_rng(0).choice(len(train), 30, replace=False)])
    _check_starts(episodes("procedural-large/test")[:15])


@needs_data
def test_real_starts_are_navigable():
    _check_starts(episodes("mp3d/val") + episodes("mp3d/test")[:20] + episodes("s3dis/all"))
    train = episodes("mp3d/train")
    _check_starts([train[int(k)] for k in np.random.default_rng(0).choice(len(train), 20, replace=False)])


def test_a_ros_maps_episode_does_not_depend_on_how_its_path_is_written(tmp_path, monkeypatch):
    import shutil
    from pathlib import Path

    from symnav.world import episodes

    root = Path(__file__).resolve().parents[2]
    shutil.copytree(root / "examples" / "flat", tmp_path / "flat")
    monkeypatch.chdir(tmp_path)
    forms = ["rosmap:flat/map.yaml", "rosmap:./flat/map.yaml", f"rosmap:{tmp_path}/flat/map.yaml",
             f"rosmap:{root}/examples/flat/map.yaml"]
    assert len({episodes(form)[0].start for form in forms}) == 1
