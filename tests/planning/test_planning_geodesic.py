"""Cost maps, distance fields and paths on hand-made maps (symnav.planning.costmap, symnav.planning.geodesic)."""

import math

import numpy as np
import pytest
from scipy import ndimage

from symnav.planning import PlannerConfig, Window, build_costmap, distance_field
from symnav.planning.costmap import FREE, INFLATED, LETHAL

CFG = PlannerConfig()
R = CFG.inflation_radius_cells  # 4.6 cells


def door_map(size: int = 200, door: tuple[int, int] = (90, 120)) -> np.ndarray:
    """A one-cell wall down column 100 with a doorway over rows ``door`` (half-open)."""
    obstacle = np.zeros((size, size), bool)
    obstacle[:, 100] = True
    obstacle[door[0] : door[1], 100] = False
    return obstacle


def test_inflation_is_the_disk_of_the_radius_plus_clearance():
    obstacle = np.zeros((21, 21), bool)
    obstacle[10, 10] = True
    costmap = build_costmap(obstacle, Window.whole(obstacle.shape), CFG)
    di, dj = np.mgrid[-10:11, -10:11]
    expected = np.where(di**2 + dj**2 <= R**2, INFLATED, FREE)
    expected[10, 10] = LETHAL
    np.testing.assert_array_equal(costmap.classes, expected)
    assert costmap.clearance[10, 14] == 4.0 and costmap.clearance[10, 10] == 0.0


def test_a_window_sees_obstacles_just_outside_it():
    obstacle = np.zeros((40, 40), bool)
    obstacle[20, 10] = True
    inside = build_costmap(obstacle, Window(0, 12, 40, 40), CFG)
    assert inside.class_of((20, 12)) == INFLATED and inside.class_of((20, 15)) == FREE


def test_cells_under_the_agent_are_never_lethal():
    obstacle = np.zeros((40, 40), bool)
    obstacle[14:27, 14:27] = True
    costmap = build_costmap(obstacle, Window.whole(obstacle.shape), CFG, clear_around=(20.5, 20.5))
    assert costmap.class_of((20, 20)) == INFLATED  # the agent stands there: passable, at a cost
    walled = build_costmap(obstacle, Window.whole(obstacle.shape), CFG)
    assert walled.class_of((20, 20)) == LETHAL


def test_open_space_field_is_the_euclidean_distance():
    obstacle = np.zeros((161, 161), bool)
    field = distance_field(build_costmap(obstacle, Window.whole(obstacle.shape), CFG), (80, 80))
    ii, jj = np.mgrid[:161, :161]
    euclid = np.hypot(ii - 80, jj - 80)
    far = euclid > 30
    error = (field.cost[far] - euclid[far]) / euclid[far]
    assert field.at((80, 80)) == 0.0
    assert error.min() > -0.001 and error.max() < 0.02


def test_field_through_a_doorway_matches_the_geodesic_around_the_inflated_jamb():
    obstacle = door_map()
    field = distance_field(build_costmap(obstacle, Window.whole(obstacle.shape), CFG), (150, 60))
    # Straight through the middle of the door: the Euclidean distance.
    assert field.at((60, 140)) == pytest.approx(math.hypot(90, 80), rel=0.015)
    # Around the lower jamb (cell (89, 100)): tangents to the disk of radius R (plus half a cell: the path keeps to
    # free cells) around it, and the arc between them.
    jamb, r = np.array([89.0, 100.0]), R + 0.5
    source, target = np.array([150.0, 60.0]), np.array([20.0, 150.0])
    ds, dt = np.linalg.norm(source - jamb), np.linalg.norm(target - jamb)
    u, v = (source - jamb) / ds, (target - jamb) / dt
    arc = math.acos(float(u @ v)) - math.acos(r / ds) - math.acos(r / dt)
    geodesic = math.sqrt(ds**2 - r**2) + math.sqrt(dt**2 - r**2) + r * arc
    assert field.at((20, 150)) == pytest.approx(geodesic, rel=0.015)


def test_walled_off_cells_are_unreachable_and_the_walled_in_source_reaches_nothing():
    obstacle = door_map(door=(0, 0))  # no door
    field = distance_field(build_costmap(obstacle, Window.whole(obstacle.shape), CFG), (100, 50))
    assert math.isinf(field.at((100, 150))) and math.isfinite(field.at((10, 10)))
    assert field.path_from((100, 150)).shape == (0, 2)
    boxed = np.zeros((20, 20), bool)
    boxed[5:10, 5:10] = True
    boxed[7, 7] = False
    lonely = distance_field(build_costmap(boxed, Window.whole(boxed.shape), CFG), (7, 7))
    assert np.isfinite(lonely.cost).sum() == 1
    with pytest.raises(ValueError, match="passable"):
        distance_field(build_costmap(boxed, Window.whole(boxed.shape), CFG), (5, 5))


