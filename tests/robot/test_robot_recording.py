"""Recordings: what the agent sensed round-trips through recording.npz, and a robot's own minimal archive (only
the required arrays) loads and replays like one of symnav's."""

import numpy as np
import pytest

from symnav.errors import SymnavError
from symnav.eval.replay import replay
from symnav.policy import make_policy
from symnav.robot import AgentConfig, ExplorationAgent, Recorder, load_recording
from symnav.sim import CameraConfig, SimConfig, Simulator
from symnav.world import episodes, load_scene

CAMERA = CameraConfig(width=48, height=36, hfov_deg=80, height_m=0.8)


def record(steps: int) -> tuple[ExplorationAgent, Recorder]:
    recorder = Recorder()
    cfg = AgentConfig(sim=SimConfig(camera=CAMERA))
    agent = ExplorationAgent.from_config(cfg, make_policy("frontier"), seed=4, recorder=recorder)
    episode = episodes("procedural:small:4")[0]
    sim = Simulator(load_scene(episode.scene), cfg.sim, 4)
    obs = sim.reset(np.asarray(episode.start, dtype=np.float64))
    agent.reset()
    for _ in range(steps):
        obs = sim.step(agent.act(obs.depth, obs.odometry).action)
    agent.observe(obs.depth, obs.odometry)
    return agent, recorder


def test_recording_round_trips_every_frame(tmp_path):
    agent, recorder = record(40)
    rec = recorder.recording(CAMERA, {"source": {"map_explored_m2": agent.map.explored_m2}})
    path = rec.save(tmp_path / "rec")
    assert path.name == "recording.npz" and not [p for p in (tmp_path / "rec").iterdir() if p != path]
    back = load_recording(tmp_path / "rec")
    assert back.frames == 41 and np.array_equal(back.depth_m, rec.depth_m)
    assert np.array_equal(back.odometry, rec.odometry) and np.array_equal(back.actions, rec.actions)
    assert back.camera.intrinsics() == CAMERA.intrinsics() and back.camera.height_m == 0.8
    assert np.array_equal(back.camera.column_offsets(), CAMERA.column_offsets())
    assert back.meta == rec.meta


def test_a_minimal_archive_of_a_robot_replays(tmp_path):
    agent, recorder = record(30)
    rec = recorder.recording(CAMERA)
    folder = tmp_path / "robot"
    folder.mkdir()
    np.savez_compressed(folder / "recording.npz", depth_m=rec.depth_m, odometry=rec.odometry,
                        timestamps_s=np.arange(rec.frames) / 30.0, intrinsics=np.array(CAMERA.intrinsics()),
                        camera_height_m=0.8, max_depth_m=10.0)
    result = replay(folder, tmp_path / "out")
    assert result["frames"] == 31 and result["recorded_map_explored_m2"] is None
    assert result["explored_m2"] == agent.map.explored_m2  # the same mapper settings: the same map
    assert np.allclose(result["final_pose"], agent.pose)


def test_an_empty_recorder_is_refused():
    with pytest.raises(SymnavError, match="holds no frame"):
        Recorder().recording(CAMERA)
