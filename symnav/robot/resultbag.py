"""A run's result as MCAP that Foxglove and RViz open (docs/robot.md, "Results as MCAP").

:class:`ResultBag` streams, with the ``mcap`` library's writer (zstd chunks), the ROS 2 messages of what the agent
made of its stream, in frames that join the robot's own (REP 105): those of its odometry, ``odom`` ->
``base_link`` by default, and its mounting as its ``/tf_static`` has it, so that a viewer given the robot's bag
too finds one tree:

- ``/map``: ``nav_msgs/msg/OccupancyGrid`` of the agent's map every ``map_every`` frames and at the end, in frame
  ``map`` (the start pose), cropped to the explored part: 100 obstacle, 0 explored and free, -1 unknown;
- ``/tf``: per frame ``map`` -> ``odom`` (the pose estimate's correction of the odometry) and ``odom`` ->
  ``base_link`` (the odometry), ``/tf_static`` the chain from ``base_link`` to the camera's frame;
- ``/symnav/goal``: ``geometry_msgs/msg/PoseStamped`` at each change of the long-term goal;
- ``/symnav/path``: ``nav_msgs/msg/Path``, the estimated path of ``base_link`` in ``map``, once at the end.

The file is written beside its destination under a temporary name and renamed onto it by :meth:`ResultBag.save`
(:func:`symnav.io.atomic_write`), so a run that fails leaves none.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path

import numpy as np
from mcap.writer import CompressionType, Writer

import symnav.robot.rosmsg as rosmsg
from symnav.io import atomic_write
from symnav.robot.agent import AgentMap
from symnav.sim.motion import compose, relative

FILE_NAME = "run.mcap"
TOPICS = (
    ("/map", rosmsg.OCCUPANCY_GRID),
    (rosmsg.TF_TOPIC, rosmsg.TF),
    (rosmsg.TF_STATIC_TOPIC, rosmsg.TF),
    ("/symnav/goal", rosmsg.POSE_STAMPED),
    ("/symnav/path", rosmsg.PATH),
)
MAP_MARGIN = 10  # cells of unknown kept around the explored part


class ResultBag:
    """Streams one run's result (module docstring) into a temporary file in ``tmp_dir`` (default: the system's):
    ``links`` is the camera's mounting (``/tf_static``), ``odom_frame`` and ``base_frame`` the frames of the
    odometry's poses."""

    def __init__(self, links: list[rosmsg.StaticLink], odom_frame: str = rosmsg.ODOM_FRAME,
                 base_frame: str = rosmsg.BASE_FRAME, map_every: int = 25, tmp_dir: Path | None = None):
        fd, tmp = tempfile.mkstemp(dir=tmp_dir, prefix=".run.", suffix=".mcap")
        self._file = os.fdopen(fd, "wb")
        self._tmp = Path(tmp)
        self._writer = Writer(self._file, compression=CompressionType.ZSTD)
        self._writer.start(profile="ros2", library="symnav")
        self._channels = {}
        for topic, msgtype in TOPICS:
            schema = self._writer.register_schema(msgtype, "ros2msg",
                                                  rosmsg.TYPESTORE.generate_msgdef(msgtype, ros_version=2)[0].encode())
            self._channels[topic] = (self._writer.register_channel(topic, "cdr", schema), msgtype)
        self.map_every = map_every
        self.links = list(links)
        self.odom_frame, self.base_frame = odom_frame, base_frame
        self.frames = 0
        self._path: list[tuple[int, np.ndarray]] = []

    def _write(self, topic: str, msg, ns: int) -> None:
        channel, msgtype = self._channels[topic]
        self._writer.add_message(channel, log_time=ns, publish_time=ns, data=rosmsg.serialize(msg, msgtype))

    def frame(self, ns: int, estimate: np.ndarray, odom_pose: np.ndarray, agent_map: AgentMap | None) -> None:
        """One frame: the estimated pose of the base frame (x, y, theta in ``map``), the odometry's pose (in the
        odometry's frame) and the agent's map, written every ``map_every`` frames (``None``: not needed now)."""
        if not self.frames:
            self._write(rosmsg.TF_STATIC_TOPIC, rosmsg.tf_message([rosmsg.transform(ns, *link) for link in self.links]),
                        ns)
        correction = compose(estimate, _inverse(odom_pose))
        self._write(rosmsg.TF_TOPIC, rosmsg.tf_message([
            rosmsg.planar_transform(ns, rosmsg.MAP_FRAME, self.odom_frame, correction),
            rosmsg.planar_transform(ns, self.odom_frame, self.base_frame, odom_pose),
        ]), ns)
        if agent_map is not None:
            self.grid(ns, agent_map)
        self._path.append((ns, np.asarray(estimate, dtype=np.float64)))
        self.frames += 1

    def wants_map(self) -> bool:
        """Whether the next :meth:`frame` writes the map."""
        return self.frames % self.map_every == 0

    def grid(self, ns: int, agent_map: AgentMap) -> None:
        """The agent's map as an ``OccupancyGrid`` in ``map``, cropped to its explored cells."""
        known = agent_map.explored | agent_map.obstacle
        rows, cols = np.flatnonzero(known.any(axis=1)), np.flatnonzero(known.any(axis=0))
        size = known.shape[0]
        if rows.size:
            i0, i1 = max(rows[0] - MAP_MARGIN, 0), min(rows[-1] + MAP_MARGIN + 1, size)
            j0, j1 = max(cols[0] - MAP_MARGIN, 0), min(cols[-1] + MAP_MARGIN + 1, size)
        else:
            i0, i1, j0, j1 = 0, 1, 0, 1
        cells = np.full((i1 - i0, j1 - j0), -1, dtype=np.int8)
        cells[agent_map.explored[i0:i1, j0:j1]] = 0
        cells[agent_map.obstacle[i0:i1, j0:j1]] = 100
        res = agent_map.resolution_m
        origin = rosmsg.pose(agent_map.origin_m[0] + j0 * res, agent_map.origin_m[1] + i0 * res, 0.0)
        info = rosmsg.T["nav_msgs/msg/MapMetaData"](map_load_time=rosmsg.stamp(ns), resolution=float(res),
                                                    width=j1 - j0, height=i1 - i0, origin=origin)
        msg = rosmsg.T[rosmsg.OCCUPANCY_GRID](header=rosmsg.header(ns, rosmsg.MAP_FRAME), info=info,
                                              data=cells.reshape(-1))
        self._write("/map", msg, ns)

    def goal(self, ns: int, goal_m: np.ndarray) -> None:
        """A new long-term goal (x, y) in ``map``."""
        msg = rosmsg.T[rosmsg.POSE_STAMPED](header=rosmsg.header(ns, rosmsg.MAP_FRAME),
                                            pose=rosmsg.pose(goal_m[0], goal_m[1], 0.0))
        self._write("/symnav/goal", msg, ns)

    def save(self, path: str | Path, ns: int, agent_map: AgentMap) -> Path:
        """Write the final map and the path at ``ns``, the footer, and move the file onto ``path``."""
        self.grid(ns, agent_map)
        poses = [rosmsg.T[rosmsg.POSE_STAMPED](header=rosmsg.header(t, rosmsg.MAP_FRAME), pose=rosmsg.pose(*p))
                 for t, p in self._path]
        self._write("/symnav/path", rosmsg.T[rosmsg.PATH](header=rosmsg.header(ns, rosmsg.MAP_FRAME), poses=poses),
                    ns)
        self._writer.finish()
        self._file.close()
        return atomic_write(path, lambda tmp: shutil.move(self._tmp, tmp))

    def discard(self) -> None:
        """Drop the temporary file (the run failed)."""
        self._file.close()
        self._tmp.unlink(missing_ok=True)


def _inverse(planar: np.ndarray) -> np.ndarray:
    """The planar pose that undoes ``planar``."""
    return relative(planar, np.zeros(3))
