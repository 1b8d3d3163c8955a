"""symnav's bag recorder: what it writes is read by ``mcap`` + ``mcap-ros2-support`` field for field as ROS 2
defines the messages, a bag written by ``mcap-ros2-support`` replays in symnav, and a recording process killed
mid-run leaves a bag whose complete chunks replay."""

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from conftest import CAMERA, PERIOD_NS, ROS2_MSGS, T0_NS, fields, poses, schemas_of
from mcap.reader import make_reader
from mcap.records import Chunk, Message
from mcap.stream_reader import StreamReader, breakup_chunk
from mcap_ros2.decoder import DecoderFactory
from mcap_ros2.writer import Writer as Ros2Writer
from rosbags.rosbag2 import Reader as RosbagsReader

from symnav.cli import main
from symnav.errors import SymnavError
from symnav.eval.replay import replay
from symnav.robot import BagRecorder, rosmsg
from symnav.robot.bagstream import BagOptions


def test_the_bags_message_definitions_are_ros2s_field_for_field(live):
    written = fields(schemas_of(next(live.bag.glob("*.mcap"))))
    standard = fields(ROS2_MSGS)
    for typename in written:
        assert written[typename] == standard[typename], typename
    assert {"sensor_msgs/msg/Image", "sensor_msgs/msg/CameraInfo", "nav_msgs/msg/Odometry",
            "tf2_msgs/msg/TFMessage", "std_msgs/msg/UInt8"} <= set(written)


