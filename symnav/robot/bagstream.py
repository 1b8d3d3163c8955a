"""A ROS 2 bag as the agent's stream: which topics, what camera, which frames with which motion
(docs/robot.md, "ROS 2 bags").

:func:`open_bag_stream` reads the bag once through and checks all of it before a frame is mapped, keeping only
each message's time stamps (never an image): the depth, CameraInfo and odometry topics (found by type, or named),
the camera's intrinsics (CameraInfo) and mounting (``/tf_static``, the chain from the odometry's child frame,
``base_link`` or ``base_footprint``, to the depth image's frame), and the odometry matched to each depth frame by
header stamp: the nearest odometry message within ``sync_tolerance_s``, no interpolation.
:meth:`BagStream.frames` then reads the bag a second time and yields each matched frame in metres (readings at or
beyond the range made no reading, so that a frame that sees nothing within it is mapped as such) with the
body-frame motion of the camera since the previous matched frame: the odometry's poses of the robot carried to
the camera by its mounting offset (a camera ahead of or beside the base's centre moves on a different path when
the robot turns).
"""

from __future__ import annotations

import json
import math
from collections import defaultdict
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

import symnav.robot.rosmsg as rosmsg
from symnav.errors import SymnavError
from symnav.robot.bagreader import Bag
from symnav.robot.bagwriter import META_KEY
from symnav.sim import CameraConfig
from symnav.sim.motion import compose, relative

DEFAULT_MAX_DEPTH_M = 10.0  # CameraInfo has no range; a symnav recording names its own (/symnav/meta)
MOUNT_TOLERANCE_DEG = 2.0  # of the camera's pitch, roll and yaw against a level camera looking ahead


@dataclass
class BagOptions:
    """How to read a bag. A bad bag's sentence names the field to set ("the depth_topic option"); ``symnav
    replay`` names it by its flag instead (:data:`symnav.cli.REPLAY_FLAGS`)."""

    depth_topic: str | None = None
    info_topic: str | None = None
    odom_topic: str | None = None
    base_frame: str | None = None  # the robot's frame on the floor; default: the odometry's child frame
    camera_height_m: float | None = None  # without a /tf_static chain: the optical centre above the floor
    max_depth_m: float | None = None  # default: the recording's own, else DEFAULT_MAX_DEPTH_M
    sync_tolerance_s: float = 0.02


@dataclass
class BagStream:
    """A checked bag: its camera, mounting, mapper settings (``meta``) and matched frames (module docstring)."""

    bag: Bag
    depth_topic: str
    camera: CameraConfig
    mount: np.ndarray  # (forward, left, 0): the camera's offset from base_link
    meta: dict
    stamps_ns: np.ndarray  # of every depth frame read
    odom_index: np.ndarray  # per depth frame: its odometry message, -1 for none within the tolerance
    odom: np.ndarray  # (M, 3) base_link poses (x, y, theta) in the odometry's frame
    links: list[rosmsg.StaticLink]  # the mounting as /tf_static has it: the chain to the depth image's frame
    odom_frame: str = rosmsg.ODOM_FRAME  # the odometry's frame_id and
    odom_child: str = rosmsg.BASE_FRAME  # child_frame_id, the robot's frame it gives the pose of
    summary: dict = field(default_factory=dict)

    @property
    def frames_used(self) -> int:
        return int(np.count_nonzero(self.odom_index >= 0))

    def frames(self) -> Iterator[tuple[int, int, np.ndarray, np.ndarray, np.ndarray]]:
        """(frame index in the bag, header stamp in nanoseconds, depth metres, camera motion since the last matched
        frame, the odometry's pose of base_link)."""
        previous = None
        k = -1
        for raw in self.bag.messages({self.depth_topic}):
            k += 1
            if k >= len(self.stamps_ns):
                break
            j = int(self.odom_index[k])
            if j < 0:
                continue
            camera_pose = compose(self.odom[j], self.mount)
            delta = np.zeros(3) if previous is None else relative(previous, camera_pose)
            previous = camera_pose
            depth = rosmsg.image_depth_m(rosmsg.deserialize(raw.data, raw.msgtype), self.depth_topic)
            depth[depth >= self.camera.max_depth_m] = 0.0  # beyond the range: no reading, as the mapper takes it
            yield k, int(self.stamps_ns[k]), depth, delta, self.odom[j]


