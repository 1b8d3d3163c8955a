"""A live run of the agent on the simulator's frames, recorded as a ROS 2 bag by symnav, and the same frames
written as bags by ``rosbags`` and by ``mcap`` + ``mcap-ros2-support`` themselves: the fixtures of the bag tests."""

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
from rosbags.rosbag2 import StoragePlugin, Writer

from symnav.robot import BagRecorder, ExplorationAgent, rosmsg
from symnav.sim import CameraConfig, SimConfig, Simulator
from symnav.sim.motion import compose
from symnav.world import episodes, load_scene

CAMERA = CameraConfig(width=96, height=72, hfov_deg=70, height_m=0.8, max_depth_m=6.0)
STEPS = 160
T0_NS = 1_700_000_000_000_000_000
PERIOD_NS = 100_000_000  # 10 Hz


@dataclass
class LiveRun:
    bag: Path  # recorded by symnav's BagRecorder (32FC1)
    depth: list  # the frames the agent mapped
    odometry: list  # and their odometry
    explored_m2: float  # the agent's own map at the end
    final_pose: np.ndarray


@pytest.fixture(scope="session")
def live(tmp_path_factory) -> LiveRun:
    bag = tmp_path_factory.mktemp("live") / "bag"
    recorder = BagRecorder(bag, CAMERA)
    agent = ExplorationAgent(policy="frontier", camera=CAMERA, seed=4, recorder=recorder)  # a robot's loop
    episode = episodes("procedural:small:4")[0]
    sim = Simulator(load_scene(episode.scene), SimConfig(camera=CAMERA), 4)
    obs = sim.reset(np.asarray(episode.start, dtype=np.float64))
    agent.reset()
    depth, odometry = [], []
    for _ in range(STEPS):
        depth.append(obs.depth)
        odometry.append(obs.odometry)
        obs = sim.step(agent.act(obs.depth, obs.odometry).action)
    depth.append(obs.depth)
    odometry.append(obs.odometry)
    agent.observe(obs.depth, obs.odometry)
    recorder.close({"source": {"map_explored_m2": agent.map.explored_m2}})
    return LiveRun(bag, depth, odometry, agent.map.explored_m2, agent.pose)


def poses(odometry: list, mount=(0.0, 0.0, 0.0)) -> list[np.ndarray]:
    """The odometry's base_link poses from the camera's motions (the first ignored), for a camera at ``mount``."""
    back = -np.asarray(mount)
    camera = [np.zeros(3)]
    for delta in odometry[1:]:
        camera.append(compose(camera[-1], delta))
    return [compose(compose(mount, c), back) for c in camera]


def write_rosbags_bag(path: Path, run: LiveRun, *, storage=StoragePlugin.MCAP, encoding="32FC1",
                      mount=(0.0, 0.0, 0.0), mount_quaternion=rosmsg.OPTICAL_ROTATION, tf_static=True,
                      odom_shift_ns=0, extra=None, camera=CAMERA) -> Path:
    """The live run's frames as a robot's bag written by rosbags: depth at 10 Hz, CameraInfo, odometry,
    /tf_static base_link -> camera_link -> camera_depth_optical_frame (robot_state_publisher's chain)."""
    ts = rosmsg.TYPESTORE
    with Writer(path, version=Writer.VERSION_LATEST, storage_plugin=storage) as writer:
        conns = {topic: writer.add_connection(topic, msgtype, typestore=ts) for topic, msgtype in [
            ("/tf_static", rosmsg.TF), ("/camera/depth/image_rect_raw", rosmsg.IMAGE),
            ("/camera/depth/camera_info", rosmsg.CAMERA_INFO), ("/odom", rosmsg.ODOMETRY), *(extra or {}).keys()]}

        def put(topic, msg, ns):
            writer.write(conns[topic], ns, ts.serialize_cdr(msg, conns[topic].msgtype))

        if tf_static:
            links = [rosmsg.transform(T0_NS, "base_link", "camera_link", (mount[0], mount[1], camera.height_m),
                                      (0.0, 0.0, 0.0, 1.0)),
                     rosmsg.transform(T0_NS, "camera_link", "camera_depth_optical_frame", (0.0, 0.0, 0.0),
                                      mount_quaternion)]
            put("/tf_static", rosmsg.tf_message(links), T0_NS)
        for k, (depth, pose) in enumerate(zip(run.depth, poses(run.odometry, mount), strict=True)):
            ns = T0_NS + k * PERIOD_NS
            put("/camera/depth/image_rect_raw", rosmsg.depth_image(ns, depth, encoding), ns)
            put("/camera/depth/camera_info", rosmsg.camera_info(ns, camera), ns)
            put("/odom", rosmsg.odometry(ns + odom_shift_ns, pose), ns + odom_shift_ns)
            for (topic, _), make in (extra or {}).items():
                put(topic, make(ns, depth), ns)
    return path