def test_paths_keep_off_inflated_cells_and_are_close_to_the_field_length():
    obstacle = door_map()
    costmap = build_costmap(obstacle, Window.whole(obstacle.shape), CFG)
    field = distance_field(costmap, (150, 60))
    for start in [(60, 140), (20, 150), (190, 190), (5, 120)]:
        path = field.path_from(start)
        assert tuple(path[0]) == start and tuple(path[-1]) == (150, 60)
        assert (costmap.classes[path[:, 0], path[:, 1]] == FREE).all()
        steps = np.abs(np.diff(path, axis=0))
        assert steps.max() == 1  # 8-connected
        length = np.hypot(steps[:, 0], steps[:, 1]).sum()
        assert field.at(start) <= length * 1.005 and length <= 1.09 * field.at(start)


def test_a_limit_stops_the_march():
    obstacle = np.zeros((101, 101), bool)
    costmap = build_costmap(obstacle, Window.whole(obstacle.shape), CFG)
    full, limited = distance_field(costmap, (50, 50)), distance_field(costmap, (50, 50), limit=20.0)
    near = full.cost <= 18.0
    np.testing.assert_allclose(limited.cost[near], full.cost[near])
    assert np.isinf(limited.cost[full.cost > 22.0]).all()


def test_windows():
    window = Window.around([(5, 7), (20, 3)], 4, (22, 30))
    assert window == Window(1, 0, 22, 12)
    assert window.shape == (21, 12) and window.local((5, 7)) == (4, 7)
    assert window.contains((21, 11)) and not window.contains((21, 12))
    assert Window(3, 4, 10, 12).within(window) == (slice(2, 9), slice(4, 12))


@pytest.mark.parametrize("density", [0.0, 0.02, 0.3])
def test_clearance_is_the_euclidean_distance_transform_within_its_reach(density):
    rng = np.random.default_rng(3)
    obstacle = rng.random((60, 80)) < density
    obstacle[20:40, 30] = True  # a wall, so that thick and thin obstacles both occur
    costmap = build_costmap(obstacle, Window(5, 5, 55, 75), CFG, clear_around=(30.5, 50.5))
    padded = Window(5, 5, 55, 75).grown(math.ceil(R), obstacle.shape)
    rows = np.arange(padded.i0, padded.i1)[:, None] + 0.5 - 30.5
    cols = np.arange(padded.j0, padded.j1)[None, :] + 0.5 - 50.5
    lethal = obstacle[padded.slices] & (rows**2 + cols**2 >= (CFG.agent_radius_m / CFG.res) ** 2)
    exact = ndimage.distance_transform_edt(~lethal) if lethal.any() else np.full(lethal.shape, np.inf)
    exact = exact[Window(5, 5, 55, 75).within(padded)]
    near = exact <= R + 1.0
    np.testing.assert_array_equal(costmap.clearance[near], exact[near])
    assert np.isinf(costmap.clearance[~near]).all()
    expected = np.where(exact == 0, LETHAL, np.where(exact <= R, INFLATED, FREE))
    np.testing.assert_array_equal(costmap.classes, expected)


@pytest.mark.parametrize("seed", range(6))
def test_the_field_is_scikit_fmm_bit_for_bit(seed):
    """symnav.planning.marching reimplements skfmm.travel_time (order 2, lethal cells masked): same values."""
    skfmm, ma = pytest.importorskip("skfmm"), np.ma
    rng = np.random.default_rng(seed)
    obstacle = rng.random((int(rng.integers(30, 120)), int(rng.integers(30, 120)))) < [0.0, 0.005, 0.02][seed % 3]
    obstacle[rng.integers(obstacle.shape[0]), : obstacle.shape[1] // 2] = True
    costmap = build_costmap(obstacle, Window.whole(obstacle.shape), CFG)
    passable = np.argwhere(costmap.classes != LETHAL)
    source = tuple(int(v) for v in passable[rng.integers(len(passable))])
    for limit in (math.inf, float(rng.uniform(10.0, 200.0))):
        phi = np.ones(obstacle.shape)
        phi[source] = 0.0
        speed = np.where(costmap.classes == INFLATED, 1.0 / CFG.inflation_cost, 1.0)
        narrow = limit if math.isfinite(limit) else 0.0
        expected = skfmm.travel_time(ma.MaskedArray(phi, costmap.classes == LETHAL), speed, order=2, narrow=narrow)
        expected = ma.filled(expected.astype(np.float64), np.inf)
        np.testing.assert_array_equal(distance_field(costmap, source, limit).cost, expected)
