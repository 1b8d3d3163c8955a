"""Replaying ROS 2 bags that ``rosbags`` wrote from the simulator's frames, as a robot's would be: 32FC1 gives the
live run's map exactly, 16UC1 within its millimetre bound, sqlite3 as MCAP; the camera's mounting comes from
/tf_static; every bad bag is one sentence with nothing written."""

import json

import numpy as np
import pytest
from conftest import CAMERA, PERIOD_NS, write_rosbags_bag
from rosbags.rosbag2 import Reader, StoragePlugin, Writer
from scipy.spatial.transform import Rotation

from symnav.cli import main
from symnav.errors import SymnavError
from symnav.eval.replay import replay
from symnav.robot import rosmsg
from symnav.robot.bagstream import BagOptions, open_bag_stream

RANGE = BagOptions(max_depth_m=6.0)  # a robot's bag does not carry the camera's range


def test_a_32fc1_bag_written_by_rosbags_replays_into_the_live_map_exactly(live, tmp_path):
    bag = write_rosbags_bag(tmp_path / "robot", live)
    result = replay(bag, tmp_path / "out", bag=RANGE)
    assert result["frames"] == len(live.depth) and result["frames_skipped"] == {}
    assert result["explored_m2"] == live.explored_m2 > 3.0
    assert np.allclose(result["final_pose"], live.final_pose, atol=1e-9)
    assert result["mounting"]["from"] == "base_link -> camera_link -> camera_depth_optical_frame"
    assert result["mounting"]["height_m"] == pytest.approx(0.8)


def test_symnavs_own_recording_replays_into_the_live_map_exactly(live, tmp_path):
    result = replay(live.bag, tmp_path / "out")
    assert result["frames"] == len(live.depth) and result["finished"] is True
    assert result["explored_m2"] == result["recorded_map_explored_m2"] == live.explored_m2
    assert result["max_depth_m"] == 6.0  # from /symnav/meta


#: 16UC1 rounds each reading to the nearest millimetre: a point moves at most 0.5 mm along its ray; the few cells
#: whose edge lies that close to a point may change, so the explored area may differ by at most 1%.
MILLIMETRE_BOUND = 0.01


def test_a_16uc1_bag_replays_within_the_millimetre_bound(live, tmp_path):
    bag = write_rosbags_bag(tmp_path / "robot", live, encoding="16UC1")
    result = replay(bag, tmp_path / "out", bag=RANGE)
    assert result["encoding"] == "16UC1" and result["frames"] == len(live.depth)
    assert abs(result["explored_m2"] - live.explored_m2) <= MILLIMETRE_BOUND * live.explored_m2
    stream = open_bag_stream(bag, RANGE)
    first = next(stream.frames())[2]
    valid = (live.depth[0] > 0) & (live.depth[0] < 6.0)
    assert np.abs(first - live.depth[0])[valid].max() <= 0.0005 + 1e-6


def test_frames_that_see_nothing_within_the_range_are_mapped_as_no_reading(live, tmp_path):
    bag = write_rosbags_bag(tmp_path / "robot", live)
    near = replay(bag, tmp_path / "near", bag=BagOptions(max_depth_m=1.0))  # most frames: walls beyond 1 m
    assert near["frames"] == len(live.depth) and 0 < near["explored_m2"] < live.explored_m2


def test_a_sqlite3_bag_replays_as_the_mcap_one(live, tmp_path):
    bag = write_rosbags_bag(tmp_path / "robot", live, storage=StoragePlugin.SQLITE3)
    result = replay(bag, tmp_path / "out", bag=RANGE)
    assert result["storage"] == "sqlite3" and result["explored_m2"] == live.explored_m2


def test_a_camera_ahead_of_the_base_is_carried_by_its_offset(live, tmp_path):
    bag = write_rosbags_bag(tmp_path / "robot", live, mount=(0.2, -0.05, 0.0))
    result = replay(bag, tmp_path / "out", bag=RANGE)
    mounting = result["mounting"]
    assert mounting["forward_m"] == pytest.approx(0.2) and mounting["left_m"] == pytest.approx(-0.05)
    assert abs(result["explored_m2"] - live.explored_m2) <= 0.01 * live.explored_m2  # the camera's path is the same
    poses = np.loadtxt(tmp_path / "out" / "poses.csv", delimiter=",", skiprows=1)
    assert np.allclose(poses[0, 2:], 0.0, atol=1e-9)  # base_link's start pose is the origin


