"""``symnav explore --record`` and ``symnav replay``: a non-default camera's recording replays into the agent's own
map; a bad recording is refused in one sentence with nothing written."""

import json

import numpy as np
import pytest

from symnav.cli import main
from symnav.robot import load_recording
from symnav.world.rosmap import load_rosmap

CAMERA = ["--set", "sim.camera.width=96", "--set", "sim.camera.height=72", "--set", "sim.camera.hfov_deg=70"]


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    root = tmp_path_factory.mktemp("recorded")
    code = main(["explore", "--scene", "procedural:small:3", "--policy", "frontier", "--steps", "120", "--seed", "2",
                 "--out", str(root / "run"), "--record", str(root / "rec"), *CAMERA])
    assert code == 0
    return root


def test_recording_holds_what_the_agent_sensed(recorded):
    rec = load_recording(recorded / "rec")
    assert rec.depth_m.shape == (121, 72, 96) and rec.depth_m.dtype == np.float32
    assert rec.odometry.shape == (121, 3) and np.array_equal(rec.odometry[0], np.zeros(3))
    assert np.all(np.diff(rec.timestamps_s) > 0)
    assert set(rec.actions[:-1].tolist()) <= {0, 1, 2} and rec.actions[-1] == -1
    f = 48 / np.tan(np.radians(35))
    assert np.allclose([rec.camera.fx, rec.camera.fy, rec.camera.cx, rec.camera.cy], [f, f, 47.5, 35.5])
    assert rec.meta["source"]["camera"]["hfov_deg"] == 70.0 and rec.meta["mapper"]["pose_mode"] == "scanmatch"


def test_replay_maps_the_recording_within_5_percent_of_the_agents_own_map(recorded, capsys):
    out = recorded / "replayed"
    assert main(["replay", str(recorded / "rec"), "--out", str(out)]) == 0
    metrics = json.loads((recorded / "run" / "metrics.json").read_text())
    result = json.loads((out / "replay.json").read_text())
    assert result["frames"] == 121 and result["recorded_map_explored_m2"] == metrics["map_explored_m2"] > 5.0
    assert abs(result["explored_m2"] - metrics["map_explored_m2"]) <= 0.05 * metrics["map_explored_m2"]
    poses = np.loadtxt(out / "poses.csv", delimiter=",", skiprows=1)
    assert poses.shape == (121, 5) and np.array_equal(poses[:, 0], np.arange(121))
    assert np.allclose(poses[0, 2:], 0.0) and np.hypot(*poses[-1, 2:4]) > 0.5
    scene = load_rosmap(out / "map.yaml")
    free_m2 = (~scene.obstacle).sum() * 0.05**2  # the explored cells less the mapped obstacles
    assert 0.7 * result["explored_m2"] < free_m2 < result["explored_m2"]
    assert (out / "map.png").stat().st_size > 1000
    assert "121 frames (scanmatch): " in (printed := capsys.readouterr().out)
    assert "m2 marked explored on the agent's map; the recorded run's agent marked" in printed


def test_replay_with_odometry_alone_maps_the_same_frames(recorded):
    out = recorded / "odometry"
    assert main(["replay", str(recorded / "rec"), "--out", str(out), "--pose-mode", "odometry"]) == 0
    result = json.loads((out / "replay.json").read_text())
    assert result["pose_mode"] == "odometry" and result["explored_m2"] > 5.0


def spoil(arrays: dict, case: str) -> None:
    if case == "missing frames":
        arrays["odometry"] = arrays["odometry"][:-3]
    elif case == "a gap in the frame index":
        arrays["frame_index"] = np.concatenate([arrays["frame_index"][:10], arrays["frame_index"][12:], [200, 201]])
    elif case == "unsorted timestamps":
        arrays["timestamps_s"][[20, 21]] = arrays["timestamps_s"][[21, 20]]
    elif case == "NaN odometry":
        arrays["odometry"][7, 2] = np.nan
    elif case == "millimetres":
        arrays["depth_m"][30] *= 1000.0
    elif case == "no intrinsics":
        del arrays["intrinsics"]


@pytest.mark.parametrize(
    ("case", "words"),
    [
        ("missing frames", "frames are missing"),
        ("a gap in the frame index", "jumps from frame 9 to frame 12"),
        ("unsorted timestamps", "do not strictly increase at frame 21"),
        ("NaN odometry", "at frame 7, which is not finite"),
        ("millimetres", "at frame 30: depth frame has no reading within"),
        ("no intrinsics", "lacks intrinsics"),
        ("no recording", "has no recording.npz"),
    ],
)
def test_bad_recording_is_one_sentence_and_writes_nothing(recorded, tmp_path, case, words, capsys):
    bad = tmp_path / "bad"
    bad.mkdir()
    if case != "no recording":
        with np.load(recorded / "rec" / "recording.npz") as npz:
            arrays = {key: npz[key].copy() for key in npz.files}
        spoil(arrays, case)
        np.savez_compressed(bad / "recording.npz", **arrays)
    out = tmp_path / "out"
    assert main(["replay", str(bad), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("error: ") and "\n" not in err and words in err
    assert not out.exists()
