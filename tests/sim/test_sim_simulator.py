import math

import numpy as np
import pytest
from sim_helpers import RES, brute_force_view, cluttered_room, disk_clearance, walled

from symnav.errors import SymnavError
from symnav.sim import Action, CameraConfig, SimConfig, Simulator
from symnav.sim.bench import bench_sim
from symnav.sim.motion import relative
from symnav.world.scene import Scene

EXACT = SimConfig(noise=False)


def open_room() -> Scene:
    return Scene("open", "test", walled(120, 160))


def random_start(scene: Scene, rng: np.random.Generator) -> np.ndarray:
    """A navigable start whose disk is clear (see the report on navigable cells at 0.20 m clearance)."""
    while True:
        pose = np.array(scene.sample_start(rng))
        if disk_clearance(scene.obstacle, pose[0], pose[1]) > 0.18:
            return pose


def test_exact_forward_and_turns():
    sim = Simulator(open_room(), EXACT, seed=0)
    obs = sim.reset([2.0, 3.0, 0.3])
    assert not obs.collided and np.array_equal(obs.odometry, np.zeros(3))
    obs = sim.step(Action.FORWARD)
    np.testing.assert_allclose(sim.pose, [2.0 + 0.25 * math.cos(0.3), 3.0 + 0.25 * math.sin(0.3), 0.3], atol=1e-15)
    np.testing.assert_allclose(obs.odometry, [0.25, 0.0, 0.0], atol=1e-15)
    sim.step(Action.TURN_LEFT)
    assert math.isclose(sim.pose[2], 0.3 + math.radians(10), abs_tol=1e-15)
    obs = sim.step(Action.TURN_RIGHT)
    obs = sim.step(Action.TURN_RIGHT)
    assert math.isclose(sim.pose[2], 0.3 - math.radians(10), abs_tol=1e-15)
    np.testing.assert_allclose(obs.odometry, [0.0, 0.0, -math.radians(10)], atol=1e-15)
    assert not obs.collided and obs.depth.shape == (128, 128)


def test_blocked_forward_stops_touching_the_wall():
    sim = Simulator(open_room(), EXACT, seed=0)
    sim.reset([7.6, 3.0, 0.0])  # wall face at x = 7.95 m: 0.17 m of free travel before the disk touches it
    obs = sim.step(Action.FORWARD)
    assert obs.collided
    assert math.isclose(sim.pose[0], 7.95 - 0.18, abs_tol=2e-6) and sim.pose[0] < 7.95 - 0.18
    np.testing.assert_allclose(obs.odometry, relative([7.6, 3.0, 0.0], sim.pose), atol=1e-15)
    obs = sim.step(Action.FORWARD)
    assert obs.collided and abs(obs.odometry[0]) < 2e-6
    obs = sim.step(Action.TURN_LEFT)
    assert math.isclose(sim.pose[2], math.radians(10), abs_tol=1e-15)


def test_disk_never_overlaps_an_obstacle_under_noise():
    scene = cluttered_room()
    rng = np.random.default_rng(1)
    sim = Simulator(scene, SimConfig(), seed=1)
    sim.reset(random_start(scene, rng))
    collisions = 0
    for _ in range(3000):
        before = sim.pose.copy()
        obs = sim.step(int(rng.choice(3, p=[0.7, 0.15, 0.15])))
        collisions += obs.collided
        assert disk_clearance(scene.obstacle, sim.pose[0], sim.pose[1]) >= 0.18
        true = relative(before, sim.pose)
        assert np.all(np.abs(obs.odometry - true) < [0.05, 0.05, 0.1]) and not np.allclose(obs.odometry, true)
    assert collisions > 100


def test_turn_is_applied_when_its_drift_is_blocked():
    sim = Simulator(open_room(), SimConfig(), seed=2)
    sim.reset([7.5, 3.0, 0.0])
    for _ in range(3):
        sim.step(Action.FORWARD)
    assert math.isclose(sim.pose[0], 7.77, abs_tol=0.01)  # pressed against the wall (noisy heading)
    theta = sim.pose[2]
    sim.step(Action.TURN_LEFT)
    assert math.radians(9) < sim.pose[2] - theta < math.radians(13)


def test_seen_grows_monotonically_and_matches_brute_force():
    scene = Scene("small", "test", walled(60, 80) | np.pad(np.ones((4, 6), bool), ((28, 28), (50, 24))))
    cam = CameraConfig(width=48, height=40)
    sim = Simulator(scene, SimConfig(camera=cam), seed=3)
    rng = np.random.default_rng(3)
    sim.reset(random_start(scene, rng))
    reference = brute_force_view(scene.obstacle, sim.pose, cam, 3.25)[1]
    np.testing.assert_array_equal(sim.seen, reference)
    for _ in range(15):
        before = sim.seen.copy()
        sim.step(int(rng.integers(3)))
        reference |= brute_force_view(scene.obstacle, sim.pose, cam, 3.25)[1]
        assert np.all(sim.seen >= before)
        np.testing.assert_array_equal(sim.seen, reference)
    assert math.isclose(sim.area_seen_m2(), reference.sum() * RES**2)
    assert sim.area_seen_m2() > 1.0


def test_same_seed_same_trajectory():
    scene = cluttered_room()
    poses = []
    for _ in range(2):
        sim = Simulator(scene, SimConfig(), seed=11)
        sim.reset([2.0, 1.0, 0.0])
        poses.append([sim.step(a % 3).odometry for a in range(50)])
    np.testing.assert_array_equal(poses[0], poses[1])


@pytest.mark.parametrize(
    ("start", "match"),
    [
        ([0.02, 3.0, 0.0], "off the navigable area"),
        ([2.0, 3.0], "three finite numbers"),
        # inside navigable cell (62, 84), whose centre clears the pillar's corner, but 0.159 m from that corner
        ([4.201, 3.101, 0.0], "disk on an obstacle"),
    ],
)
def test_bad_start_is_a_symnav_error(start, match):
    obstacle = walled(120, 160)
    obstacle[60, 80] = True  # a one-cell pillar, the square [4.0, 4.05] x [3.0, 3.05]
    scene = Scene("open", "test", obstacle)
    with pytest.raises(SymnavError, match=match):
        Simulator(scene, EXACT).reset(start)


def test_bad_action_and_config_are_symnav_errors():
    sim = Simulator(open_room(), EXACT)
    with pytest.raises(SymnavError, match="call reset"):
        sim.step(Action.FORWARD)
    sim.reset([2.0, 3.0, 0.0])
    with pytest.raises(SymnavError, match="action 3"):
        sim.step(3)
    with pytest.raises(SymnavError, match="forward_m"):
        SimConfig(forward_m=0.0)


def test_procedural_scene_if_available():
    procedural = pytest.importorskip("symnav.world.procedural")
    if not hasattr(procedural, "generate_scene"):
        pytest.skip("symnav.world.procedural has no generate_scene yet")
    scene = procedural.generate_scene("small", 0)
    rng = np.random.default_rng(4)
    sim = Simulator(scene, SimConfig(), seed=4)
    sim.reset(random_start(scene, rng))
    for _ in range(500):
        sim.step(int(rng.choice(3, p=[0.7, 0.15, 0.15])))
        assert disk_clearance(scene.obstacle, sim.pose[0], sim.pose[1]) >= 0.18
    assert sim.area_seen_m2() > 5.0


def test_benchmark_reports_figures(capsys):
    result = bench_sim(50)
    assert result["steps"] == 50 and result["steps_per_s"] > 0 and result["area_seen_m2"] > 0
    assert "steps/s" in capsys.readouterr().out