def test_the_chain_starts_at_the_odometrys_child_frame(live, tmp_path):
    bag = write_rosbags_bag(tmp_path / "robot", live, footprint_m=0.3)  # base_footprint -> base_link, 0.3 m up
    result = replay(bag, tmp_path / "out", bag=RANGE)
    assert result["mounting"]["from"] == "base_footprint -> base_link -> camera_link -> camera_depth_optical_frame"
    assert result["mounting"]["height_m"] == pytest.approx(0.8) and result["explored_m2"] == live.explored_m2
    with pytest.raises(SymnavError, match="no /tf_static chain from 'odom_link'"):
        open_bag_stream(bag, BagOptions(max_depth_m=6.0, base_frame="odom_link"))


def test_odometry_is_matched_by_the_nearest_stamp_within_the_tolerance(live, tmp_path):
    bag = write_rosbags_bag(tmp_path / "robot", live, odom_shift_ns=15_000_000)  # 15 ms late
    assert replay(bag, tmp_path / "a", bag=RANGE)["explored_m2"] == live.explored_m2
    tight = BagOptions(max_depth_m=6.0, sync_tolerance_s=0.01)
    with pytest.raises(SymnavError, match="never overlaps the depth stream"):
        replay(bag, tmp_path / "b", bag=tight)


def test_frames_without_odometry_are_skipped_and_counted(live, tmp_path, capsys):
    bag = write_rosbags_bag(tmp_path / "robot", live, odom_from=10)  # the odometry starts at the 11th frame
    assert main(["replay", str(bag), "--out", str(tmp_path / "out"), "--max-depth", "6"]) == 0
    assert f", {len(live.depth) - 10} frames, 10 skipped (no odometry within 20 ms)" in capsys.readouterr().out
    result = json.loads((tmp_path / "out" / "replay.json").read_text())
    assert result["frames_read"] == len(live.depth) and result["frames_used"] == len(live.depth) - 10
    assert result["frames_skipped"] == {"no odometry within 20 ms": 10}
    poses = np.loadtxt(tmp_path / "out" / "poses.csv", delimiter=",", skiprows=1)
    assert poses[0, 0] == 10 and np.allclose(poses[0, 2:], 0.0)  # the first frame used is the start pose


def test_the_intrinsics_are_the_rectified_images(live, tmp_path):
    """CameraInfo's p holds the rectified image's intrinsics and k the raw image's: a driver whose raw lens
    differs (k) replays as the live run; one that leaves p zero gives k."""
    bag = write_rosbags_bag(tmp_path / "robot", live)
    out = tmp_path / "raw-k"
    with Reader(bag) as r, Writer(out, version=9, storage_plugin=StoragePlugin.MCAP) as w:
        conns = {c.id: w.add_connection(c.topic, c.msgtype, typestore=rosmsg.TYPESTORE) for c in r.connections}
        for c, ns, data in r.messages():
            if c.msgtype == rosmsg.CAMERA_INFO:
                msg = rosmsg.deserialize(data, c.msgtype)
                msg.k = msg.k * np.array([1.1, 1, 1.1, 1, 1.1, 1.1, 1, 1, 1])  # the raw image: another lens
                data = rosmsg.serialize(msg, c.msgtype)
            w.write(conns[c.id], ns, data)
    assert replay(out, tmp_path / "out", bag=RANGE)["explored_m2"] == live.explored_m2
    info = rosmsg.camera_info(0, CAMERA)
    info.p = np.zeros(12)
    assert rosmsg.info_intrinsics(info)[2:] == CAMERA.intrinsics()


def test_a_bag_without_tf_static_takes_the_camera_height_option(live, tmp_path):
    bag = write_rosbags_bag(tmp_path / "robot", live, tf_static=False)
    with pytest.raises(SymnavError, match="with the camera_height_m option"):
        open_bag_stream(bag, RANGE)
    result = replay(bag, tmp_path / "out", bag=BagOptions(max_depth_m=6.0, camera_height_m=0.8))
    assert result["explored_m2"] == live.explored_m2 and result["mounting"]["from"] == "the camera_height_m option"


