"""Pose estimation: scan matching recovers injected odometry errors, holds degenerate directions, and beats dead
reckoning over noisy LoCoBot episodes."""

import numpy as np
import pytest
from mapping_helpers import box_room, room_scene, run_mapper, start_of, to_map_frame, wall_depth

from symnav.mapping import MapperConfig, ScanMatchConfig
from symnav.mapping.pose import ScanMatcher, _cell_centroids
from symnav.mapping.projection import DepthProjector, register
from symnav.sim import Action, SimConfig, Simulator
from symnav.sim.camera import CameraConfig
from symnav.sim.motion import compose

RES = 0.05


def matcher_with_map(scans_and_poses, size=201):
    """A scan matcher whose map holds ``scans_and_poses`` registered at their (true) poses."""
    cfg = MapperConfig(map_size=size)
    matcher = ScanMatcher(cfg.scanmatch, (size, size), RES, cfg.vision_range_m)
    obstacle = np.zeros((size, size), np.float32)
    explored = np.zeros((size, size), np.float32)
    for scan, pose in scans_and_poses:
        matcher.add_obstacles(register(scan, pose, RES, obstacle, explored))
    return matcher


@pytest.mark.parametrize("action", [Action.FORWARD, Action.TURN_LEFT, Action.TURN_RIGHT])
def test_scan_matching_removes_most_of_an_injected_odometry_error(action):
    """A (1 cell, -1 cell, 1.5 degree) odometry error on one step in a small room, from 8 headings: one match
    leaves on average less than half of it."""
    scene = box_room()
    cfg = SimConfig(noise=False)
    injected = np.array([RES, -RES, np.radians(1.5)])
    map_start = MapperConfig(map_size=201).start_pose()
    projector = DepthProjector(cfg.camera, 3.25, (0.2, 1.5), match_range_m=5.0)
    errors = []
    for k, heading in enumerate(np.linspace(-np.pi, np.pi, 8, endpoint=False)):
        sim = Simulator(scene, cfg, k)
        start = np.array([3.3, 2.6, heading])
        matcher = matcher_with_map([(projector.project(sim.reset(start).depth), map_start)])
        obs = sim.step(action)
        truth = to_map_frame(sim.pose, start, map_start)
        match = matcher.match(projector.project(obs.depth), compose(map_start, obs.odometry + injected))
        assert match.accepted
        errors.append((np.hypot(*(match.pose - truth)[:2]), abs(match.pose[2] - truth[2])))
    position, heading = np.mean(errors, axis=0)
    print(f"{action.name}: mean residual {position:.4f} m of {np.hypot(RES, RES):.4f} m injected, "
          f"{np.degrees(heading):.2f} deg of 1.5 deg")
    assert position < 0.5 * np.hypot(RES, RES)
    assert heading < 0.5 * injected[2]


def test_a_lone_wall_leaves_the_along_wall_offset_to_odometry():
    """Facing one long wall, the across-wall error is corrected and the unconstrained along-wall one kept."""
    camera = CameraConfig()
    projector = DepthProjector(camera, 3.25, (0.2, 1.5), match_range_m=5.0)
    scan = projector.project(wall_depth(2.0, camera))
    truth = MapperConfig(map_size=201).start_pose()
    # the wall is infinite: the same view seen 1.5 m to either side maps the wall beyond the current view
    poses = [truth + np.array([0.0, dy, 0.0]) for dy in (-1.5, 0.0, 1.5)]
    matcher = matcher_with_map([(scan, p) for p in poses])
    predicted = truth + np.array([RES, RES, 0.0])  # 1 cell toward the wall, 1 cell along it
    match = matcher.match(projector.project(wall_depth(2.0, camera)), predicted)
    assert match.accepted
    assert abs(match.pose[0] - truth[0]) < 0.3 * RES
    assert abs(match.pose[1] - predicted[1]) < 0.3 * RES