def _pick(kind: str, option: str, named: str | None, candidates: list[str], path: Path, prefer: str = "") -> str:
    """The topic of one kind: the named one, the only candidate, or the one in ``prefer``'s namespace."""
    if named is not None:
        if named not in candidates:
            raise SymnavError(f"bag '{path}' has no {kind} topic '{named}'; its {kind} topics are "
                              f"{', '.join(candidates) or 'none'}: fix the {option} option.")
        return named
    if len(candidates) == 1:
        return candidates[0]
    near = [c for c in candidates if prefer and c.rsplit("/", 1)[0] == prefer.rsplit("/", 1)[0]]
    if len(near) == 1:
        return near[0]
    raise SymnavError(f"bag '{path}' has {len(candidates)} {kind} topics ({', '.join(candidates)}); name the one "
                      f"to use with the {option} option.")


def _link(t) -> rosmsg.StaticLink:
    v, r = t.transform.translation, t.transform.rotation
    return rosmsg.StaticLink(str(t.header.frame_id), str(t.child_frame_id), (float(v.x), float(v.y), float(v.z)),
                             (float(r.x), float(r.y), float(r.z), float(r.w)))


def _matrix(link: rosmsg.StaticLink) -> np.ndarray:
    m = np.eye(4)
    m[:3, :3] = Rotation.from_quat(link.quaternion).as_matrix()
    m[:3, 3] = link.xyz
    return m


def _mounting(static: dict[str, rosmsg.StaticLink], base: str, frame: str, path: Path,
              height_option: float | None) -> tuple[float, np.ndarray, str, list[rosmsg.StaticLink]]:
    """(camera height, (forward, left, 0) offset, where they came from, the links from ``base``) of the depth
    frame ``frame``."""
    links, m, node = [], np.eye(4), frame
    while node != base and node in static and len(links) < 32:
        link = static[node]
        m = _matrix(link) @ m
        node = link.parent
        links.insert(0, link)
    if node != base:
        if height_option is None:
            raise SymnavError(
                f"bag '{path}' has no /tf_static chain from '{base}' to the depth frame '{frame}'; give the camera's "
                "height above the floor with the camera_height_m option (metres), name the chain's first frame with "
                "the base_frame option, or record /tf_static."
            )
        return height_option, np.zeros(3), "the camera_height_m option", [
            rosmsg.level_camera(height_option, base=base, camera=frame)]
    level = Rotation.from_quat(rosmsg.OPTICAL_ROTATION).as_matrix()
    yaw, pitch, roll = Rotation.from_matrix(m[:3, :3] @ level.T).as_euler("ZYX", degrees=True)
    worst = max(("pitch", pitch), ("roll", roll), ("yaw", yaw), key=lambda a: abs(a[1]))
    if abs(worst[1]) > MOUNT_TOLERANCE_DEG:
        raise SymnavError(
            f"bag '{path}' mounts the depth camera '{frame}' with a {worst[0]} of {worst[1]:.1f} degrees on "
            f"'{base}' (/tf_static); symnav's camera model is level and looks ahead (within "
            f"{MOUNT_TOLERANCE_DEG:g} degrees): mount it so, or fix /tf_static."
        )
    height = height_option if height_option is not None else float(m[2, 3])
    return height, np.array([m[0, 3], m[1, 3], 0.0]), " -> ".join([base, *(link.child for link in links)]), links