def test_the_topic_options_name_one_of_two_candidates(live, tmp_path, capsys):
    """A second camera (depth + camera_info) and a second odometry, which stands still: the options pick the
    topics, and the CameraInfo beside the named depth topic is found by its namespace."""
    def info(ns, depth):
        return rosmsg.camera_info(ns, CAMERA)

    def still(ns, depth):
        return rosmsg.odometry(ns, (0.0, 0.0, 0.0))

    bag = write_rosbags_bag(tmp_path / "robot", live, extra={
        ("/camera2/depth/image_rect_raw", rosmsg.IMAGE): _second_depth,
        ("/camera2/depth/camera_info", rosmsg.CAMERA_INFO): info,
        ("/odom_still", rosmsg.ODOMETRY): still,
    })
    args = ["replay", str(bag), "--out", str(tmp_path / "out"), "--max-depth", "6"]
    assert main([*args, "--depth-topic", "/camera2/depth/image_rect_raw"]) == 2
    assert "has 2 odometry topics (/odom, /odom_still); name the one to use with the --odom-topic option" in \
        capsys.readouterr().err
    assert main([*args, "--depth-topic", "/camera2/depth/image_rect_raw", "--odom-topic", "/odom"]) == 0
    result = json.loads((tmp_path / "out" / "replay.json").read_text())
    assert (result["depth_topic"], result["info_topic"], result["odom_topic"]) == (
        "/camera2/depth/image_rect_raw", "/camera2/depth/camera_info", "/odom")
    assert result["explored_m2"] == live.explored_m2
    named = replay(bag, tmp_path / "still", bag=BagOptions(max_depth_m=6.0, depth_topic=rosmsg.DEPTH_TOPIC,
                                                          info_topic=rosmsg.INFO_TOPIC, odom_topic="/odom_still"))
    assert named["odom_topic"] == "/odom_still" and named["explored_m2"] < live.explored_m2  # it never moved
    assert main([*args, "--depth-topic", rosmsg.DEPTH_TOPIC, "--odom-topic", "/odom", "--info-topic", "/camera/info",
                 "--force"]) == 2
    assert "has no CameraInfo topic '/camera/info'" in capsys.readouterr().err


def tilted(degrees: float, axis: str = "y") -> tuple:
    """The optical frame's rotation on a camera pitched down (about base_link's y) or rolled (about its x) by
    ``degrees``."""
    return tuple((Rotation.from_euler(axis, degrees, degrees=True) * Rotation.from_quat(rosmsg.OPTICAL_ROTATION))
                 .as_quat())


def test_a_pitched_camera_is_refused_beyond_the_tolerance(live, tmp_path):
    assert replay(write_rosbags_bag(tmp_path / "a", live, mount_quaternion=tilted(1.0)), tmp_path / "a-out",
                  bag=RANGE)["frames"] == len(live.depth)
    with pytest.raises(SymnavError, match="with a pitch of 5.0 degrees on 'base_link'"):
        open_bag_stream(write_rosbags_bag(tmp_path / "b", live, mount_quaternion=tilted(5.0)), RANGE)
    with pytest.raises(SymnavError, match="with a roll of -3.0 degrees on 'base_link'"):
        open_bag_stream(write_rosbags_bag(tmp_path / "c", live, mount_quaternion=tilted(-3.0, "x")), RANGE)


def _color(ns, depth):
    rgb = np.zeros((*depth.shape, 3), dtype=np.uint8)
    return rosmsg.T[rosmsg.IMAGE](header=rosmsg.header(ns, "camera_color_optical_frame"), height=depth.shape[0],
                                  width=depth.shape[1], encoding="rgb8", is_bigendian=0, step=3 * depth.shape[1],
                                  data=rgb.reshape(-1))


def _second_depth(ns, depth):
    return rosmsg.depth_image(ns, depth, frame_id="camera_depth_optical_frame")


