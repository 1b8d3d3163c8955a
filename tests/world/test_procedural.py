"""Procedural layouts: deterministic, in their area band, one connected navigable region, usable doors."""

import numpy as np
import pytest

from symnav.errors import SymnavError
from symnav.world.floorplan import cells
from symnav.world.procedural import FAMILIES, LARGE, MIN_DOOR_M, SMALL, generate_layout, generate_scene
from symnav.world.scene import Scene, agent_fits


def _layouts(preset, n):
    return [(s, generate_layout(preset, s)) for s in range(n)]


@pytest.fixture(scope="module")
def small_layouts():
    return _layouts(SMALL, 30)


@pytest.fixture(scope="module")
def large_layouts():
    return _layouts(LARGE, 12)


@pytest.fixture(scope="module", params=["small", "large"])
def preset_layouts(request, small_layouts, large_layouts):
    return (SMALL, small_layouts) if request.param == "small" else (LARGE, large_layouts)


def test_same_seed_same_layout_other_seed_other_layout():
    a, b = generate_layout("small", 11), generate_layout("small", 11)
    assert np.array_equal(a.obstacle, b.obstacle) and a.rooms == b.rooms and a.doors == b.doors
    assert not np.array_equal(a.obstacle, generate_layout("small", 12).obstacle)
    assert not np.array_equal(generate_layout("large", 11).obstacle.shape, a.obstacle.shape)


def test_navigable_area_in_band_and_one_region(preset_layouts):
    preset, layouts = preset_layouts
    lo, hi = preset.navigable_m2
    for seed, layout in layouts:
        scene = Scene(f"s{seed}", "procedural", layout.obstacle)
        assert lo <= scene.navigable_area_m2 <= hi, (seed, scene.navigable_area_m2)
        assert np.array_equal(agent_fits(layout.obstacle), scene.navigable), f"seed {seed}: a pocket is cut off"


def test_areas_spread_over_the_band_and_every_family_appears(small_layouts):
    areas = [Scene("s", "p", layout.obstacle).navigable_area_m2 for _, layout in small_layouts]
    assert min(areas) < 60 and max(areas) > 110
    families = {layout.family for _, layout in _layouts(SMALL, 60)}
    assert families == set(FAMILIES)


def test_doors_are_wide_passable_and_every_room_is_reached(preset_layouts):
    _, layouts = preset_layouts
    for seed, layout in layouts:
        navigable = Scene("s", "p", layout.obstacle).navigable
        for door in layout.doors:
            assert max(door.h, door.w) >= cells(MIN_DOOR_M), (seed, door)
            assert min(door.h, door.w) in (2, 3), (seed, door)  # through a 0.10-0.15 m wall
            assert navigable[door.centre_cell], (seed, door)
        for room in layout.rooms:
            assert navigable[room.rect.slices].any(), (seed, room)


def test_furniture_stands_in_its_room_and_outside_is_solid(small_layouts, large_layouts):
    for seed, layout in small_layouts + large_layouts:
        for piece in layout.furniture:
            assert piece.rect.inside(layout.rooms[piece.room].rect), (seed, piece)
        border = np.concatenate([layout.obstacle[:4].ravel(), layout.obstacle[-4:].ravel(),
                                 layout.obstacle[:, :4].ravel(), layout.obstacle[:, -4:].ravel()])
        assert border.all(), seed


def test_layouts_have_rooms_and_furniture_of_real_size(small_layouts, large_layouts):
    names = {f.name for _, layout in small_layouts + large_layouts for f in layout.furniture}
    assert {"bed", "desk", "sofa", "counter", "desk cluster", "wardrobe"} <= names
    beds = [f.rect for _, layout in large_layouts for f in layout.furniture if f.name == "bed"]
    assert beds and all(cells(0.9) <= min(b.h, b.w) and cells(2.0) <= max(b.h, b.w) <= cells(2.1) for b in beds)
    rooms_per_100m2 = [len(layout.rooms) / (Scene("s", "p", layout.obstacle).navigable_area_m2 / 100)
                       for _, layout in large_layouts]
    assert 2 <= np.median(rooms_per_100m2) <= 12


def test_generate_scene_names_and_errors():
    scene = generate_scene("large", 3)
    assert scene.name == "procedural:large:3" and scene.source == "procedural"
    with pytest.raises(SymnavError, match="preset 'huge'"):
        generate_scene("huge", 0)
