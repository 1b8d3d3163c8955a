"""``symnav explore``: one episode of one policy on one scene, with its metrics, map picture and video, and
optionally the recording of what the agent sensed as a ROS 2 bag (docs/robot.md), and the run as MCAP
(``run.mcap``: the map over time, the path, the goals and the poses as TF, :mod:`symnav.robot.resultbag`).

``map.png`` and every frame of ``episode.gif`` show the ground truth beside the agent's map in the ground truth's
frame (:class:`~symnav.eval.figures.EpisodeFigure`). A progress bar (steps, area seen, steps/s) is drawn on the
stream the caller passes (the command line passes its terminal, and nothing when output is not a terminal).
"""

from __future__ import annotations

import contextlib
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import TextIO

import numpy as np
from tqdm import tqdm

import symnav.robot.rosmsg as rosmsg
from symnav.config import to_dict
from symnav.env import AgentConfig, EpisodeRun, Explorer
from symnav.env.episode import RECORD_EVERY
from symnav.errors import SymnavError
from symnav.eval.figures import Box, EpisodeFigure, Panel, crop_box, map_grid_in_scene, map_to_scene, save_gif
from symnav.io import atomic_write_json, claim_output_dir
from symnav.policy import GlobalPolicy, make_policy
from symnav.robot import BagRecorder
from symnav.robot.resultbag import ResultBag
from symnav.sim.motion import compose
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
    options: dict = field(default_factory=dict)  # the policy's own settings (make_policy's options)
    start: tuple[float, float, float] | None = None
    episode: int = 0
    video: bool = False
    video_every: int = 4
    video_dpi: int = 72
    progress: TextIO | None = None  # where to draw a progress bar (None: no bar)
    record: Path | None = None  # folder of the ROS 2 bag of what the agent sensed
    force: bool = False  # replace another run held by ``out`` or ``record`` (symnav.io.claim_output_dir)

    def identity(self) -> dict:
        """What this run is, for :func:`~symnav.io.claim_output_dir`: the same request may redo its own folder."""
        return {"command": "explore", "scene": self.scene, "policy": self.policy, "steps": self.steps,
                "seed": self.seed, "episode": self.episode, "start": None if self.start is None else list(self.start),
                "checkpoint": self.checkpoint, "options": self.options, "agent": to_dict(self.agent)}


MAP_NAMES = ["ground truth", "agent's map, in the ground truth's frame (placed by the true start pose)"]


def episode_panels(explorer: Explorer, box: Box) -> list[Panel]:
    """The ground truth and the agent's map (carried into the scene frame) on the crop ``box``, as they are now."""
    scene, maps = explorer.scene, explorer.mapper.maps
    start, map_start = np.asarray(explorer.episode.start), explorer.cfg.mapper.start_pose()
    agent = [map_grid_in_scene(maps[k] > 0, box, scene.res, start, map_start) for k in (0, 1)]
    return [
        Panel(MAP_NAMES[0], scene.obstacle[box], explorer.sim.seen[box], np.array(explorer.true_path)[:, :2]),
        Panel(MAP_NAMES[1], *agent, map_to_scene(np.array(explorer.estimated_path), start, map_start)),
    ]


def explore(req: ExploreRequest) -> dict:
    """Run the episode, then write ``metrics.json``, ``map.png``, ``run.mcap`` (and ``episode.gif``) into
    ``req.out``; with ``req.record``, stream the bag of what the agent sensed into that folder as it runs."""
    if req.steps < 0:
        raise SymnavError(f"the step count {req.steps} is negative; give a number of steps >= 0 (the paper uses "
                          "1000).")
    policy = make_policy(req.policy, checkpoint=req.checkpoint, **req.options)
    split = episodes(req.scene)
    if not 0 <= req.episode < len(split):
        raise SymnavError(f"episode index {req.episode} is outside '{req.scene}', which has {len(split)} episodes; "
                          f"give 0 to {len(split) - 1}.")
    episode = split[req.episode]
    if req.start is not None:
        episode = Episode(scene=episode.scene, start=req.start)
    scene = load_scene(episode.scene)
    if req.record is not None and Path(req.record).resolve() == Path(req.out).resolve():
        raise SymnavError(f"the bag folder '{req.record}' is the output folder; record the bag into a folder of its "
                          "own, e.g. inside the output folder.")
    source = {"scene": episode.scene, "start": list(episode.start), "policy": req.policy, "seed": req.seed,
              "steps": req.steps, "camera": to_dict(req.agent.sim.camera)}
    with contextlib.ExitStack() as claims:
        out = claims.enter_context(claim_output_dir(req.out, req.identity(), force=req.force))
        recorder = None
        if req.record is not None:
            record = claims.enter_context(claim_output_dir(req.record, req.identity(), force=req.force,
                                                           role="record", fresh=True))
            recorder = BagRecorder(record, req.agent.sim.camera,
                                   meta={"mapper": to_dict(req.agent.mapper), "source": source})
        explorer = Explorer(scene, episode, req.agent, req.seed, recorder)
        return _run(req, explorer, policy, episode, recorder, source, out)


