import math

import numpy as np
import pytest
from sim_helpers import RES, brute_force_view, clutter, walled

from symnav.errors import SymnavError
from symnav.sim.camera import CameraConfig, DepthCamera
from symnav.sim.seen import mark_seen

CAM = CameraConfig()


def wall_scene(wall_col: int = 60) -> np.ndarray:
    """A 6 m x 8 m room with a full-height wall across it at column ``wall_col`` (face at x = wall_col * res)."""
    obstacle = walled(120, 160)
    obstacle[:, wall_col] = True
    return obstacle


def test_wall_at_known_distance_floor_and_sky():
    obstacle = wall_scene(60)  # face at x = 3.0 m
    depth = DepthCamera(CAM).render(obstacle, RES, np.array([1.0, 3.0, 0.0]))
    assert depth.dtype == np.float32 and depth.shape == (128, 128)
    slopes = (np.arange(128) + 0.5 - 64) / 64.0  # f = 64 px for HFOV 90
    # rows 0-23 look over the wall top (1.25 + 2 * slope > 2.5 needs slope < -0.625), rows 104-127 see floor
    # before it (1.25 / slope <= 2 needs slope >= 0.625), the rows between see the wall 2.0 m ahead
    expected = np.full(128, 2.0)
    expected[:24] = CAM.max_depth_m
    expected[104:] = 1.25 / slopes[104:]
    np.testing.assert_allclose(depth, np.repeat(expected[:, None], 128, axis=1), rtol=0, atol=1e-6)


def test_image_right_is_the_agents_right():
    obstacle = walled(120, 160)
    obstacle[44:54, 50:52] = True  # x 2.5-2.6 m, y 2.2-2.7 m: ahead and to the right of (2, 3) facing +x
    depth = DepthCamera(CAM).render(obstacle, RES, np.array([2.0, 3.0, 0.0]))
    np.testing.assert_allclose(depth[64, 120], 0.5, atol=1e-6)
    assert depth[64, 127 - 120] > 2.5  # the mirror column on the left sees the far side wall


def test_moving_toward_the_wall_shortens_its_depth_by_the_move():
    camera = DepthCamera(CAM)
    obstacle = wall_scene(60)
    far = camera.render(obstacle, RES, np.array([1.0, 3.0, 0.0]))
    near = camera.render(obstacle, RES, np.array([1.25, 3.0, 0.0]))
    wall_rows = slice(30, 90)
    np.testing.assert_allclose(near[wall_rows], far[wall_rows] - 0.25, atol=1e-6)


def test_rotating_the_world_by_90_degrees_gives_the_same_image():
    rng = np.random.default_rng(0)
    obstacle = clutter(walled(100, 140), rng, 40)
    h = obstacle.shape[0]
    rotated = obstacle[::-1, :].T  # (x, y) -> (h res - y, x): a quarter turn counter-clockwise
    camera = DepthCamera(CAM)
    for _ in range(10):
        x, y, th = rng.uniform(0.5, 4.5), rng.uniform(0.5, 4.5), rng.uniform(-np.pi, np.pi)
        a = camera.render(obstacle, RES, np.array([x, y, th]))
        b = camera.render(rotated, RES, np.array([h * RES - y, x, th + np.pi / 2]))
        np.testing.assert_allclose(a, b, atol=1e-5)


def test_mirroring_the_world_mirrors_the_image_left_right():
    rng = np.random.default_rng(1)
    obstacle = clutter(walled(100, 140), rng, 40)
    h = obstacle.shape[0]
    camera = DepthCamera(CAM)
    for _ in range(10):
        x, y, th = rng.uniform(0.5, 6.5), rng.uniform(0.5, 4.5), rng.uniform(-np.pi, np.pi)
        a = camera.render(obstacle, RES, np.array([x, y, th]))
        b = camera.render(obstacle[::-1], RES, np.array([x, h * RES - y, -th]))
        np.testing.assert_allclose(a, b[:, ::-1], atol=1e-5)


def test_translating_the_world_gives_the_same_image():
    rng = np.random.default_rng(2)
    obstacle = clutter(walled(100, 140), rng, 40)
    shifted = np.pad(obstacle, ((13, 0), (21, 0)), constant_values=True)
    camera = DepthCamera(CAM)
    for _ in range(10):
        x, y, th = rng.uniform(0.5, 6.5), rng.uniform(0.5, 4.5), rng.uniform(-np.pi, np.pi)
        a = camera.render(obstacle, RES, np.array([x, y, th]))
        b = camera.render(shifted, RES, np.array([x + 21 * RES, y + 13 * RES, th]))
        np.testing.assert_allclose(a, b, atol=1e-5)


def test_depth_and_seen_match_a_brute_force_reference():
    rng = np.random.default_rng(3)
    obstacle = clutter(walled(50, 60), rng, 10, max_side=4)
    cam = CameraConfig(width=48, height=40)
    camera = DepthCamera(cam)
    free = np.argwhere(~obstacle)
    for i, j in free[rng.choice(len(free), 6, replace=False)]:
        pose = np.array([(j + rng.uniform(0.1, 0.9)) * RES, (i + rng.uniform(0.1, 0.9)) * RES, rng.uniform(-3, 3)])
        hits = camera.cast(obstacle, RES, pose)
        seen = np.zeros(obstacle.shape, dtype=bool)
        mark_seen(seen, RES, pose, hits, camera, 3.25)
        depth_ref, seen_ref = brute_force_view(obstacle, pose, cam, 3.25)
        np.testing.assert_allclose(camera.shade(hits), depth_ref, atol=1e-6)
        np.testing.assert_array_equal(seen, seen_ref)


def test_multiplicative_depth_noise():
    obstacle = wall_scene(60)
    pose = np.array([1.0, 3.0, 0.0])
    exact = DepthCamera(CAM).render(obstacle, RES, pose)
    noisy = DepthCamera(CameraConfig(depth_noise_std=0.05)).render(obstacle, RES, pose, np.random.default_rng(4))
    returns = exact < CAM.max_depth_m
    ratio = noisy[returns] / exact[returns]
    n = ratio.size
    assert abs(ratio.mean() - 1.0) < 5 * 0.05 / math.sqrt(n)
    assert abs(ratio.std() - 0.05) < 5 * 0.05 / math.sqrt(2 * n)
    assert np.all(noisy[~returns] == CAM.max_depth_m) and noisy.max() <= CAM.max_depth_m


@pytest.mark.parametrize("bad", [{"height_m": 3.0}, {"hfov_deg": 180.0}, {"width": 0}, {"depth_noise_std": -1.0}])
def test_bad_camera_config_is_a_symnav_error(bad):
    with pytest.raises(SymnavError, match="camera config"):
        CameraConfig(**bad)
