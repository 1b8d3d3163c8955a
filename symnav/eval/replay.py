"""``symnav replay``: map a recorded sensor stream, a ROS 2 bag or a ``recording.npz``, with the mapper and the
pose estimate, without the simulator and without a policy (docs/robot.md).

The stream is checked whole first (:func:`symnav.robot.bagstream.open_bag_stream`, or
:func:`symnav.robot.load_recording` for a folder holding ``recording.npz``); then every frame goes through the
same :meth:`~symnav.robot.ExplorationAgent.observe` as on the robot, with the mapper settings it was recorded with
(``pose_mode`` replaceable). The agent maps from the camera's pose, so the results are carried back to
``base_link`` by the camera's mounting offset. Only at the end are ``map.png``, the ROS map (``map.yaml`` +
``map.pgm``), ``poses.csv`` (the estimated pose of ``base_link`` at every frame used, start-pose frame),
``run.mcap`` (:mod:`symnav.robot.resultbag`) and ``replay.json`` (with the frames used and skipped, and why)
written.
"""

from __future__ import annotations

import io
from collections.abc import Iterator
from dataclasses import asdict, dataclass, replace
from pathlib import Path

import numpy as np

import symnav.robot.rosmsg as rosmsg
from symnav.config import from_dict
from symnav.errors import SymnavError
from symnav.eval.figures import MAP_LEGEND, EpisodeFigure, Panel, crop_box
from symnav.io import atomic_write_bytes, atomic_write_json, claim_output_dir
from symnav.mapping import MapperConfig
from symnav.robot import AgentConfig, AgentMap, ExplorationAgent, load_recording
from symnav.robot.agent import PUBLIC_POSE_MODES
from symnav.robot.bagstream import BagOptions, open_bag_stream
from symnav.robot.recording import FILE_NAME
from symnav.robot.resultbag import ResultBag
from symnav.sim import CameraConfig, SimConfig
from symnav.sim.motion import compose
from symnav.world.rosmap import save_rosmap


@dataclass
class Stream:
    """What replay maps: the camera, its mounting on ``base_link``, the recording's settings and its frames, and
    the robot's frames that the result joins (:class:`~symnav.robot.resultbag.ResultBag`)."""

    camera: CameraConfig
    mount: np.ndarray  # (forward, left, 0) of the camera from base_link
    meta: dict
    frames: Iterator[tuple]  # (index, stamp ns, depth m, camera motion, odometry's pose of base_link)
    summary: dict
    links: list[rosmsg.StaticLink]  # the mounting as /tf_static has it
    odom_frame: str = rosmsg.ODOM_FRAME
    base_frame: str = rosmsg.BASE_FRAME


def open_stream(source: str | Path, bag: BagOptions | None = None) -> Stream:
    """The stream of a folder with ``recording.npz`` or of a ROS 2 bag, checked whole."""
    source = Path(source)
    if (source / FILE_NAME).is_file():
        rec = load_recording(source)
        frames = _npz_frames(rec)
        summary = {"format": "recording.npz", "frames_read": rec.frames, "frames_used": rec.frames,
                   "frames_skipped": {}}
        return Stream(rec.camera, np.zeros(3), rec.meta, frames, summary, [rosmsg.level_camera(rec.camera.height_m)])
    stream = open_bag_stream(source, bag)
    return Stream(stream.camera, stream.mount, stream.meta, stream.frames(), {"format": "ros2 bag", **stream.summary},
                  stream.links, stream.odom_frame, stream.odom_child)


def _npz_frames(rec) -> Iterator[tuple]:
    odom = np.zeros(3)
    for k in range(rec.frames):
        odom = compose(odom, rec.odometry[k]) if k else odom
        yield k, round(float(rec.timestamps_s[k]) * 1e9), rec.depth_m[k], rec.odometry[k], odom