def spoil(case: str, live, path):
    """A bad bag of the live run's frames."""
    if case == "no depth topic":
        with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as w:
            c = w.add_connection("/odom", rosmsg.ODOMETRY, typestore=rosmsg.TYPESTORE)
            w.write(c, 1, rosmsg.serialize(rosmsg.odometry(1, (0, 0, 0)), rosmsg.ODOMETRY))
        return path, []
    if case == "two depth topics":
        return write_rosbags_bag(path, live, extra={("/camera2/depth", rosmsg.IMAGE): _second_depth}), []
    if case == "rgb8 on the depth topic":
        return write_rosbags_bag(path, live, extra={("/camera/color/image_raw", rosmsg.IMAGE): _color}), \
            ["--depth-topic", "/camera/color/image_raw"]
    if case == "no CameraInfo":
        with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as w:
            c = w.add_connection("/camera/depth/image_rect_raw", rosmsg.IMAGE, typestore=rosmsg.TYPESTORE)
            w.write(c, 1, rosmsg.serialize(rosmsg.depth_image(1, live.depth[0]), rosmsg.IMAGE))
        return path, []
    if case == "odometry never overlaps":
        return write_rosbags_bag(path, live, odom_shift_ns=1000 * PERIOD_NS), []
    if case == "timestamps going backwards":  # the bag rewritten with the depth stamps of frames 5 and 6 swapped
        bag = write_rosbags_bag(path, live)
        out = path.parent / "backwards"
        with Reader(bag) as r, Writer(out, version=9, storage_plugin=StoragePlugin.MCAP) as w:
            conns = {c.id: w.add_connection(c.topic, c.msgtype, typestore=rosmsg.TYPESTORE) for c in r.connections}
            k = -1
            for c, ns, data in r.messages():
                if c.topic == "/camera/depth/image_rect_raw":
                    k += 1
                    msg = rosmsg.deserialize(data, c.msgtype)
                    if k in (5, 6):
                        msg.header.stamp = rosmsg.stamp(ns + (PERIOD_NS if k == 5 else -PERIOD_NS))
                    data = rosmsg.serialize(msg, c.msgtype)
                w.write(conns[c.id], ns, data)
        return out, []
    if case == "a truncated file":
        bag = write_rosbags_bag(path, live)
        mcap = next(bag.glob("*.mcap"))
        mcap.write_bytes(mcap.read_bytes()[: mcap.stat().st_size // 2])
        return bag, []
    if case == "a recording cut before its first chunk":
        bag = write_rosbags_bag(path, live)
        mcap = next(bag.glob("*.mcap"))
        mcap.write_bytes(mcap.read_bytes()[:300])
        (bag / "metadata.yaml").unlink()
        return bag, []
    if case == "sqlite3 without metadata.yaml":
        bag = write_rosbags_bag(path, live, storage=StoragePlugin.SQLITE3)
        (bag / "metadata.yaml").unlink()
        return bag, []
    if case == "a corrupt file":
        bag = write_rosbags_bag(path, live)
        mcap = next(bag.glob("*.mcap"))
        data = bytearray(mcap.read_bytes())
        data[30:430] = np.random.default_rng(0).integers(0, 256, 400, dtype=np.uint8).tobytes()  # record headers
        mcap.write_bytes(bytes(data))
        return bag, []
    raise AssertionError(case)


@pytest.mark.parametrize(
    ("case", "words"),
    [
        ("no depth topic", "has no depth topic"),
        ("two depth topics", "has 2 depth topics (/camera/depth/image_rect_raw, /camera2/depth); name the one to use "
                             "with the --depth-topic option"),
        ("rgb8 on the depth topic", "has encoding 'rgb8', which is not depth"),
        ("no CameraInfo", "has no sensor_msgs/msg/CameraInfo topic"),
        ("odometry never overlaps", "never overlaps the depth stream in time"),
        ("timestamps going backwards", "goes back in time at frame 6"),
        ("a truncated file", "is truncated"),
        ("a recording cut before its first chunk", "ends before its first complete chunk"),
        ("sqlite3 without metadata.yaml", "is sqlite3 without metadata.yaml; run `ros2 bag reindex"),
        ("a corrupt file", "is corrupt"),
    ],
)
def test_a_bad_bag_is_one_sentence_and_writes_nothing(live, tmp_path, case, words, capsys):
    bag, options = spoil(case, live, tmp_path / "bag")
    out = tmp_path / "out"
    assert main(["replay", str(bag), "--out", str(out), *options]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("error: ") and "\n" not in err and words in err
    assert not out.exists() and not list(tmp_path.glob(".run.*"))
