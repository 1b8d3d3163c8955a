"""``symnav explore``: one episode of one policy on one scene, with its metrics, map picture and video.

A progress bar (steps, area seen, steps/s) is drawn
on the stream the caller passes (the command line passes its terminal, and nothing when output is not a terminal).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TextIO

import numpy as np
from tqdm import tqdm

from symnav.config import to_dict
from symnav.env import AgentConfig, Explorer, run_episode
from symnav.errors import SymnavError
from symnav.eval.figures import draw_map, save_gif, save_map_png
from symnav.io import atomic_write_json, ensure_writable_dir
from symnav.policy import make_policy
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
    progress: TextIO | None = None  # where to draw a progress bar (None: no bar)


RECORD_EVERY = 25  # steps between two points of the area curve (and of the progress bar's area)


def explore(req: ExploreRequest) -> dict:
    """Run the episode, then write ``metrics.json``, ``map.png`` (and ``episode.gif``) into ``req.out``."""
    if req.steps < 0:
        raise SymnavError(f"the step count {req.steps} is negative; give a number of steps >= 0 (the paper uses "
                          "1000).")
    policy = make_policy(req.policy, checkpoint=req.checkpoint)
    split = episodes(req.scene)
    if not 0 <= req.episode < len(split):
        raise SymnavError(f"episode index {req.episode} is outside '{req.scene}', which has {len(split)} episodes; "
                          f"give 0 to {len(split) - 1}.")
    episode = split[req.episode]
    if req.start is not None:
        episode = Episode(scene=episode.scene, start=req.start)
    scene = load_scene(episode.scene)
    explorer = Explorer(scene, episode, req.agent, req.seed)
    out = ensure_writable_dir(req.out)

    frames: list[np.ndarray] = []
    bar = tqdm(total=req.steps, unit="step", desc=f"{req.policy} on {episode.scene}", file=req.progress,
               disable=req.progress is None, dynamic_ncols=True)

    def on_step(ex: Explorer) -> None:
        if req.video and ex.steps % req.video_every == 0:
            frames.append(draw_map(ex.scene.obstacle, ex.sim.seen, np.array(ex.true_path), ex.scene.res))
        bar.update()
        if ex.steps % RECORD_EVERY == 0:
            bar.set_postfix_str(f"{ex.area_seen_m2():.1f} m2 seen", refresh=False)

    with bar:
        record = run_episode(explorer, policy, np.random.default_rng(req.seed), steps=req.steps,
                             record_every=RECORD_EVERY, on_step=on_step)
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
    atomic_write_json(out / "metrics.json", metrics)
    return metrics
