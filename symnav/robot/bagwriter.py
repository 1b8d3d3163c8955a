"""Recording a robot's stream as a ROS 2 bag (MCAP), frame by frame as it comes (docs/robot.md, "Recording a
bag").

:class:`BagRecorder` takes what an :class:`~symnav.robot.ExplorationAgent` senses (its ``recorder``) and writes
the messages a robot publishes, through the rosbag2 writer of ``rosbags`` into ``DIR/DIR.mcap``: zstd-compressed
chunks of about 1 MB, each written out when it fills, so the memory it holds stays the same however long the run.
Its ``metadata.yaml`` and the MCAP footer are written at :meth:`BagRecorder.close`; a process killed before
leaves the chunks written so far, which ``symnav replay`` recovers (:mod:`symnav.robot.bagreader`).

Every frame is one time stamp (wall clock, nanoseconds, strictly increasing) on ``/camera/depth/image_rect_raw``
(``32FC1`` or ``16UC1``), ``/camera/depth/camera_info`` and ``/odom`` (the odometry integrated from the start
pose); ``/tf_static`` holds ``base_link`` -> ``camera_depth_optical_frame`` and ``/symnav/meta`` the mapper
settings and the camera's range, both once at the first frame; the action taken after a frame goes on
``/symnav/action`` (``std_msgs/msg/UInt8``, the :class:`~symnav.sim.Action` code) at that frame's stamp.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np
from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.rosbag2.enums import CompressionFormat, CompressionMode

import symnav.robot.rosmsg as rosmsg
from symnav.errors import SymnavError
from symnav.sim import CameraConfig
from symnav.sim.motion import compose

TOPICS = (
    (rosmsg.TF_STATIC_TOPIC, rosmsg.TF),
    (rosmsg.META_TOPIC, rosmsg.STRING),
    (rosmsg.DEPTH_TOPIC, rosmsg.IMAGE),
    (rosmsg.INFO_TOPIC, rosmsg.CAMERA_INFO),
    (rosmsg.ODOM_TOPIC, rosmsg.ODOMETRY),
    (rosmsg.ACTION_TOPIC, rosmsg.ACTION),
)
META_KEY = "symnav"  # metadata.yaml's custom_data key of the run's description (JSON)
_UNSET = QosTime(0, 0)  # rmw's default: no deadline, lifespan or liveliness lease
#: /tf_static is latched (transient local, as tf2's static broadcaster offers it), so that ``ros2 bag play`` hands it
#: to subscribers that join late, RViz among them; the other topics take the player's default
LATCHED = (Qos(QosHistory.KEEP_LAST, 1, QosReliability.RELIABLE, QosDurability.TRANSIENT_LOCAL, _UNSET, _UNSET,
               QosLiveliness.AUTOMATIC, _UNSET, False),)


def check_new_bag_dir(path: Path) -> None:
    """Refuse a bag folder that holds files already (another recording, or anything else)."""
    if path.exists() and (not path.is_dir() or any(path.iterdir())):
        raise SymnavError(
            f"recording folder '{path}' exists and is not empty (another recording?); record into a new folder, "
            "or delete that one first."
        )


class BagRecorder:
    """Streams one episode of a robot's frames, odometry and actions into the ROS 2 bag folder ``path``."""

    def __init__(self, path: str | Path, camera: CameraConfig, *, encoding: str = "32FC1",
                 meta: dict | None = None):
        if encoding not in rosmsg.DEPTH_ENCODINGS:
            raise SymnavError(f"depth encoding '{encoding}' cannot be recorded; use one of "
                              f"{', '.join(rosmsg.DEPTH_ENCODINGS)}.")
        self.path = Path(path)
        check_new_bag_dir(self.path)
        self.camera = camera
        self.encoding = encoding
        self.meta = dict(meta or {})
        self.frames = 0
        self.stamp_ns = 0  # of the last frame
        self._writer: Writer | None = None
        self._connections: dict[str, object] = {}
        self._odom_pose = np.zeros(3)

    def reset(self) -> None:
        """The start of the episode (:meth:`~symnav.robot.ExplorationAgent.reset`): one bag holds one episode."""
        if self.frames:
            raise SymnavError(
                f"bag '{self.path}' holds an episode already; close it and record the next episode into a new "
                "BagRecorder."
            )

    def _open(self) -> None:
        if self.path.is_dir():
            self.path.rmdir()  # empty (checked): the writer makes the folder itself
        self.path.parent.mkdir(parents=True, exist_ok=True)
        writer = Writer(self.path, version=Writer.VERSION_LATEST, storage_plugin=StoragePlugin.MCAP)
        writer.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
        writer.open()
        self._writer = writer
        self._connections = {
            topic: writer.add_connection(topic, msgtype, typestore=rosmsg.TYPESTORE,
                                         offered_qos_profiles=LATCHED if topic == rosmsg.TF_STATIC_TOPIC else ())
            for topic, msgtype in TOPICS}

    def _write(self, topic: str, msg, ns: int) -> None:
        connection = self._connections[topic]
        self._writer.write(connection, ns, rosmsg.serialize(msg, connection.msgtype))

    def add_frame(self, depth_m: np.ndarray, odometry: np.ndarray) -> None:
        """One frame and the body-frame motion since the previous one (ignored at the first frame)."""
        ns = max(time.time_ns(), self.stamp_ns + 1)
        if self._writer is None:
            self._open()
            mount = rosmsg.transform(ns, *rosmsg.level_camera(self.camera.height_m))
            self._write(rosmsg.TF_STATIC_TOPIC, rosmsg.tf_message([mount]), ns)
            meta = {**self.meta, "max_depth_m": self.camera.max_depth_m}
            self._write(rosmsg.META_TOPIC, rosmsg.T[rosmsg.STRING](data=json.dumps(meta)), ns)
        else:
            self._odom_pose = compose(self._odom_pose, odometry)
        self._write(rosmsg.DEPTH_TOPIC, rosmsg.depth_image(ns, depth_m, self.encoding), ns)
        self._write(rosmsg.INFO_TOPIC, rosmsg.camera_info(ns, self.camera), ns)
        self._write(rosmsg.ODOM_TOPIC, rosmsg.odometry(ns, self._odom_pose), ns)
        self.frames += 1
        self.stamp_ns = ns

    @property
    def odom_pose(self) -> np.ndarray:
        """The odometry's pose (x, y, theta) at the last frame, in the ``odom`` frame (the start pose)."""
        return self._odom_pose.copy()

    def add_action(self, action: int) -> None:
        """The action taken after the last frame."""
        if self._writer is not None:
            self._write(rosmsg.ACTION_TOPIC, rosmsg.T[rosmsg.ACTION](data=int(action)), self.stamp_ns)

    def close(self, meta: dict | None = None) -> Path:
        """Write the footer and ``metadata.yaml`` (with ``meta``, JSON, under ``custom_data: symnav``)."""
        if self._writer is None:
            raise SymnavError(f"bag '{self.path}' holds no frame; run at least the episode's first frame before "
                              "closing it.")
        self._writer.set_custom_data(META_KEY, json.dumps({**self.meta, **(meta or {})}))
        self._writer.close()
        self._writer = None
        return self.path