def open_bag_stream(path: str | Path, options: BagOptions | None = None) -> BagStream:
    """Read and check the bag at ``path`` (module docstring); a bad bag is refused in one sentence."""
    options = options or BagOptions()
    if not options.sync_tolerance_s >= 0:
        raise SymnavError(f"sync tolerance {options.sync_tolerance_s:g} s is negative; give the largest gap between "
                          "a depth frame and its odometry, e.g. 0.02 s.")
    bag = Bag(path)
    path = bag.path
    types: dict[str, str] = {}
    depth: dict[str, list] = defaultdict(list)  # topic -> [(stamp_ns, encoding, height, width, frame_id)]
    infos: dict[str, object] = {}
    odom: dict[str, list] = defaultdict(list)  # topic -> [(stamp_ns, x, y, theta)]
    odom_frames: dict[str, tuple[str, str]] = {}  # topic -> its first message's frame_id and child_frame_id
    static: dict[str, rosmsg.StaticLink] = {}  # child frame -> its transform
    meta: dict = {}
    for raw in bag.messages():
        types.setdefault(raw.topic, raw.msgtype)
        if raw.msgtype == rosmsg.IMAGE:
            msg = rosmsg.deserialize(raw.data, raw.msgtype)
            depth[raw.topic].append((rosmsg.stamp_ns(msg), str(msg.encoding), int(msg.height), int(msg.width),
                                     str(msg.header.frame_id)))
        elif raw.msgtype == rosmsg.CAMERA_INFO and raw.topic not in infos:
            infos[raw.topic] = rosmsg.deserialize(raw.data, raw.msgtype)
        elif raw.msgtype == rosmsg.ODOMETRY:
            msg = rosmsg.deserialize(raw.data, raw.msgtype)
            odom[raw.topic].append((rosmsg.stamp_ns(msg), *rosmsg.odometry_pose(msg)))
            odom_frames.setdefault(raw.topic, (str(msg.header.frame_id), str(msg.child_frame_id)))
        elif raw.msgtype == rosmsg.TF and raw.topic == rosmsg.TF_STATIC_TOPIC:
            for t in rosmsg.deserialize(raw.data, raw.msgtype).transforms:
                static[str(t.child_frame_id)] = _link(t)
        elif raw.topic == rosmsg.META_TOPIC and raw.msgtype == rosmsg.STRING and not meta:
            meta = _json(rosmsg.deserialize(raw.data, raw.msgtype).data, f"{rosmsg.META_TOPIC} of bag '{path}'")
    meta = {**meta, **_json(bag.custom_data.get(META_KEY, "{}"), f"metadata.yaml's custom_data of bag '{path}'")}

    if not types and not bag.finished:
        raise SymnavError(f"bag '{path}' ends before its first complete chunk (its recorder stopped at once), so "
                          "it holds no frame to recover; record it again.")
    images = [t for t, ty in types.items() if ty == rosmsg.IMAGE]
    if not images:
        raise SymnavError(f"bag '{path}' has no depth topic (no sensor_msgs/msg/Image message); record the depth "
                          f"camera's topic, e.g. {rosmsg.DEPTH_TOPIC}.")
    depth_like = [t for t in images if depth[t][0][1] in rosmsg.DEPTH_ENCODINGS]
    topic = _pick("depth", "depth_topic", options.depth_topic,
                  images if options.depth_topic else depth_like or images, path)
    frames = depth[topic]
    encodings = sorted({f[1] for f in frames})
    bad = [e for e in encodings if e not in rosmsg.DEPTH_ENCODINGS]
    if bad:
        raise SymnavError(f"depth topic '{topic}' of bag '{path}' has encoding '{bad[0]}', which is not depth; "
                          "symnav reads 32FC1 (metres) or 16UC1 (millimetres): name the depth topic with the "
                          "depth_topic option.")
    if len(encodings) > 1:
        raise SymnavError(f"depth topic '{topic}' of bag '{path}' mixes the encodings {' and '.join(encodings)}; "
                          "record the depth camera in one encoding.")
    stamps = np.array([f[0] for f in frames], dtype=np.int64)
    back = np.flatnonzero(np.diff(stamps) <= 0)
    if back.size:
        k = int(back[0]) + 1
        raise SymnavError(f"depth topic '{topic}' of bag '{path}' goes back in time at frame {k} (stamp "
                          f"{stamps[k - 1] * 1e-9:.6f} s, then {stamps[k] * 1e-9:.6f} s); sort the bag by header "
                          "stamp and drop duplicates.")

    info_topics = [t for t, ty in types.items() if ty == rosmsg.CAMERA_INFO]
    if not info_topics:
        raise SymnavError(f"bag '{path}' has no sensor_msgs/msg/CameraInfo topic, so the depth camera's intrinsics "
                          "are unknown; record the camera_info topic beside the depth image.")
    info_topic = _pick("CameraInfo", "info_topic", options.info_topic, info_topics, path, prefer=topic)
    width, height, fx, fy, cx, cy = rosmsg.info_intrinsics(infos[info_topic])
    sizes = {(f[3], f[2]) for f in frames}
    if sizes != {(width, height)}:
        raise SymnavError(f"depth topic '{topic}' of bag '{path}' has images of {sorted(sizes)} pixels, but its "
                          f"CameraInfo '{info_topic}' is {width} x {height}; pair the depth image with its own "
                          "camera_info.")

    odom_topics = [t for t, ty in types.items() if ty == rosmsg.ODOMETRY]
    if not odom_topics:
        raise SymnavError(f"bag '{path}' has no nav_msgs/msg/Odometry topic; record the robot's odometry (e.g. "
                          f"{rosmsg.ODOM_TOPIC}).")
    odom_topic = _pick("odometry", "odom_topic", options.odom_topic, odom_topics, path)
    poses = np.array(odom[odom_topic], dtype=np.float64).reshape(-1, 4)
    odom_stamps = np.array([o[0] for o in odom[odom_topic]], dtype=np.int64)
    back = np.flatnonzero(np.diff(odom_stamps) < 0)
    if back.size:
        k = int(back[0]) + 1
        raise SymnavError(f"odometry topic '{odom_topic}' of bag '{path}' goes back in time at message {k} (stamp "
                          f"{odom_stamps[k - 1] * 1e-9:.6f} s, then {odom_stamps[k] * 1e-9:.6f} s); sort the bag "
                          "by header stamp.")
    index = _match(stamps, odom_stamps, options.sync_tolerance_s)
    if not (index >= 0).any():
        raise SymnavError(
            f"odometry '{odom_topic}' of bag '{path}' never overlaps the depth stream in time (depth "
            f"{stamps[0] * 1e-9:.3f} to {stamps[-1] * 1e-9:.3f} s, odometry {odom_stamps[0] * 1e-9:.3f} to "
            f"{odom_stamps[-1] * 1e-9:.3f} s, tolerance {options.sync_tolerance_s * 1e3:g} ms); record both "
            "streams together, on one clock."
        )

    odom_frame, odom_child = (name or default for name, default in
                              zip(odom_frames[odom_topic], (rosmsg.ODOM_FRAME, rosmsg.BASE_FRAME), strict=True))
    base = options.base_frame or odom_child
    cam_height, mount, mount_source, links = _mounting(static, base, frames[0][4], path, options.camera_height_m)
    max_depth = options.max_depth_m or meta.get("max_depth_m") or DEFAULT_MAX_DEPTH_M
    try:
        camera = CameraConfig(height_m=cam_height, width=width, height=height, max_depth_m=float(max_depth),
                              fx=fx, fy=fy, cx=cx, cy=cy)
    except SymnavError as err:
        raise SymnavError(f"bag '{path}' gives a camera symnav cannot use: {err}") from None
    skipped = int(np.count_nonzero(index < 0))
    summary = {
        "bag": str(path),
        "storage": bag.storage,
        "finished": bag.finished,
        "depth_topic": topic,
        "encoding": frames[0][1],
        "info_topic": info_topic,
        "odom_topic": odom_topic,
        "mounting": {"from": mount_source, "height_m": cam_height, "forward_m": float(mount[0]),
                     "left_m": float(mount[1])},
        "max_depth_m": float(max_depth),
        "sync": f"nearest odometry within {options.sync_tolerance_s * 1e3:g} ms of each depth stamp",
        "frames_read": len(frames),
        "frames_used": len(frames) - skipped,
        "frames_skipped": {f"no odometry within {options.sync_tolerance_s * 1e3:g} ms": skipped} if skipped else {},
    }
    if not bag.finished:
        summary["recovered"] = (f"the bag ends before its footer (a recording that was cut short): recovered "
                                f"{len(frames)} depth frames, every one up to its last complete chunk")
    return BagStream(bag, topic, camera, mount, meta, stamps, index, poses[:, 1:], links, odom_frame, odom_child,
                     summary)


def _json(text: str, where: str) -> dict:
    """symnav's description of a recording (JSON object), refused in one sentence when it is not one."""
    try:
        value = json.loads(text)
    except ValueError as exc:
        raise SymnavError(f"{where} is not JSON ({exc}); it is symnav's description of the run: fix or drop "
                          "it.") from None
    if not isinstance(value, dict):
        raise SymnavError(f"{where} is {text[:40]!r}, not a JSON object; it is symnav's description of the run: "
                          "fix or drop it.")
    return value


def _match(stamps: np.ndarray, odom_stamps: np.ndarray, tolerance_s: float) -> np.ndarray:
    """Per depth stamp, the index of the nearest odometry stamp within the tolerance, else -1."""
    right = np.clip(np.searchsorted(odom_stamps, stamps), 0, len(odom_stamps) - 1)
    left = np.clip(right - 1, 0, len(odom_stamps) - 1)
    nearest = np.where(np.abs(odom_stamps[left] - stamps) <= np.abs(odom_stamps[right] - stamps), left, right)
    gap = np.abs(odom_stamps[nearest] - stamps)
    return np.where(gap <= math.ceil(tolerance_s * 1e9), nearest, -1)
