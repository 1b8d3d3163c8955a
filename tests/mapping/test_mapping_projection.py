"""Projection of analytic depth images (a wall square to the optical axis, an empty floor) into the map."""

import numpy as np
import pytest
from mapping_helpers import wall_depth

from symnav.errors import SymnavError
from symnav.mapping import Mapper, MapperConfig
from symnav.mapping.projection import DepthProjector, register
from symnav.sim.camera import CameraConfig

CAMERA = CameraConfig()
RES = 0.05


def mapped(depth: np.ndarray, theta: float = 0.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Obstacle and explored grids of one frame seen from the map centre with heading ``theta``."""
    size = 201
    obstacle = np.zeros((size, size), np.float32)
    explored = np.zeros((size, size), np.float32)
    pose = np.array([(size // 2 + 0.5) * RES, (size // 2 + 0.5) * RES, theta])
    projector = DepthProjector(CAMERA, 3.25, (0.2, 1.5))
    new = register(projector.project(depth), pose, RES, obstacle, explored)
    return obstacle, explored, new


def test_wall_lands_in_its_column():
    obstacle, explored, new = mapped(wall_depth(2.0))
    rows, cols = np.nonzero(obstacle)
    # agent at x = 100.5 cells; the wall face at x + 2.0 m = 140.5 cells lies inside column 140
    assert set(cols) == {140}
    # the view spans |left| <= 2.0 * 63.5 / 64 m = 39.7 cells about row 100.5
    assert rows.min() == 60 and rows.max() == 140
    assert len(rows) == 81
    assert sorted(map(tuple, new)) == sorted(zip(rows, cols, strict=True))
    assert explored[obstacle > 0].all()


def test_floor_points_are_explored_free_space():
    obstacle, explored, _ = mapped(wall_depth(3.0))
    free = (explored > 0) & (obstacle == 0)
    cols = np.nonzero(free)[1]
    # the floor is first visible 1.26 m ahead (the lowest row's ray, 125.7 cells); the last floor row before the
    # wall (face at 160.5 cells) reads z = 1.25 / (27.5 / 64) = 2.91 m, 158.7 cells
    assert cols.min() == 125 and cols.max() == 158
    assert not obstacle[:, :160].any()


def test_rotated_pose_turns_the_wall():
    obstacle, _, _ = mapped(wall_depth(2.0), theta=np.pi / 2)
    rows, cols = np.nonzero(obstacle)
    assert set(rows) == {140}
    assert cols.min() == 60 and cols.max() == 140


def test_points_beyond_vision_range_are_dropped():
    obstacle, explored, _ = mapped(wall_depth(3.5))
    assert not obstacle.any()
    i, j = np.nonzero(explored)
    centre = 100.5
    dist = np.hypot(i + 0.5 - centre, j + 0.5 - centre) * RES
    assert dist.max() <= 3.25 + RES
    assert dist.max() > 3.2


def test_rays_without_return_map_nothing():
    obstacle, explored, _ = mapped(np.full((128, 128), CAMERA.max_depth_m, np.float32))
    assert not obstacle.any() and not explored.any()


def test_obstacle_band_limits():
    """A wall at 0.5 m shows only its 0.75-1.75 m band: obstacle from the rows between 0.2 and 1.5 m."""
    projector = DepthProjector(CAMERA, 3.25, (0.2, 1.5))
    scan = projector.project(wall_depth(0.5))
    slopes = CAMERA.row_slopes()
    heights = CAMERA.height_m - slopes * 0.5
    expected_rows = ((heights >= 0.2) & (heights <= 1.5)).sum()
    assert scan.obstacle.sum() == expected_rows * CAMERA.width
    assert len(scan.points) == CAMERA.width * CAMERA.height


def test_wrong_depth_shape_is_a_clear_error():
    mapper = Mapper(MapperConfig(map_size=101, pose_mode="odometry"), CAMERA)
    with pytest.raises(SymnavError, match="depth image has shape"):
        mapper.reset(np.ones((64, 64), np.float32))


@pytest.mark.parametrize("seed", range(4))
def test_register_equals_binning_every_point_on_random_frames(seed):
    """The column cache (a point equal to its column's last one reuses its cell) changes nothing: same channels and
    the same newly set obstacle cells as binning each point on its own, off-map points included."""
    rng = np.random.default_rng(seed)
    depth = rng.uniform(0.3, 6.0, (CAMERA.height, CAMERA.width)).astype(np.float32)
    walls = rng.random(CAMERA.width) < 0.6  # columns whose lower rows read one wall depth, as a wall face does
    depth[40:, walls] = rng.uniform(0.3, 4.0, int(walls.sum())).astype(np.float32)
    depth[rng.random(depth.shape) < 0.05] = CAMERA.max_depth_m
    scan = DepthProjector(CAMERA, 3.25, (0.2, 1.5), match_range_m=5.0).project(depth)
    size = 81  # small enough that far points fall off the map
    pose = np.array([rng.uniform(1.0, 3.0), rng.uniform(1.0, 3.0), rng.uniform(-np.pi, np.pi)])
    obstacle, explored = np.zeros((size, size), np.float32), np.zeros((size, size), np.float32)
    obstacle[rng.random(obstacle.shape) < 0.05] = 1.0
    expected_obstacle, expected_explored = obstacle.copy(), explored.copy()
    new = register(scan, pose, RES, obstacle, explored)
    c, s = np.cos(pose[2]), np.sin(pose[2])
    fwd, left = scan.points[:, 0], scan.points[:, 1]
    j = np.floor((pose[0] + fwd * c - left * s) / RES).astype(np.int64)
    i = np.floor((pose[1] + fwd * s + left * c) / RES).astype(np.int64)
    keep = scan.in_range & (i >= 0) & (i < size) & (j >= 0) & (j < size)
    expected_explored[i[keep], j[keep]] = 1.0
    hits = keep & scan.obstacle
    fresh = {(a, b) for a, b in zip(i[hits].tolist(), j[hits].tolist(), strict=True) if expected_obstacle[a, b] == 0}
    expected_obstacle[i[hits], j[hits]] = 1.0
    np.testing.assert_array_equal(obstacle, expected_obstacle)
    np.testing.assert_array_equal(explored, expected_explored)
    assert len(new) == len(fresh) and set(map(tuple, new.tolist())) == fresh
