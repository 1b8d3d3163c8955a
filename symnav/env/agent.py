"""The agent stack in the simulator: an :class:`~symnav.robot.ExplorationAgent` fed by a
:class:`~symnav.sim.Simulator` (docs/robot.md).

An :class:`Explorer` owns one simulator (the world's truth) and one exploration agent (what the agent knows: its
``mapper`` and ``navigator``). Each :meth:`Explorer.step` is one low-level step toward the current long-term goal:
the agent picks the action, the simulator moves and renders, the agent maps the new frame, exactly as on a
robot; :meth:`Explorer.context` is what a global policy sees at a decision.
"""

from __future__ import annotations

import dataclasses
import time

import numpy as np

from symnav.planning import NavStatus
from symnav.policy.base import DecisionContext, GroundTruth
from symnav.robot import AgentConfig, BagRecorder, ExplorationAgent
from symnav.sim import Simulator
from symnav.sim.motion import compose, relative
from symnav.world.scene import Episode, Scene

__all__ = ["AgentConfig", "Explorer"]


class Explorer:
    """Simulator + exploration agent for one episode of one scene; a ``recorder`` keeps what the agent sensed."""

    def __init__(self, scene: Scene, episode: Episode, cfg: AgentConfig, seed: int,
                 recorder: BagRecorder | None = None):
        self.scene = scene
        self.episode = episode
        self.cfg = cfg
        self.sim = Simulator(scene, cfg.sim, seed)
        self.agent = ExplorationAgent.from_config(cfg, recorder=recorder)
        self.mapper = self.agent.mapper
        self.navigator = self.agent.navigator
        self.true_path: list[np.ndarray] = []
        self.estimated_path: list[np.ndarray] = []
        self._simulate_s = 0.0

    @property
    def steps(self) -> int:
        return self.agent.steps

    @property
    def status(self) -> NavStatus:
        return self.agent.status

    @property
    def seconds(self) -> dict[str, float]:
        """Wall seconds spent so far planning, simulating and mapping."""
        return {"plan": self.agent.seconds["plan"], "simulate": self._simulate_s, "map": self.agent.seconds["map"]}

    def reset(self) -> None:
        obs = self.sim.reset(np.asarray(self.episode.start, dtype=np.float64))
        self.agent.reset()
        self.agent.observe(obs.depth, obs.odometry)
        self.true_path = [self.sim.pose.copy()]
        self.estimated_path = [self.mapper.pose]

    def context(self, privileged: bool = False) -> DecisionContext:
        """What a global policy sees now (its 8 x G x G state is built only if asked for); with ``privileged``
        also the ground truth (:meth:`ground_truth`), for the oracle and teachers' labels."""
        ctx = self.agent.context()
        return dataclasses.replace(ctx, truth=self.ground_truth()) if privileged else ctx

    def ground_truth(self) -> GroundTruth:
        """The privileged facts of this moment, for the oracle and teachers' labels (never a policy's state)."""
        camera = self.cfg.sim.camera
        return GroundTruth(
            obstacle=self.scene.obstacle,
            navigable=self.scene.navigable,
            seen=self.sim.seen,
            res=self.scene.res,
            pose=self.sim.pose.copy(),
            near_m=camera.nearest_floor_m,
            range_m=self.cfg.sim.vision_range_m,
        )

    def step(self, goal_cell: tuple[int, int]) -> NavStatus:
        """One low-level step toward ``goal_cell`` (map frame): plan, act, observe, map."""
        action = self.agent.navigate(goal_cell)
        t0 = time.perf_counter()
        obs = self.sim.step(action)
        self._simulate_s += time.perf_counter() - t0
        self.agent.observe(obs.depth, obs.odometry, relative(self.true_path[-1], self.sim.pose))
        self.true_path.append(self.sim.pose.copy())
        self.estimated_path.append(self.mapper.pose)  # Mapper.pose is already a copy
        return self.status

    def area_seen_m2(self) -> float:
        return self.sim.area_seen_m2()

    def pose_error_m(self) -> float:
        """Distance between the estimated and the true position, both in the map (start) frame."""
        true_in_map = compose(self.cfg.mapper.start_pose(), relative(self.true_path[0], self.sim.pose))
        return float(np.hypot(*(true_in_map[:2] - self.mapper.pose[:2])))
