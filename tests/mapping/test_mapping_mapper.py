"""The Mapper on the real simulator: map accuracy with the true pose, exact dead reckoning, map channels."""

from dataclasses import replace

import numpy as np
import pytest
from mapping_helpers import CLEAN, room_scene, run_mapper, start_of, to_map_frame
from scipy import ndimage

from symnav.errors import SymnavError
from symnav.mapping import Mapper, MapperConfig
from symnav.mapping.bench import bench_mapper, drive
from symnav.sim import Simulator


def move_cells(cells: np.ndarray, start_from: np.ndarray, start_to: np.ndarray, res: float) -> np.ndarray:
    """The cells (K, 2) of one grid frame holding the centres of ``cells`` of another; the frames are related by
    one start pose known in both (``start_from`` in the first, ``start_to`` in the second)."""
    centres = np.stack([(cells[:, 1] + 0.5) * res, (cells[:, 0] + 0.5) * res, np.zeros(len(cells))], axis=1)
    moved = np.array([to_map_frame(c, start_from, start_to)[:2] for c in centres])
    return np.floor(moved[:, ::-1] / res).astype(int)


@pytest.mark.parametrize("seed", [0, 1])
def test_oracle_map_matches_the_scene(seed):
    """>= 95% of mapped obstacle cells lie within one cell of a true obstacle; >= 90% of the true obstacle cells
    the camera saw are mapped (within one cell)."""
    sim, mapper, start = run_mapper(seed, 300, "oracle")
    res, map_start, scene = mapper.cfg.res, mapper.cfg.start_pose(), sim.scene
    one_cell = np.ones((3, 3), bool)
    mapped = np.argwhere(mapper.maps[0] > 0)
    in_scene = move_cells(mapped, map_start, start, res)
    precision = ndimage.binary_dilation(scene.obstacle, one_cell)[in_scene[:, 0], in_scene[:, 1]].mean()
    seen = move_cells(np.argwhere(sim.seen & scene.obstacle), start, map_start, res)
    recall = ndimage.binary_dilation(mapper.maps[0] > 0, one_cell)[seen[:, 0], seen[:, 1]].mean()
    print(f"seed {seed}: {len(mapped)} mapped obstacle cells, precision {precision:.3f}, recall {recall:.3f}")
    assert len(mapped) > 300
    assert precision >= 0.95
    assert recall >= 0.90


@pytest.mark.parametrize("mode", ["odometry", "oracle"])
def test_dead_reckoning_is_exact_without_noise(mode):
    scene = room_scene(2)
    sim = Simulator(scene, CLEAN, 2)
    mapper = Mapper(MapperConfig(pose_mode=mode), CLEAN.camera)
    start = start_of(scene, 2)
    for k, (depth, odometry, true_delta) in enumerate(drive(sim, start, 200, 2)):
        if k == 0:
            mapper.reset(depth)
            np.testing.assert_array_equal(mapper.pose, mapper.cfg.start_pose())
            assert mapper.agent_cell == (480, 480)
        else:
            mapper.update(depth, odometry, true_delta)
        truth = to_map_frame(sim.pose, start, mapper.cfg.start_pose())
        np.testing.assert_allclose(mapper.pose, truth, atol=1e-9)


def test_map_channels():
    sim, mapper, start = run_mapper(3, 150, "odometry")
    maps = mapper.maps
    assert maps.shape == (4, 961, 961) and maps.dtype == np.float32
    assert set(np.unique(maps)) <= {0.0, 1.0}
    assert not (maps[0] > maps[1]).any()  # obstacles are explored cells
    i, j = mapper.agent_cell
    assert (i, j) == (int(mapper.pose[1] // 0.05), int(mapper.pose[0] // 0.05))
    location = np.zeros_like(maps[2])
    location[i - 1 : i + 2, j - 1 : j + 2] = 1
    np.testing.assert_array_equal(maps[2], location)
    visited = maps[3] > 0
    assert visited[i, j] and visited[480, 480]
    labels, count = ndimage.label(visited, np.ones((3, 3), bool))
    assert count == 1  # the path is one 8-connected line


def test_reset_starts_a_fresh_map():
    sim, mapper, start = run_mapper(4, 60, "odometry")
    obs = sim.reset(start)
    mapper.reset(obs.depth)
    assert mapper.maps[3].sum() == 1 and mapper.maps[2].sum() == 9
    np.testing.assert_array_equal(mapper.pose, mapper.cfg.start_pose())


def test_points_outside_a_small_map_are_dropped():
    _, mapper, _ = run_mapper(5, 80, "oracle", map_size=41)
    assert mapper.maps.shape == (4, 41, 41)
    assert mapper.maps[1].sum() > 0
    assert all(0 <= c < 41 for c in mapper.agent_cell)


def test_config_errors_are_clear():
    with pytest.raises(SymnavError, match="pose_mode 'slam' is unknown"):
        Mapper(MapperConfig(pose_mode="slam"), CLEAN.camera)
    with pytest.raises(SymnavError, match="obstacle_band_m"):
        MapperConfig(obstacle_band_m=(1.5, 0.2))
    mapper = Mapper(replace(MapperConfig(), pose_mode="oracle"), CLEAN.camera)
    depth = np.full((128, 128), 10.0, np.float32)
    mapper.reset(depth)
    with pytest.raises(SymnavError, match="needs the true body-frame motion"):
        mapper.update(depth, np.zeros(3), None)


def test_benchmark_reports_every_mode(capsys):
    timings = bench_mapper(20, room_scene(0))
    assert set(timings) == {"update_oracle", "update_odometry", "update_scanmatch", "policy_state"}
    assert "update_scanmatch" in capsys.readouterr().out
