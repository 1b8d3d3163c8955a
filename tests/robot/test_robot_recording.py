"""The older recording.npz: a stream round-trips through it, and a robot's own minimal archive (only the required
arrays) loads and replays into the live run's map."""

import numpy as np
from conftest import CAMERA

from symnav.eval.replay import replay
from symnav.robot import Recording, load_recording


def test_recording_round_trips_every_frame(live, tmp_path):
    n = len(live.depth)
    rec = Recording(np.array(live.depth), np.array(live.odometry), np.arange(n) / 10.0, CAMERA,
                    np.zeros(n, dtype=np.int8), {"source": {"map_explored_m2": live.explored_m2}})
    path = rec.save(tmp_path / "rec")
    assert path.name == "recording.npz" and not [p for p in (tmp_path / "rec").iterdir() if p != path]
    back = load_recording(tmp_path / "rec")
    assert back.frames == n and np.array_equal(back.depth_m, rec.depth_m)
    assert np.array_equal(back.odometry, rec.odometry) and np.array_equal(back.actions, rec.actions)
    assert back.camera.intrinsics() == CAMERA.intrinsics() and back.camera.height_m == 0.8
    assert np.array_equal(back.camera.column_offsets(), CAMERA.column_offsets())
    assert back.meta == rec.meta


def test_a_minimal_archive_of_a_robot_replays(live, tmp_path):
    folder = tmp_path / "robot"
    folder.mkdir()
    odometry = np.array(live.odometry)
    odometry[0] = 0.0
    np.savez_compressed(folder / "recording.npz", depth_m=np.array(live.depth), odometry=odometry,
                        timestamps_s=np.arange(len(live.depth)) / 30.0, intrinsics=np.array(CAMERA.intrinsics()),
                        camera_height_m=0.8, max_depth_m=6.0)
    result = replay(folder, tmp_path / "out")
    assert result["frames"] == len(live.depth) and result["recorded_map_explored_m2"] is None
    assert result["explored_m2"] == live.explored_m2  # the same mapper settings: the same map
    assert np.allclose(result["final_pose"], live.final_pose)