def test_mcap_ros2_reads_every_message_symnav_recorded(live):
    topics, images, odom = {}, [], []
    with open(next(live.bag.glob("*.mcap")), "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for schema, channel, _, msg in reader.iter_decoded_messages():
            topics[channel.topic] = schema.name
            if channel.topic == rosmsg.DEPTH_TOPIC:
                assert msg.encoding == "32FC1" and msg.header.frame_id == "camera_depth_optical_frame"
                images.append(np.frombuffer(bytes(msg.data), dtype="<f4").reshape(msg.height, msg.width))
            elif channel.topic == rosmsg.ODOM_TOPIC:
                assert (msg.header.frame_id, msg.child_frame_id) == ("odom", "base_link")
                odom.append((msg.pose.pose.position.x, msg.pose.pose.position.y))
            elif channel.topic == rosmsg.TF_STATIC_TOPIC:
                (t,) = msg.transforms
                assert (t.header.frame_id, t.child_frame_id) == ("base_link", "camera_depth_optical_frame")
                assert t.transform.translation.z == CAMERA.height_m
            elif channel.topic == rosmsg.INFO_TOPIC:
                fx, fy, cx, cy = CAMERA.intrinsics()
                assert list(msg.k) == [fx, 0, cx, 0, fy, cy, 0, 0, 1]
            elif channel.topic == rosmsg.ACTION_TOPIC:
                assert msg.data in (0, 1, 2)
    assert topics == {rosmsg.DEPTH_TOPIC: rosmsg.IMAGE, rosmsg.INFO_TOPIC: rosmsg.CAMERA_INFO,
                      rosmsg.ODOM_TOPIC: rosmsg.ODOMETRY, rosmsg.TF_STATIC_TOPIC: rosmsg.TF,
                      rosmsg.ACTION_TOPIC: rosmsg.ACTION, rosmsg.META_TOPIC: rosmsg.STRING}
    assert len(images) == len(live.depth) and all(np.array_equal(a, b) for a, b in zip(images, live.depth, strict=True))
    expected = [tuple(p[:2]) for p in poses(live.odometry)]
    assert np.allclose(odom, expected, atol=1e-12)


def test_a_bag_written_by_mcap_ros2_replays_in_symnav(live, tmp_path):
    """The other library's encoder, fed plain dicts and the ROS 2 definitions: rosbags reads it back, and so does
    symnav (mcap's stream reader, rosbags' decoder)."""
    path = tmp_path / "robot.mcap"

    def msgdef(name):  # the type's own definition, then every other one of ROS2_MSGS (what it uses among them)
        others = [f"{'=' * 80}\nMSG: {n.replace('/msg/', '/')}\n{ROS2_MSGS[n]}" for n in ROS2_MSGS if n != name]
        return "\n".join([ROS2_MSGS[name], *others])

    def head(ns, frame):
        return {"stamp": {"sec": ns // 10**9, "nanosec": ns % 10**9}, "frame_id": frame}

    fx, fy, cx, cy = CAMERA.intrinsics()
    with open(path, "wb") as f:
        w = Ros2Writer(f)
        s = {n: w.register_msgdef(n, msgdef(n)) for n in (rosmsg.IMAGE, rosmsg.CAMERA_INFO, rosmsg.ODOMETRY, rosmsg.TF)}
        mount = {"header": head(T0_NS, "base_link"), "child_frame_id": "camera_depth_optical_frame",
                 "transform": {"translation": {"x": 0.0, "y": 0.0, "z": 0.8},
                               "rotation": dict(zip("xyzw", rosmsg.OPTICAL_ROTATION, strict=True))}}
        w.write_message("/tf_static", s[rosmsg.TF], {"transforms": [mount]}, log_time=T0_NS)
        for k, (depth, pose) in enumerate(zip(live.depth, poses(live.odometry), strict=True)):
            ns = T0_NS + k * PERIOD_NS
            frame = "camera_depth_optical_frame"
            w.write_message("/camera/depth/image_rect_raw", s[rosmsg.IMAGE], {
                "header": head(ns, frame), "height": 72, "width": 96, "encoding": "32FC1", "is_bigendian": 0,
                "step": 96 * 4, "data": depth.astype("<f4").tobytes()}, log_time=ns)
            w.write_message("/camera/depth/camera_info", s[rosmsg.CAMERA_INFO], {
                "header": head(ns, frame), "height": 72, "width": 96, "distortion_model": "plumb_bob",
                "d": [0.0] * 5, "k": [fx, 0, cx, 0, fy, cy, 0, 0, 1], "r": [1.0, 0, 0, 0, 1, 0, 0, 0, 1],
                "p": [fx, 0, cx, 0, 0, fy, cy, 0, 0, 0, 1, 0]}, log_time=ns)
            q = rosmsg.yaw_quaternion(pose[2])
            w.write_message("/odom", s[rosmsg.ODOMETRY], {
                "header": head(ns, "odom"), "child_frame_id": "base_link",
                "pose": {"pose": {"position": {"x": pose[0], "y": pose[1], "z": 0.0},
                                  "orientation": {"x": 0.0, "y": 0.0, "z": q.z, "w": q.w}}}}, log_time=ns)
        w.finish()
    with RosbagsReader(path) as reader:  # rosbags' own reader, message by message
        images = [rosmsg.deserialize(data, c.msgtype) for c, _, data in reader.messages()
                  if c.topic == "/camera/depth/image_rect_raw"]
    assert all(np.array_equal(rosmsg.image_depth_m(m, "depth"), d) for m, d in zip(images, live.depth, strict=True))
    result = replay(path, tmp_path / "out", bag=BagOptions(max_depth_m=6.0))
    assert result["frames"] == len(live.depth) and result["explored_m2"] == live.explored_m2


def test_rosbags_reads_symnavs_bag_with_tf_static_latched(live):
    with RosbagsReader(live.bag) as reader:
        qos = {c.topic: c.ext.offered_qos_profiles for c in reader.connections}
        assert reader.message_count == 1 + 1 + 4 * len(live.depth) - 1  # tf_static, meta, 3 per frame + actions
    assert [q.durability.name for q in qos[rosmsg.TF_STATIC_TOPIC]] == ["TRANSIENT_LOCAL"]


def test_a_folder_with_a_recording_is_refused_and_one_bag_holds_one_episode(live, tmp_path):
    with pytest.raises(SymnavError, match="exists and is not empty"):
        BagRecorder(live.bag, CAMERA)
    recorder = BagRecorder(tmp_path / "bag", CAMERA)
    recorder.reset()
    recorder.add_frame(live.depth[0], np.zeros(3))
    with pytest.raises(SymnavError, match="holds an episode already"):
        recorder.reset()


def test_explore_record_onto_another_recording_is_refused_with_nothing_written(live, tmp_path, capsys):
    before = sorted(p.stat().st_mtime_ns for p in live.bag.iterdir())
    out = tmp_path / "run"
    assert main(["explore", "--steps", "3", "--out", str(out), "--record", str(live.bag)]) == 2
    assert "holds files that no symnav run wrote there" in capsys.readouterr().err
    assert not out.exists() and sorted(p.stat().st_mtime_ns for p in live.bag.iterdir()) == before
    assert main(["explore", "--steps", "3", "--out", str(out), "--record", str(out)]) == 2
    assert "is the output folder" in capsys.readouterr().err and not out.exists()


CHILD = """
import sys, time
import numpy as np
from symnav.robot import BagRecorder
from symnav.sim import CameraConfig
frames = np.load(sys.argv[2])
recorder = BagRecorder(sys.argv[1], CameraConfig(**eval(sys.argv[3])), meta={"mapper": {}})
recorder.reset()
for k in range(len(frames["depth"])):
    recorder.add_frame(frames["depth"][k], frames["odometry"][k])
    recorder.add_action(0)
    print(k + 1, flush=True)
    time.sleep(0.004)
time.sleep(600)  # never closes: killed first
"""


def frames_in_complete_chunks(path) -> int:
    """Depth messages in the chunks that reached the file whole (mcap's own chunk parser)."""
    channels, count = {}, 0
    with open(path, "rb") as f:
        try:
            for record in StreamReader(f, emit_chunks=True).records:
                inner = breakup_chunk(record) if isinstance(record, Chunk) else [record]
                for r in inner:
                    if hasattr(r, "topic"):
                        channels[r.id] = r.topic
                    elif isinstance(r, Message) and channels.get(r.channel_id) == rosmsg.DEPTH_TOPIC:
                        count += 1
        except Exception:  # the cut
            pass
    return count


def test_a_recording_killed_mid_run_replays_every_frame_of_its_complete_chunks(live, tmp_path, capsys):
    frames = tmp_path / "frames.npz"
    np.savez(frames, depth=np.array(live.depth * 3), odometry=np.array(live.odometry * 3))  # 483 frames
    bag = tmp_path / "killed"
    camera = repr({k: getattr(CAMERA, k) for k in ("width", "height", "hfov_deg", "height_m", "max_depth_m")})
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    child = subprocess.Popen([sys.executable, "-c", CHILD, str(bag), str(frames), camera], stdout=subprocess.PIPE,
                             text=True, env=env)
    written = 0
    deadline = time.monotonic() + 120
    while written < 250 and time.monotonic() < deadline:
        written = int(child.stdout.readline() or written)
    child.send_signal(signal.SIGKILL)
    child.wait()
    assert child.returncode == -signal.SIGKILL and written >= 250
    written = int(([str(written)] + child.stdout.read().split())[-1])  # the frames it had written when killed
    assert not (bag / "metadata.yaml").exists()
    whole = frames_in_complete_chunks(next(bag.glob("*.mcap")))
    assert 100 <= whole <= written
    out = tmp_path / "out"
    assert main(["replay", str(bag), "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    result = json.loads((out / "replay.json").read_text())
    # every depth frame of the complete chunks is read; the last may lack its odometry message, which the recorder
    # writes after the frame and so may lie in the chunk that the kill cut (it is then skipped, and counted)
    skipped = sum(result["frames_skipped"].values())
    assert result["finished"] is False and result["frames_read"] == whole and skipped <= 1
    assert result["frames"] == whole - skipped
    assert f"recovered {whole} depth frames" in printed
    assert len(np.loadtxt(out / "poses.csv", delimiter=",", skiprows=1)) == whole - skipped
