"""A live run of the agent on the simulator's frames, recorded as a ROS 2 bag by symnav, the same frames written
as a robot's bag by ``rosbags`` itself, and the ROS 2 message definitions to check bags against: the fixtures
and helpers of the bag tests."""

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import get_types_from_msg

from symnav.robot import BagRecorder, ExplorationAgent, rosmsg
from symnav.sim import CameraConfig, SimConfig, Simulator
from symnav.sim.motion import compose
from symnav.world import episodes, load_scene

CAMERA = CameraConfig(width=96, height=72, hfov_deg=70, height_m=0.8, max_depth_m=6.0)
STEPS = 160
T0_NS = 1_700_000_000_000_000_000
PERIOD_NS = 100_000_000  # 10 Hz


#: The ROS 2 definitions (common_interfaces, rcl_interfaces), comments left out: the standard to match.
ROS2_MSGS = {
    "sensor_msgs/msg/Image": "std_msgs/Header header\nuint32 height\nuint32 width\nstring encoding\n"
                             "uint8 is_bigendian\nuint32 step\nuint8[] data",
    "sensor_msgs/msg/CameraInfo": "std_msgs/Header header\nuint32 height\nuint32 width\nstring distortion_model\n"
                                  "float64[] d\nfloat64[9] k\nfloat64[9] r\nfloat64[12] p\nuint32 binning_x\n"
                                  "uint32 binning_y\nRegionOfInterest roi",
    "sensor_msgs/msg/RegionOfInterest": "uint32 x_offset\nuint32 y_offset\nuint32 height\nuint32 width\n"
                                        "bool do_rectify",
    "nav_msgs/msg/Odometry": "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/PoseWithCovariance pose\n"
                             "geometry_msgs/TwistWithCovariance twist",
    "geometry_msgs/msg/PoseWithCovariance": "Pose pose\nfloat64[36] covariance",
    "geometry_msgs/msg/TwistWithCovariance": "Twist twist\nfloat64[36] covariance",
    "geometry_msgs/msg/Pose": "Point position\nQuaternion orientation",
    "geometry_msgs/msg/Twist": "Vector3 linear\nVector3 angular",
    "geometry_msgs/msg/Point": "float64 x\nfloat64 y\nfloat64 z",
    "geometry_msgs/msg/Vector3": "float64 x\nfloat64 y\nfloat64 z",
    "geometry_msgs/msg/Quaternion": "float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1",
    "tf2_msgs/msg/TFMessage": "geometry_msgs/TransformStamped[] transforms",
    "geometry_msgs/msg/TransformStamped": "std_msgs/Header header\nstring child_frame_id\nTransform transform",
    "geometry_msgs/msg/Transform": "Vector3 translation\nQuaternion rotation",
    "std_msgs/msg/Header": "builtin_interfaces/Time stamp\nstring frame_id",
    "builtin_interfaces/msg/Time": "int32 sec\nuint32 nanosec",
    "std_msgs/msg/UInt8": "uint8 data",
    "std_msgs/msg/String": "string data",
    "nav_msgs/msg/OccupancyGrid": "std_msgs/Header header\nMapMetaData info\nint8[] data",
    "nav_msgs/msg/MapMetaData": "builtin_interfaces/Time map_load_time\nfloat32 resolution\nuint32 width\n"
                                "uint32 height\ngeometry_msgs/Pose origin",
    "nav_msgs/msg/Path": "std_msgs/Header header\ngeometry_msgs/PoseStamped[] poses",
    "geometry_msgs/msg/PoseStamped": "std_msgs/Header header\nPose pose",
}


def fields(definitions: dict) -> dict:
    """type -> [(field name, field type)] with type names normalised, from .msg texts."""
    out = {}
    for name, text in definitions.items():
        for typename, (_, fieldlist) in get_types_from_msg(text, name).items():
            out[typename] = [(f, repr(t)) for f, t in fieldlist]
    return out


def schemas_of(path) -> dict:
    """The message definitions the bag's MCAP schemas carry, each split into its types."""
    texts = {}
    with open(path, "rb") as f:
        for schema in make_reader(f).get_summary().schemas.values():
            for block in schema.data.decode().split("=" * 80 + "\n"):
                head, _, body = block.partition("\n")
                if head.startswith("MSG: "):
                    texts[head[5:].replace("/", "/msg/", 1)] = body.strip()
                else:
                    texts[schema.name] = block.strip()
    return texts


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
                      odom_shift_ns=0, odom_from=0, footprint_m=None, extra=None, camera=CAMERA) -> Path:
    """The live run's frames as a robot's bag written by rosbags: depth at 10 Hz, CameraInfo, odometry,
    /tf_static base_link -> camera_link -> camera_depth_optical_frame (robot_state_publisher's chain), or with
    ``footprint_m`` odometry of base_footprint, base_link that high above it."""
    ts = rosmsg.TYPESTORE
    with Writer(path, version=Writer.VERSION_LATEST, storage_plugin=storage) as writer:
        conns = {topic: writer.add_connection(topic, msgtype, typestore=ts) for topic, msgtype in [
            ("/tf_static", rosmsg.TF), ("/camera/depth/image_rect_raw", rosmsg.IMAGE),
            ("/camera/depth/camera_info", rosmsg.CAMERA_INFO), ("/odom", rosmsg.ODOMETRY), *(extra or {}).keys()]}

        def put(topic, msg, ns):
            writer.write(conns[topic], ns, ts.serialize_cdr(msg, conns[topic].msgtype))

        if tf_static:
            lift = footprint_m or 0.0
            links = [rosmsg.transform(T0_NS, "base_link", "camera_link", (mount[0], mount[1], camera.height_m - lift),
                                      (0.0, 0.0, 0.0, 1.0)),
                     rosmsg.transform(T0_NS, "camera_link", "camera_depth_optical_frame", (0.0, 0.0, 0.0),
                                      mount_quaternion)]
            if footprint_m is not None:
                links.append(rosmsg.transform(T0_NS, "base_footprint", "base_link", (0.0, 0.0, lift), (0, 0, 0, 1)))
            put("/tf_static", rosmsg.tf_message(links), T0_NS)
        for k, (depth, pose) in enumerate(zip(run.depth, poses(run.odometry, mount), strict=True)):
            ns = T0_NS + k * PERIOD_NS
            put("/camera/depth/image_rect_raw", rosmsg.depth_image(ns, depth, encoding), ns)
            put("/camera/depth/camera_info", rosmsg.camera_info(ns, camera), ns)
            if k >= odom_from:
                child = "base_link" if footprint_m is None else "base_footprint"
                put("/odom", rosmsg.odometry(ns + odom_shift_ns, pose, child=child), ns + odom_shift_ns)
            for (topic, _), make in (extra or {}).items():
                put(topic, make(ns, depth), ns)
    return path