def replay(recording: str | Path, out: str | Path, pose_mode: str | None = None,
           bag: BagOptions | None = None, force: bool = False) -> dict:
    """Map the recording (a folder with ``recording.npz``, or a ROS 2 bag) and write the results into ``out``
    (refused if it holds another run, unless ``force``: :func:`~symnav.io.claim_output_dir`); returns
    ``replay.json``."""
    stream = open_stream(recording, bag)
    mapper = from_dict(MapperConfig, stream.meta.get("mapper", {}), "meta.mapper")
    mapper.pose_mode = pose_mode or mapper.pose_mode
    if mapper.pose_mode not in PUBLIC_POSE_MODES:
        raise SymnavError(
            f"recording '{recording}' was made with pose_mode '{mapper.pose_mode}', which needs the simulator's "
            "true motion; replay it with pose_mode scanmatch or odometry."
        )
    identity = {"command": "replay", "recording": str(Path(recording).resolve()), "pose_mode": mapper.pose_mode,
                "bag": None if bag is None else asdict(bag)}
    with claim_output_dir(out, identity, force=force) as out:
        return _replay(stream, recording, mapper, out)


def _base_map(m: AgentMap, mount: np.ndarray) -> AgentMap:
    """The agent's map (in the camera's start-pose frame) placed in base_link's start-pose frame: the camera starts
    ``mount`` (forward, left) from base_link, looking the same way."""
    return replace(m, origin_m=(m.origin_m[0] + float(mount[0]), m.origin_m[1] + float(mount[1])))


def _replay(stream: Stream, recording: str | Path, mapper: MapperConfig, out: Path) -> dict:
    """Map every frame of ``stream`` with ``mapper``'s settings and write the results into ``out``."""
    agent = ExplorationAgent.from_config(AgentConfig(sim=SimConfig(camera=stream.camera), mapper=mapper))
    agent.reset()
    mount, back = stream.mount, -stream.mount
    result_bag = ResultBag(stream.links, stream.odom_frame, stream.base_frame)
    poses, rows = [], []
    try:
        for k, ns, depth, motion, odom in stream.frames:
            try:
                agent.observe(depth, motion)
            except SymnavError as err:
                raise SymnavError(f"recording '{recording}' at frame {k}: {err}") from None
            base = compose(compose(mount, agent.pose), back)  # the estimate of base_link, start-pose frame
            result_bag.frame(ns, base, odom, _base_map(agent.map, mount) if result_bag.wants_map() else None)
            poses.append(agent.pose)
            rows.append([k, ns * 1e-9, *base])
        result_bag.save(out / "run.mcap", ns, _base_map(agent.map, mount))
    except BaseException:
        result_bag.discard()
        raise
    m = agent.map
    box = crop_box(m.explored, margin=20)
    name = "replayed map, in the start-pose frame (the start at (0, 0), heading along +x)"
    figure = EpisodeFigure([name], box, m.resolution_m, origin=m.origin_m, legend=MAP_LEGEND)
    figure.show([Panel(name, m.obstacle[box], m.explored[box], np.array(poses)[:, :2])],
                f"replay of {recording}: {len(rows)} frames, {m.explored_m2:.1f} m2 marked explored on the "
                f"agent's map ({mapper.pose_mode})")
    figure.save_png(out / "map.png")
    save_rosmap(out, m.explored & ~m.obstacle, m.obstacle, m.resolution_m, _base_map(m, mount).origin_m, "map")
    text = io.StringIO()
    np.savetxt(text, np.array(rows), fmt=["%d", "%.6f", "%.6f", "%.6f", "%.6f"], delimiter=",",
               header="frame,timestamp_s,x_m,y_m,theta_rad", comments="")
    atomic_write_bytes(out / "poses.csv", text.getvalue().encode())
    recorded = stream.meta.get("source", {}).get("map_explored_m2")
    result = {
        "recording": str(recording),
        **stream.summary,
        "frames": len(rows),
        "pose_mode": mapper.pose_mode,
        "explored_m2": m.explored_m2,
        "recorded_map_explored_m2": recorded,
        "explored_difference": None if not recorded else abs(m.explored_m2 - recorded) / recorded,
        "final_pose": rows[-1][2:],
    }
    atomic_write_json(out / "replay.json", result)
    return result