def _run(req: ExploreRequest, explorer: Explorer, policy: GlobalPolicy, episode: Episode,
         recorder: BagRecorder | None, source: dict, out: Path) -> dict:
    """The episode of :func:`explore`, and its files."""
    scene = explorer.scene
    result_bag = ResultBag([rosmsg.level_camera(req.agent.sim.camera.height_m)], tmp_dir=out)
    clock = _Clock(recorder)
    odom = np.zeros(3)

    box = crop_box(~scene.obstacle, margin=20)
    video = EpisodeFigure(MAP_NAMES, box, scene.res, dpi=req.video_dpi) if req.video else None
    frames: list[np.ndarray] = []
    bar = tqdm(total=req.steps, unit="step", desc=f"{req.policy} on {episode.scene}", file=req.progress,
               disable=req.progress is None, dynamic_ncols=True)

    def on_frame(ex: Explorer) -> None:
        nonlocal odom
        odom = compose(odom, ex.agent.odometry)
        goals = run.schedule.goals
        if goals and goals[-1][0] == ex.steps - 1:  # a new goal, decided at the previous frame
            result_bag.goal(clock.previous, ex.agent.goal_m(goals[-1][1]))
        result_bag.frame(clock.now(), ex.agent.pose, odom, ex.agent.map if result_bag.wants_map() else None)

    def on_step(ex: Explorer) -> None:
        on_frame(ex)
        if video is not None and (ex.steps % req.video_every == 0 or ex.steps == req.steps):
            video.show(episode_panels(ex, box), f"{req.policy} on {episode.scene}, step {ex.steps}: "
                                                f"{ex.area_seen_m2():.1f} m2 seen")
            frames.append(video.rgb())
        bar.update()
        if ex.steps % RECORD_EVERY == 0:  # the area curve's steps
            bar.set_postfix_str(f"{ex.area_seen_m2():.1f} m2 seen", refresh=False)

    try:
        with bar:
            run = EpisodeRun(explorer, policy, np.random.default_rng(req.seed), steps=req.steps, on_step=on_step)
            on_frame(explorer)
            record = run.finish()
    except BaseException:
        result_bag.discard()
        raise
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
    still = EpisodeFigure(MAP_NAMES, box, scene.res)
    still.show(episode_panels(explorer, box), f"{req.policy} on {episode.scene}, seed {req.seed}: "
                                              f"{record.final_area_m2:.1f} m2 seen in {req.steps} steps")
    still.save_png(out / "map.png")
    if req.video:
        save_gif(out / "episode.gif", frames)
    result_bag.save(out / "run.mcap", clock.previous, explorer.agent.map)
    if recorder is not None:
        recorder.close({"source": {**source, "map_explored_m2": metrics["map_explored_m2"]}})
    atomic_write_json(out / "metrics.json", metrics)
    return metrics


class _Clock:
    """The stamp of each frame in nanoseconds: the recorder's (the bag's), else the wall clock's, increasing."""

    def __init__(self, recorder: BagRecorder | None):
        self.recorder = recorder
        self.previous = 0

    def now(self) -> int:
        ns = self.recorder.stamp_ns if self.recorder is not None else max(time.time_ns(), self.previous + 1)
        self.previous = ns
        return ns
