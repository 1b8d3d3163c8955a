"""The ROS 2 messages of a robot's stream and of symnav's results, built from and read into symnav's own
values (docs/robot.md, "ROS 2 bags").

The message types are those of ROS 2 (``sensor_msgs``, ``nav_msgs``, ``geometry_msgs``, ``tf2_msgs``,
``std_msgs``), from the type store of ``rosbags`` (its copy of the ROS 2 Jazzy definitions; a message is a
dataclass of it, serialized as CDR). Frames follow REP 103/105: ``odom`` -> ``base_link`` (x ahead, y left,
z up) -> ``camera_depth_optical_frame`` (x right, y down, z along the optical axis).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from rosbags.typesys import Stores, get_typestore

from symnav.errors import SymnavError
from symnav.sim import CameraConfig

TYPESTORE = get_typestore(Stores.ROS2_JAZZY)
T = TYPESTORE.types

IMAGE = "sensor_msgs/msg/Image"
CAMERA_INFO = "sensor_msgs/msg/CameraInfo"
ODOMETRY = "nav_msgs/msg/Odometry"
TF = "tf2_msgs/msg/TFMessage"
ACTION = "std_msgs/msg/UInt8"  # a discrete action has no standard message: its symnav.sim.Action code
STRING = "std_msgs/msg/String"
OCCUPANCY_GRID = "nav_msgs/msg/OccupancyGrid"
PATH = "nav_msgs/msg/Path"
POSE_STAMPED = "geometry_msgs/msg/PoseStamped"

DEPTH_TOPIC = "/camera/depth/image_rect_raw"
INFO_TOPIC = "/camera/depth/camera_info"
ODOM_TOPIC = "/odom"
TF_TOPIC = "/tf"
TF_STATIC_TOPIC = "/tf_static"
ACTION_TOPIC = "/symnav/action"
META_TOPIC = "/symnav/meta"  # std_msgs/String, JSON: the mapper settings and the camera's range

MAP_FRAME, ODOM_FRAME, BASE_FRAME, CAMERA_FRAME = "map", "odom", "base_link", "camera_depth_optical_frame"
#: base_link -> optical frame rotation of a level camera looking ahead, quaternion (x, y, z, w)
OPTICAL_ROTATION = (-0.5, 0.5, -0.5, 0.5)
DEPTH_ENCODINGS = ("32FC1", "16UC1")  # float metres; uint16 millimetres (0 = no reading)
MILLIMETRE_MAX = 65535


class StaticLink(NamedTuple):
    """One transform of ``/tf_static``: ``child`` in ``parent``, translation (x, y, z) metres, quaternion
    (x, y, z, w)."""

    parent: str
    child: str
    xyz: tuple[float, float, float]
    quaternion: tuple[float, float, float, float]


def level_camera(height_m: float, forward_m: float = 0.0, left_m: float = 0.0, base: str = BASE_FRAME,
                 camera: str = CAMERA_FRAME) -> StaticLink:
    """The mounting of a level camera looking ahead, ``height_m`` above ``base`` and offset (forward, left)."""
    return StaticLink(base, camera, (float(forward_m), float(left_m), float(height_m)), OPTICAL_ROTATION)


def stamp(ns: int):
    """A ``builtin_interfaces/Time`` of ``ns`` nanoseconds."""
    return T["builtin_interfaces/msg/Time"](sec=int(ns // 1_000_000_000), nanosec=int(ns % 1_000_000_000))


def stamp_ns(msg) -> int:
    """The header stamp of ``msg`` in nanoseconds."""
    return int(msg.header.stamp.sec) * 1_000_000_000 + int(msg.header.stamp.nanosec)


def header(ns: int, frame_id: str):
    return T["std_msgs/msg/Header"](stamp=stamp(ns), frame_id=frame_id)


def yaw_quaternion(theta: float):
    return T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=math.sin(theta / 2.0), w=math.cos(theta / 2.0))


def quaternion_yaw(q) -> float:
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def pose(x: float, y: float, theta: float, z: float = 0.0):
    return T["geometry_msgs/msg/Pose"](position=T["geometry_msgs/msg/Point"](x=float(x), y=float(y), z=float(z)),
                                       orientation=yaw_quaternion(float(theta)))


def transform(ns: int, parent: str, child: str, xyz, quaternion):
    """A ``geometry_msgs/TransformStamped`` of ``child`` in ``parent``."""
    v = T["geometry_msgs/msg/Vector3"](x=float(xyz[0]), y=float(xyz[1]), z=float(xyz[2]))
    q = T["geometry_msgs/msg/Quaternion"](x=float(quaternion[0]), y=float(quaternion[1]), z=float(quaternion[2]),
                                          w=float(quaternion[3]))
    return T["geometry_msgs/msg/TransformStamped"](header=header(ns, parent), child_frame_id=child,
                                                   transform=T["geometry_msgs/msg/Transform"](translation=v,
                                                                                              rotation=q))


def planar_transform(ns: int, parent: str, child: str, planar) -> object:
    """The transform of a planar pose (x, y, theta) of ``child`` in ``parent``."""
    q = yaw_quaternion(float(planar[2]))
    return transform(ns, parent, child, (planar[0], planar[1], 0.0), (q.x, q.y, q.z, q.w))


def tf_message(transforms: list):
    return T[TF](transforms=transforms)


def depth_image(ns: int, depth_m: np.ndarray, encoding: str = "32FC1", frame_id: str = CAMERA_FRAME):
    """A depth ``sensor_msgs/Image``: ``32FC1`` float metres as they are, or ``16UC1`` millimetres rounded to the
    nearest (0 where there is no reading, at most 65.535 m)."""
    h, w = depth_m.shape
    if encoding == "32FC1":
        pixels = np.ascontiguousarray(depth_m, dtype="<f4")
    elif encoding == "16UC1":
        mm = np.where(np.isfinite(depth_m) & (depth_m > 0), np.rint(np.nan_to_num(depth_m) * 1000.0), 0.0)
        pixels = np.minimum(mm, MILLIMETRE_MAX).astype("<u2")
    else:
        raise SymnavError(f"depth encoding '{encoding}' is not one symnav writes; use one of "
                          f"{', '.join(DEPTH_ENCODINGS)}.")
    return T[IMAGE](header=header(ns, frame_id), height=h, width=w, encoding=encoding, is_bigendian=0,
                    step=w * pixels.itemsize, data=pixels.reshape(-1).view(np.uint8))


def image_depth_m(msg, topic: str) -> np.ndarray:
    """The (H, W) float32 metres of a depth ``sensor_msgs/Image`` (NaN and 0: no reading)."""
    encoding = str(msg.encoding)
    if encoding not in DEPTH_ENCODINGS:
        raise SymnavError(
            f"depth topic '{topic}' has encoding '{encoding}', which is not depth; symnav reads 32FC1 (metres) or "
            "16UC1 (millimetres): name the depth topic with the depth_topic option."
        )
    dtype = np.dtype(np.float32 if encoding == "32FC1" else np.uint16).newbyteorder(">" if msg.is_bigendian else "<")
    h, w, step = int(msg.height), int(msg.width), int(msg.step)
    data = np.asarray(msg.data, dtype=np.uint8)
    if step < w * dtype.itemsize or len(data) < h * step:
        raise SymnavError(
            f"depth topic '{topic}' has an image of {w} x {h} pixels with step {step} and {len(data)} bytes, too "
            "few for its size; the bag is corrupt: record it again."
        )
    rows = data[: h * step].reshape(h, step)[:, : w * dtype.itemsize]
    pixels = np.ascontiguousarray(rows).view(dtype).reshape(h, w)
    return pixels.astype(np.float32) if encoding == "32FC1" else pixels.astype(np.float32) / np.float32(1000.0)


def camera_info(ns: int, camera: CameraConfig, frame_id: str = CAMERA_FRAME):
    """The ``sensor_msgs/CameraInfo`` of a rectified (undistorted) image of ``camera``."""
    fx, fy, cx, cy = camera.intrinsics()
    return T[CAMERA_INFO](
        header=header(ns, frame_id), height=camera.height, width=camera.width, distortion_model="plumb_bob",
        d=np.zeros(5), k=np.array([fx, 0, cx, 0, fy, cy, 0, 0, 1], dtype=np.float64),
        r=np.eye(3).reshape(-1), p=np.array([fx, 0, cx, 0, 0, fy, cy, 0, 0, 0, 1, 0], dtype=np.float64),
        binning_x=0, binning_y=0,
        roi=T["sensor_msgs/msg/RegionOfInterest"](x_offset=0, y_offset=0, height=0, width=0, do_rectify=False),
    )


def info_intrinsics(msg) -> tuple[int, int, float, float, float, float]:
    """(width, height, fx, fy, cx, cy) of the rectified image of a ``sensor_msgs/CameraInfo``: the projection
    matrix ``p`` (ROS's ``image_geometry`` convention; ``k`` is the raw image's), or ``k`` where a driver leaves ``p``
    zero."""
    p = np.asarray(msg.p, dtype=np.float64)
    if p[0] > 0 and p[5] > 0:
        return int(msg.width), int(msg.height), float(p[0]), float(p[5]), float(p[2]), float(p[6])
    k = np.asarray(msg.k, dtype=np.float64)
    return int(msg.width), int(msg.height), float(k[0]), float(k[4]), float(k[2]), float(k[5])


def odometry(ns: int, planar, frame_id: str = ODOM_FRAME, child: str = BASE_FRAME):
    """A ``nav_msgs/Odometry`` of the planar pose (x, y, theta) of ``child`` in ``frame_id`` (no twist)."""
    zero3 = T["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=0.0)
    return T[ODOMETRY](
        header=header(ns, frame_id), child_frame_id=child,
        pose=T["geometry_msgs/msg/PoseWithCovariance"](pose=pose(*planar), covariance=np.zeros(36)),
        twist=T["geometry_msgs/msg/TwistWithCovariance"](
            twist=T["geometry_msgs/msg/Twist"](linear=zero3, angular=zero3), covariance=np.zeros(36)),
    )


def odometry_pose(msg) -> tuple[float, float, float]:
    """The planar pose (x, y, theta) of a ``nav_msgs/Odometry``."""
    p = msg.pose.pose
    return float(p.position.x), float(p.position.y), quaternion_yaw(p.orientation)


def serialize(msg, typename: str) -> bytes:
    return TYPESTORE.serialize_cdr(msg, typename)


def deserialize(data: bytes, typename: str):
    return TYPESTORE.deserialize_cdr(data, typename)
