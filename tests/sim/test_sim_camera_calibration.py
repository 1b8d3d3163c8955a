"""A calibrated camera (fx, fy, cx, cy): the hfov camera's own intrinsics give its rays bit for bit, an off-centre
principal point and unequal focal lengths move the rays as the pinhole model says, and half a calibration is
refused."""

import numpy as np
import pytest
from sim_helpers import RES, walled

from symnav.errors import SymnavError
from symnav.sim.camera import CameraConfig, DepthCamera


def test_the_hfov_cameras_intrinsics_reproduce_its_rays_and_images():
    cam = CameraConfig(width=96, height=72, hfov_deg=70)
    fx, fy, cx, cy = cam.intrinsics()
    assert fx == fy == cam.focal_px and (cx, cy) == (47.5, 35.5)
    calibrated = CameraConfig(width=96, height=72, fx=fx, fy=fy, cx=cx, cy=cy)
    assert calibrated.calibrated and not cam.calibrated
    assert np.array_equal(calibrated.column_offsets(), cam.column_offsets())
    assert np.array_equal(calibrated.row_slopes(), cam.row_slopes())
    obstacle = walled(120, 160)
    obstacle[40:60, 90] = True
    pose = np.array([2.0, 2.5, 0.3])
    render = DepthCamera(calibrated).render(obstacle, RES, pose)
    assert np.array_equal(render, DepthCamera(cam).render(obstacle, RES, pose))


def test_principal_point_and_focal_lengths_place_the_rays():
    cam = CameraConfig(width=64, height=48, fx=40.0, fy=50.0, cx=20.0, cy=30.0)
    assert cam.column_offsets()[20] == 0.0 and cam.row_slopes()[30] == 0.0  # the optical axis
    assert np.allclose(np.diff(cam.column_offsets()), 1 / 40.0) and np.allclose(np.diff(cam.row_slopes()), 1 / 50.0)
    # a wall 4 m ahead of a camera 1.25 m up: pixel rows at or below cy + 1.25 / 4 fy see the floor before it
    obstacle = walled(120, 160)
    obstacle[:, 100] = True  # face at x = 5.0 m
    depth = DepthCamera(cam).render(obstacle, RES, np.array([1.0, 3.0, 0.0]))
    assert np.allclose(depth[30, 20], 4.0, atol=1e-6)
    floor_rows = np.flatnonzero(depth[:, 20] < 4.0 - 1e-6)
    assert floor_rows.min() == int(np.ceil(30 + 1.25 / 4.0 * 50)) == 46


@pytest.mark.parametrize("bad", [{"fx": 50.0}, {"fx": 50.0, "fy": 50.0, "cx": 10.0}, {"fx": -1.0, "fy": 1.0, "cx": 0.0,
                                 "cy": 0.0}, {"fx": 1.0, "fy": 1.0, "cx": float("nan"), "cy": 0.0}])
def test_half_or_bad_calibration_is_refused(bad):
    with pytest.raises(SymnavError, match="fix that key"):
        CameraConfig(**bad)
