"""``symnav explore --record`` and ``symnav replay``: a non-default camera's bag replays into the agent's own map
exactly, the run's MCAP holds its goals, and a bad ``recording.npz`` (the older format, still read) is refused in
one sentence with nothing written."""

import json

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

from symnav.cli import main
from symnav.eval.replay import open_stream
from symnav.robot import Recording
from symnav.world.rosmap import load_rosmap

CAMERA = ["--set", "sim.camera.width=96", "--set", "sim.camera.height=72", "--set", "sim.camera.hfov_deg=70"]


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    root = tmp_path_factory.mktemp("recorded")
    code = main(["explore", "--scene", "procedural:small:3", "--policy", "frontier", "--steps", "120", "--seed", "2",
                 "--out", str(root / "run"), "--record", str(root / "rec"), *CAMERA])
    assert code == 0
    return root


def test_the_bag_holds_what_the_agent_sensed(recorded):
    stream = open_stream(recorded / "rec")
    assert stream.summary["frames_read"] == 121 and stream.summary["encoding"] == "32FC1"
    f = 48 / np.tan(np.radians(35))
    camera = stream.camera
    assert (camera.width, camera.height) == (96, 72)
    assert np.allclose([camera.fx, camera.fy, camera.cx, camera.cy], [f, f, 47.5, 35.5])
    assert stream.meta["source"]["camera"]["hfov_deg"] == 70.0 and stream.meta["mapper"]["pose_mode"] == "scanmatch"
    with open(next((recorded / "rec").glob("*.mcap")), "rb") as fh:
        actions = [m.data for _, c, _, m in make_reader(fh, decoder_factories=[DecoderFactory()])
                   .iter_decoded_messages(topics=["/symnav/action"])]
    assert len(actions) == 120 and set(actions) <= {0, 1, 2}


def test_replay_maps_the_bag_into_the_agents_own_map_exactly(recorded, capsys):
    out = recorded / "replayed"
    assert main(["replay", str(recorded / "rec"), "--out", str(out)]) == 0
    metrics = json.loads((recorded / "run" / "metrics.json").read_text())
    result = json.loads((out / "replay.json").read_text())
    assert result["frames"] == 121 and result["recorded_map_explored_m2"] == metrics["map_explored_m2"] > 5.0
    assert result["explored_m2"] == metrics["map_explored_m2"] and result["explored_difference"] == 0.0
    poses = np.loadtxt(out / "poses.csv", delimiter=",", skiprows=1)
    assert poses.shape == (121, 5) and np.array_equal(poses[:, 0], np.arange(121))
    assert np.allclose(poses[0, 2:], 0.0) and np.hypot(*poses[-1, 2:4]) > 0.5
    scene = load_rosmap(out / "map.yaml")
    free_m2 = (~scene.obstacle).sum() * 0.05**2  # the explored cells less the mapped obstacles
    assert 0.7 * result["explored_m2"] < free_m2 < result["explored_m2"]
    assert (out / "map.png").stat().st_size > 1000
    assert "121 frames (scanmatch): " in (printed := capsys.readouterr().out)
    assert "m2 marked explored on the agent's map; the recorded run's agent marked" in printed


def test_explores_mcap_holds_the_goals_the_map_and_the_path(recorded):
    topics = {}
    with open(recorded / "run" / "run.mcap", "rb") as fh:
        for _, channel, _, msg in make_reader(fh, decoder_factories=[DecoderFactory()]).iter_decoded_messages():
            topics.setdefault(channel.topic, []).append(msg)
    assert len(topics["/symnav/goal"]) >= 2 and topics["/symnav/goal"][0].header.frame_id == "map"
    assert len(topics["/tf"]) == 121 and len(topics["/symnav/path"][0].poses) == 121
    assert len(topics["/map"]) == 121 // 25 + 2


@pytest.fixture(scope="module")
def npz(recorded, tmp_path_factory):
    """The bag's frames as an older recording.npz."""
    stream = open_stream(recorded / "rec")
    frames = list(stream.frames)
    folder = tmp_path_factory.mktemp("npz")
    Recording(np.array([f[2] for f in frames]), np.array([f[3] for f in frames]),
              np.array([f[1] for f in frames]) * 1e-9, stream.camera, np.full(len(frames), -1, dtype=np.int8),
              stream.meta).save(folder)
    return folder


def test_an_older_recording_npz_replays_into_the_same_map(recorded, npz, tmp_path):
    metrics = json.loads((recorded / "run" / "metrics.json").read_text())
    assert main(["replay", str(npz), "--out", str(tmp_path / "out")]) == 0
    result = json.loads((tmp_path / "out" / "replay.json").read_text())
    assert result["format"] == "recording.npz" and result["explored_m2"] == metrics["map_explored_m2"]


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
        ("no recording", "holds no bag (no metadata.yaml, no .mcap file) and no recording.npz"),
    ],
)
def test_bad_recording_is_one_sentence_and_writes_nothing(npz, tmp_path, case, words, capsys):
    bad = tmp_path / "bad"
    bad.mkdir()
    if case != "no recording":
        with np.load(npz / "recording.npz") as archive:
            arrays = {key: archive[key].copy() for key in archive.files}
        spoil(arrays, case)
        np.savez_compressed(bad / "recording.npz", **arrays)
    out = tmp_path / "out"
    assert main(["replay", str(bad), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("error: ") and "\n" not in err and words in err
    assert not out.exists()
