"""The full-turn view of the sensor (symnav.sim.seen): the oracle's scores and a floor's seeable area."""

import numpy as np
import pytest

from symnav.sim import CameraConfig
from symnav.sim.seen import NO_MASK, full_turn_view, seeable_mask
from symnav.world.scene import Scene

RES = 0.05


def test_a_full_turn_sees_the_unseen_ring_between_the_near_floor_and_the_vision_range():
    solid = np.zeros((200, 200), bool)
    seen = np.zeros_like(solid)
    view = full_turn_view(solid, seen, RES, np.array([5.0]), np.array([5.0]), 1.26, 3.25, 720, NO_MASK)
    assert view[0] == pytest.approx(np.pi * (3.25**2 - 1.26**2), rel=0.03)
    seen[:] = True
    assert full_turn_view(solid, seen, RES, np.array([5.0]), np.array([5.0]), 1.26, 3.25, 720, NO_MASK)[0] == 0
    assert CameraConfig().nearest_floor_m == pytest.approx(1.25 / (63.5 / 64), rel=1e-9)


def test_the_seeable_area_is_the_reachable_rooms_and_their_walls_not_a_sealed_room():
    """A 6 x 4 m room with 1-cell walls, and beside it a sealed 2 x 2 m room no navigable place sees into."""
    solid = np.ones((100, 200), bool)
    solid[10:90, 10:130] = False  # the open room: 6 m x 4 m inside
    solid[30:70, 150:190] = False  # the sealed room
    scene = Scene(name="two rooms", source="test", obstacle=solid)
    seeable = seeable_mask(scene, 1.26, 3.25)
    room = np.zeros_like(solid)
    room[9:91, 9:131] = True  # the room and its walls
    assert not seeable[30:70, 150:190].any()
    assert not (seeable & ~room).any()
    # the lattice misses little: the room's floor and walls are all seen from some place
    assert seeable[room].mean() > 0.97
