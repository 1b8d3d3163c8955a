"""``symnav explore``: one episode of one policy on one scene, with its metrics, map picture and video, and
optionally the recording of what the agent sensed (docs/robot.md)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from symnav.config import to_dict
from symnav.env import AgentConfig, Explorer, run_episode
from symnav.errors import SymnavError
from symnav.eval.figures import draw_map, save_gif, save_map_png
from symnav.io import atomic_write_json, ensure_writable_dir
from symnav.policy import make_policy
from symnav.robot import Recorder
from symnav.world import episodes, load_scene
from symnav.world.scene import Episode


@dataclass
class ExploreRequest:
    """The command line's ``explore`` arguments."""

    scene: str
    policy: str
    steps: int
    seed: int
    out: Path
    agent: AgentConfig
    checkpoint: str | None = None
    start: tuple[float, float, float] | None = None
    episode: int = 0
    video: bool = False
    video_every: int = 4
    record: Path | None = None  # folder for recording.npz


def explore(req: ExploreRequest) -> dict:
    """Run the episode, then write ``metrics.json``, ``map.png`` (and ``episode.gif``) into ``req.out`` and, with
    ``req.record``, ``recording.npz`` into that folder."""
    if req.steps < 0:
        raise SymnavError(f"--steps {req.steps} is negative; pass a number of steps >= 0 (the paper uses 1000).")
    policy = make_policy(req.policy, checkpoint=req.checkpoint)
    split = episodes(req.scene)
    if not 0 <= req.episode < len(split):
        raise SymnavError(f"--episode {req.episode} is outside '{req.scene}', which has {len(split)} episodes.")
    episode = split[req.episode]
    if req.start is not None:
        episode = Episode(scene=episode.scene, start=req.start)
    scene = load_scene(episode.scene)
    recorder = None if req.record is None else Recorder()
    explorer = Explorer(scene, episode, req.agent, req.seed, recorder)
    out = ensure_writable_dir(req.out)
    if req.record is not None:
        ensure_writable_dir(req.record)

    frames: list[np.ndarray] = []

    def grab(ex: Explorer) -> None:
        if ex.steps % req.video_every == 0:
            frames.append(draw_map(ex.scene.obstacle, ex.sim.seen, np.array(ex.true_path), ex.scene.res))

    record = run_episode(
        explorer, policy, np.random.default_rng(req.seed), steps=req.steps, on_step=grab if req.video else None
    )
    metrics = {
        "scene": episode.scene,
        "start": list(episode.start),
        "policy": req.policy,
        "seed": req.seed,
        "steps": req.steps,
        "noise": req.agent.sim.noise,
        "pose_mode": req.agent.mapper.pose_mode,
        "map_size": req.agent.mapper.map_size,
        "final_area_m2": round(record.final_area_m2, 4),
        "map_explored_m2": explorer.agent.map.explored_m2,  # the agent's own map, of its pose estimate
        "area_seen_m2": [[s, round(a, 4)] for s, a in record.area_seen_m2],
        "navigable_area_m2": scene.navigable_area_m2,
        "final_pose_error_m": record.pose_error_m,
        "seconds": explorer.seconds,
        "config": to_dict(req.agent),
    }
    maps = explorer.mapper.maps
    save_map_png(
        out / "map.png",
        [
            ("ground truth", scene.obstacle, explorer.sim.seen, record.true_path, ~scene.obstacle),
            ("agent's map", maps[0] > 0, maps[1] > 0, record.estimated_path, maps[1] > 0),
        ],
        scene.res,
        f"{req.policy} on {episode.scene}, seed {req.seed}: {record.final_area_m2:.1f} m2 seen in {req.steps} steps",
    )
    if req.video:
        save_gif(out / "episode.gif", frames)
    if recorder is not None:
        source = {key: metrics[key] for key in ("scene", "start", "policy", "seed", "steps", "map_explored_m2")}
        meta = {"mapper": to_dict(req.agent.mapper), "source": {**source, "camera": to_dict(req.agent.sim.camera)}}
        recorder.recording(req.agent.sim.camera, meta).save(req.record)
    atomic_write_json(out / "metrics.json", metrics)
    return metrics
