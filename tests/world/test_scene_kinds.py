"""The scene-kind registry: a kind defined here, outside the package, joins with one call, and its specs are
scenes and episodes like any other (explored by the command line's ``explore``)."""

import json

import numpy as np
import pytest

from symnav.cli import main
from symnav.errors import SymnavError
from symnav.world import SCENE_KINDS, SPLITS, Scene, SceneKind, episodes, load_scene, register_scene_kind


def ring_room(size_m: int) -> Scene:
    """A square room of ``size_m`` metres with one pillar in the middle, walls one cell thick."""
    n = int(size_m / 0.05)
    obstacle = np.zeros((n, n), dtype=bool)
    obstacle[[0, -1], :] = obstacle[:, [0, -1]] = True
    obstacle[n // 2 - 4 : n // 2 + 4, n // 2 - 4 : n // 2 + 4] = True
    return Scene(name=f"room:{size_m}", source="room", obstacle=obstacle, origin=(0.0, 0.0))


def room_size(rest: str) -> tuple:
    if not rest.isdigit() or not 3 <= int(rest) <= 20:
        raise SymnavError(f"scene spec 'room:{rest}' is not room:SIZE with SIZE 3 to 20 metres, e.g. room:6.")
    return (int(rest),)


@pytest.fixture(scope="module")
def room_kind():
    if "room" not in SCENE_KINDS:
        register_scene_kind("room", SceneKind("room:SIZE", room_size, ring_room))


def test_a_registered_kind_is_explored_like_any_scene(room_kind, tmp_path):
    scene = load_scene("room:6")
    assert scene.name == "room:6" and scene.navigable_area_m2 > 20
    (episode,) = episodes("room:6")
    assert scene.is_navigable(*episode.start[:2])
    assert main(["explore", "--scene", "room:6", "--policy", "frontier", "--steps", "120",
                 "--out", str(tmp_path / "run")]) == 0
    metrics = json.loads((tmp_path / "run" / "metrics.json").read_text())
    assert metrics["scene"] == "room:6" and metrics["area_seen_m2"][-1][1] > 5


def test_a_kind_seeds_its_episode_start_from_its_start_key(room_kind):
    if "lobby" not in SCENE_KINDS:  # the room again, its start drawn from the scene, not from how SIZE is written
        register_scene_kind("lobby", SceneKind("lobby:SIZE", room_size, ring_room,
                                              start_key=lambda spec, scene: f"lobby:{scene.shape}"))
    assert episodes("lobby:6")[0].start == episodes("lobby:06")[0].start
    assert episodes("room:6")[0].start != episodes("room:06")[0].start  # by default the spec itself seeds it


def test_its_bad_specs_and_a_taken_name_are_one_sentence(room_kind):
    with pytest.raises(SymnavError, match="is not room:SIZE"):
        load_scene("room:big")
    with pytest.raises(SymnavError, match="room:SIZE"):  # the forms of every kind, the new one too
        load_scene("kitchen")
    with pytest.raises(SymnavError, match="taken"):
        register_scene_kind("mp3d", SceneKind("mp3d:<floor>", room_size, ring_room))
    with pytest.raises(SymnavError, match="declares splits"):
        register_scene_kind("hall", SceneKind("hall:SIZE", room_size, ring_room, splits=("hall/all",)))
    assert "room/all" not in SPLITS