def test_an_empty_view_keeps_the_prediction():
    camera = CameraConfig()
    projector = DepthProjector(camera, 3.25, (0.2, 1.5), match_range_m=5.0)
    truth = MapperConfig(map_size=201).start_pose()
    matcher = matcher_with_map([(projector.project(wall_depth(2.0, camera)), truth)])
    empty = projector.project(np.full((128, 128), camera.max_depth_m, np.float32))
    predicted = truth + np.array([RES, RES, 0.01])
    match = matcher.match(empty, predicted)
    assert not match.accepted
    np.testing.assert_array_equal(match.pose, predicted)


def test_matching_every_k_steps(monkeypatch):
    calls = []
    original = ScanMatcher.match
    monkeypatch.setattr(ScanMatcher, "match", lambda self, scan, pose: calls.append(1) or original(self, scan, pose))
    run_mapper(0, 40, "scanmatch", sim_cfg=SimConfig(noise=True), scanmatch=ScanMatchConfig(every=4))
    assert len(calls) == 10


@pytest.mark.slow
def test_scan_matching_beats_odometry_over_noisy_episodes():
    """Median final position error over 6 noisy 1000-step episodes: scanmatch below odometry (both printed)."""
    from symnav.mapping import Mapper
    from symnav.mapping.bench import drive

    final = {"odometry": [], "scanmatch": []}
    cfg = SimConfig(noise=True)
    for seed in range(6):
        scene = room_scene(seed)
        sim = Simulator(scene, cfg, seed)
        mappers = {mode: Mapper(MapperConfig(pose_mode=mode), cfg.camera) for mode in final}
        start = start_of(scene, seed)
        for k, frame in enumerate(drive(sim, start, 1000, seed)):
            for mapper in mappers.values():
                mapper.reset(frame[0]) if k == 0 else mapper.update(*frame)
        truth = to_map_frame(sim.pose, start, MapperConfig().start_pose())
        for mode, mapper in mappers.items():
            final[mode].append(float(np.hypot(*(mapper.pose - truth)[:2])))
    medians = {mode: float(np.median(errors)) for mode, errors in final.items()}
    print(
        f"final position error over 6 noisy 1000-step episodes, median (m): odometry {medians['odometry']:.3f}, "
        f"scanmatch {medians['scanmatch']:.3f}; per episode: odometry {np.round(final['odometry'], 3).tolist()}, "
        f"scanmatch {np.round(final['scanmatch'], 3).tolist()}"
    )
    assert medians["scanmatch"] < 0.5 * medians["odometry"]


def test_keypoints_are_the_centroids_per_egocentric_cell_in_row_major_order():
    matcher = ScanMatcher(ScanMatchConfig(), (21, 21), RES, 3.25)
    rng = np.random.default_rng(0)
    points = np.stack([rng.uniform(-0.2, 5.3, 3000), rng.uniform(-5.3, 5.3, 3000)], axis=1)
    obstacle = rng.random(3000) < 0.6
    half = matcher._ego_counts.shape[1] // 2
    cells: dict[tuple[int, int], list[np.ndarray]] = {}
    for point, solid in zip(points, obstacle, strict=True):
        a, b = int(point[0] / RES), int(np.floor(point[1] / RES)) + half
        if solid and 0 <= a < matcher._ego_counts.shape[0] and 0 <= b < 2 * half:
            cells.setdefault((a, b), []).append(point)
    for _ in range(2):  # the buffers are left ready for the next frame
        k = _cell_centroids(
            points, obstacle, RES, matcher._ego_sums, matcher._ego_counts, matcher._ego_touched, matcher._keypoints
        )
        expected = [np.sum(cells[c], axis=0) / len(cells[c]) for c in sorted(cells)]
        assert k == len(cells)
        np.testing.assert_allclose(matcher._keypoints[:k], expected, rtol=0, atol=1e-12)
        assert not matcher._ego_counts.any()
