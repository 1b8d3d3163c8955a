"""symnav.ExplorationAgent: the simulator's episode through the public API step for step, the frames and maps it
reports, and every bad input refused in one sentence."""

import numpy as np
import pytest

import symnav
from symnav.env import AgentConfig, Explorer, run_episode
from symnav.errors import SymnavError
from symnav.eval.explore import ExploreRequest, explore
from symnav.policy import make_policy
from symnav.robot import ExplorationAgent
from symnav.sim import Action, CameraConfig, Simulator
from symnav.world import episodes, load_scene
from symnav.world.rosmap import load_rosmap

SCENE = "procedural:small:3"


def drive_through_api(agent: ExplorationAgent, spec: str, steps: int, seed: int):
    """The robot's loop: the simulator's frames and odometry in, the agent's actions out."""
    episode = episodes(spec)[0]
    sim = Simulator(load_scene(episode.scene), AgentConfig().sim, seed)
    obs = sim.reset(np.asarray(episode.start, dtype=np.float64))
    agent.reset()
    true_path, estimated, areas = [sim.pose.copy()], [], [sim.area_seen_m2()]
    for _ in range(steps):
        step = agent.act(obs.depth, obs.odometry)
        assert isinstance(step.action, Action)
        estimated.append(agent.mapper.pose)
        obs = sim.step(step.action)
        true_path.append(sim.pose.copy())
        areas.append(sim.area_seen_m2())
    agent.observe(obs.depth, obs.odometry)  # the frame after the last action, as the episode loop maps it
    estimated.append(agent.mapper.pose)
    return np.array(true_path), np.array(estimated), areas


@pytest.mark.parametrize(("policy", "steps"), [("frontier", 300), ("s-ans-fc", 60)])
def test_public_api_repeats_the_simulator_episode_step_for_step(policy, steps):
    seed = 0
    episode = episodes(SCENE)[0]
    explorer = Explorer(load_scene(episode.scene), episode, AgentConfig(), seed)
    areas = []
    record = run_episode(explorer, make_policy(policy), np.random.default_rng(seed), steps=steps,
                         on_step=lambda ex: areas.append(ex.area_seen_m2()))
    agent = symnav.ExplorationAgent(policy=policy, seed=seed)  # the defaults of `symnav explore`
    true_path, estimated, api_areas = drive_through_api(agent, SCENE, steps, seed)
    assert np.array_equal(true_path, record.true_path)
    assert np.array_equal(estimated, record.estimated_path)
    assert api_areas[1:] == areas
    assert np.array_equal(agent.mapper.maps, explorer.mapper.maps)
    assert agent.goals == record.goals and len(record.goals) >= 2


def test_public_api_matches_the_metrics_of_symnav_explore(tmp_path):
    steps, seed = 100, 1
    metrics = explore(ExploreRequest(scene=SCENE, policy="frontier", steps=steps, seed=seed, out=tmp_path,
                                     agent=AgentConfig()))
    agent = ExplorationAgent(policy="frontier", seed=seed)
    _, _, areas = drive_through_api(agent, SCENE, steps, seed)
    assert [[t, round(areas[t], 4)] for t in range(0, steps + 1, 25)] == metrics["area_seen_m2"]
    assert agent.map.explored_m2 == metrics["map_explored_m2"]


