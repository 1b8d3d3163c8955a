"""``symnav replay``: map a recorded sensor stream with the mapper and the pose estimate, without the simulator
and without a policy (docs/robot.md).

The recording (:mod:`symnav.robot.recording`) is checked whole first; then every frame goes through the same
:meth:`~symnav.robot.ExplorationAgent.observe` as on the robot, with the mapper settings it was recorded with
(``pose_mode`` replaceable). Only then are ``map.png``, the ROS map (``map.yaml`` + ``map.pgm``), ``poses.csv``
(the estimated pose of every frame, start-pose frame) and ``replay.json`` written.
"""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from symnav.config import from_dict
from symnav.errors import SymnavError
from symnav.eval.figures import MAP_LEGEND, EpisodeFigure, Panel, crop_box
from symnav.io import atomic_write_bytes, atomic_write_json, claim_output_dir
from symnav.mapping import MapperConfig
from symnav.robot import AgentConfig, ExplorationAgent, load_recording
from symnav.robot.agent import PUBLIC_POSE_MODES
from symnav.sim import SimConfig


def replay(recording_dir: str | Path, out: str | Path, pose_mode: str | None = None, force: bool = False) -> dict:
    """Map the recording in ``recording_dir`` and write the results into ``out`` (refused if it holds another run,
    unless ``force``: :func:`~symnav.io.claim_output_dir`); returns ``replay.json``."""
    rec = load_recording(recording_dir)
    mapper = from_dict(MapperConfig, rec.meta.get("mapper", {}), "meta.mapper")
    mapper.pose_mode = pose_mode or mapper.pose_mode
    if mapper.pose_mode not in PUBLIC_POSE_MODES:
        raise SymnavError(
            f"recording '{recording_dir}' was made with pose_mode '{mapper.pose_mode}', which needs the simulator's "
            "true motion; replay it with pose_mode scanmatch or odometry."
        )
    identity = {"command": "replay", "recording": str(Path(recording_dir).resolve()), "pose_mode": mapper.pose_mode}
    with claim_output_dir(out, identity, force=force) as out:
        return _replay(rec, recording_dir, mapper, out)


def _replay(rec, recording_dir: str | Path, mapper: MapperConfig, out: Path) -> dict:
    """Map every frame of the recording ``rec`` with ``mapper``'s settings and write the results into ``out``."""
    agent = ExplorationAgent.from_config(AgentConfig(sim=SimConfig(camera=rec.camera), mapper=mapper))
    agent.reset()
    poses = []
    for k in range(rec.frames):
        try:
            agent.observe(rec.depth_m[k], rec.odometry[k])
        except SymnavError as err:
            raise SymnavError(f"recording '{recording_dir}' at frame {k}: {err}") from None
        poses.append(agent.pose)
    m = agent.map
    box = crop_box(m.explored, margin=20)
    name = "replayed map, in the start-pose frame (the start at (0, 0), heading along +x)"
    figure = EpisodeFigure([name], box, m.resolution_m, origin=m.origin_m, legend=MAP_LEGEND)
    figure.show([Panel(name, m.obstacle[box], m.explored[box], np.array(poses)[:, :2])],
                f"replay of {recording_dir}: {rec.frames} frames, {m.explored_m2:.1f} m2 marked explored on the "
                f"agent's map ({mapper.pose_mode})")
    figure.save_png(out / "map.png")
    agent.save_map(out / "map.yaml")
    table = np.column_stack([np.arange(rec.frames), rec.timestamps_s, np.array(poses)])
    text = io.StringIO()
    np.savetxt(text, table, fmt=["%d", "%.6f", "%.6f", "%.6f", "%.6f"], delimiter=",",
               header="frame,timestamp_s,x_m,y_m,theta_rad", comments="")
    atomic_write_bytes(out / "poses.csv", text.getvalue().encode())
    recorded = rec.meta.get("source", {}).get("map_explored_m2")
    result = {
        "recording": str(recording_dir),
        "frames": rec.frames,
        "pose_mode": mapper.pose_mode,
        "explored_m2": m.explored_m2,
        "recorded_map_explored_m2": recorded,
        "explored_difference": None if not recorded else abs(m.explored_m2 - recorded) / recorded,
        "final_pose": poses[-1].tolist(),
    }
    atomic_write_json(out / "replay.json", result)
    return result