def test_pose_goal_and_map_are_in_the_start_frame(tmp_path):
    agent = ExplorationAgent(policy=make_policy("frontier"), pose_mode="odometry", map_size=401)  # an instance
    episode = episodes(SCENE)[0]
    sim = Simulator(load_scene(episode.scene), AgentConfig().sim, 1)
    obs = sim.reset(np.asarray(episode.start, dtype=np.float64))
    agent.reset()
    step = agent.act(obs.depth, obs.odometry)
    assert np.array_equal(agent.pose, np.zeros(3))
    i, j = step.goal_cell
    res, centre = 0.05, (401 // 2 + 0.5) * 0.05
    assert np.allclose(step.goal_m, [(j + 0.5) * res - centre, (i + 0.5) * res - centre])
    odometry = np.array([0.25, 0.0, 0.1])
    agent.act(obs.depth, odometry)  # odometry mode: the estimate is the odometry composed onto the start
    assert np.allclose(agent.pose, odometry)
    m = agent.map
    assert m.obstacle.shape == (401, 401) and m.explored.dtype == bool and m.explored_m2 > 3.0
    assert m.origin_m == (-centre, -centre)
    yaml_path = agent.save_map(tmp_path / "ours.yaml")
    assert (tmp_path / "ours.pgm").is_file()
    scene = load_rosmap(yaml_path)  # map_server's reading: only explored obstacle-free cells are free
    assert np.array_equal(~scene.obstacle, m.explored & ~m.obstacle)
    assert np.allclose(scene.origin, m.origin_m)


def test_no_reading_pixels_map_nothing():
    camera = CameraConfig(width=32, height=24, hfov_deg=70)
    frame = np.full((24, 32), 2.0, dtype=np.float32)  # a wall 2 m ahead and the floor below it
    frame[16:] = 1.25 / ((np.arange(16, 24) + 0.5 - 12) / CameraConfig(width=32, height=24, hfov_deg=70).focal_px)[
        :, None
    ]
    maps = []
    for blank in (np.nan, 0.0, 10.0):  # no reading, no reading, no return: the same map
        agent = ExplorationAgent(policy="frontier", camera=camera, pose_mode="odometry", map_size=201)
        agent.reset()
        depth = frame.copy()
        depth[:, :8] = blank
        agent.observe(depth, np.zeros(3))
        maps.append(agent.mapper.maps.copy())
    assert np.array_equal(maps[0], maps[1]) and np.array_equal(maps[0], maps[2])
    assert maps[0][0].sum() > 0  # the wall is mapped, its left quarter is not
    half = ExplorationAgent(policy="frontier", camera=camera, pose_mode="odometry", map_size=201)
    half.reset()
    half.observe(np.where(np.arange(32) < 8, np.nan, frame).astype(np.float16), np.zeros(3))  # float16 is metres too
    assert np.array_equal(half.mapper.maps[0], maps[0][0])
    full = ExplorationAgent(policy="frontier", camera=camera, pose_mode="odometry", map_size=201)
    full.reset()
    full.observe(frame, np.zeros(3))
    assert full.mapper.maps[1].sum() > maps[0][1].sum()


def started(**settings) -> ExplorationAgent:
    agent = ExplorationAgent(policy="frontier", camera=dict(width=16, height=12, hfov_deg=60), **settings)
    agent.reset()
    return agent


GOOD = np.full((12, 16), 1.5, dtype=np.float32)


@pytest.mark.parametrize(
    ("depth", "odometry", "words"),
    [
        (np.full((16, 12), 1.5, dtype=np.float32), np.zeros(3), "shape (16, 12) but the camera is 16 x 12"),
        (np.full((12, 16), 1500, dtype=np.uint16), np.zeros(3), "dtype uint16; pass float metres"),
        (np.full((12, 16), 1500.0, dtype=np.float32), np.zeros(3), "as if millimetres were passed as metres"),
        (np.full((12, 16), -1.0, dtype=np.float32), np.zeros(3), "negative readings"),
        (GOOD, np.array([0.25, np.nan, 0.0]), "must be three finite numbers"),
        (GOOD, [0.25, 0.0], "must be three finite numbers"),
    ],
)
def test_bad_frames_are_refused_in_one_sentence(depth, odometry, words):
    agent = started()
    agent.act(GOOD, np.zeros(3))
    maps = agent.mapper.maps.copy()
    with pytest.raises(SymnavError, match=words.replace("(", r"\(").replace(")", r"\)")) as err:
        agent.act(depth, odometry)
    assert str(err.value).count(". ") == 0 and str(err.value).endswith(".")
    assert np.array_equal(agent.mapper.maps, maps) and agent.steps == 0  # nothing was mapped


def test_bad_settings_and_calls_are_refused():
    with pytest.raises(SymnavError, match="not available on a sensor stream"):
        ExplorationAgent(policy="frontier", pose_mode="oracle")
    with pytest.raises(SymnavError, match="all four of fx, fy, cx, cy"):
        ExplorationAgent(policy="frontier", camera=dict(width=64, height=48, fx=50.0))
    with pytest.raises(SymnavError, match="config key 'camera.fov' does not exist"):
        ExplorationAgent(policy="frontier", camera=dict(fov=60))
    with pytest.raises(SymnavError, match="call agent.reset"):
        ExplorationAgent(policy="frontier").act(np.ones((128, 128), np.float32), np.zeros(3))
    with pytest.raises(SymnavError, match="must name the YAML file"):
        started().save_map("map.pgm")
    with pytest.raises(SymnavError, match="has no global policy"):
        ExplorationAgent.from_config(AgentConfig()).act(GOOD, np.zeros(3))


def test_import_symnav_stays_light():
    import subprocess
    import sys

    code = "import sys, symnav; assert not {'torch', 'numba'} & set(sys.modules); symnav.ExplorationAgent"
    subprocess.run([sys.executable, "-c", code], check=True)
