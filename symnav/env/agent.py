"""The agent stack on one episode: simulator, mapper and navigator stepped together (docs/design.md, "The pipeline").

An :class:`Explorer` owns one :class:`~symnav.sim.Simulator` (the world's truth), one
:class:`~symnav.mapping.Mapper` (what the agent knows) and one :class:`~symnav.planning.Navigator`. Each
:meth:`Explorer.step` is one low-level step toward the current long-term goal; :meth:`Explorer.context` is what a
global policy sees at a decision.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from symnav.mapping import Mapper, MapperConfig
from symnav.planning import Navigator, NavStatus, PlannerConfig
from symnav.policy.base import DecisionContext
from symnav.sim import SimConfig, Simulator
from symnav.sim.motion import compose, relative
from symnav.world.scene import Episode, Scene


@dataclass
class AgentConfig:
    """Everything below the global policy: simulator, mapper and planner settings."""

    sim: SimConfig = field(default_factory=SimConfig)
    mapper: MapperConfig = field(default_factory=MapperConfig)
    planner: PlannerConfig = field(default_factory=PlannerConfig)
    local_size: int = 240


class Explorer:
    """Simulator + mapper + navigator for one episode of one scene."""

    def __init__(self, scene: Scene, episode: Episode, cfg: AgentConfig, seed: int):
        self.scene = scene
        self.episode = episode
        self.cfg = cfg
        self.sim = Simulator(scene, cfg.sim, seed)
        self.mapper = Mapper(cfg.mapper, cfg.sim.camera)
        self.navigator = Navigator(cfg.planner)
        self.steps = 0
        self.status = NavStatus()
        self.true_path: list[np.ndarray] = []
        self.estimated_path: list[np.ndarray] = []
        self._odometry = np.zeros(3)
        self.seconds = {"plan": 0.0, "simulate": 0.0, "map": 0.0}

    def reset(self) -> None:
        obs = self.sim.reset(np.asarray(self.episode.start, dtype=np.float64))
        self.mapper.reset(obs.depth)
        self.navigator.reset()
        self.steps = 0
        self.status = NavStatus()
        self._odometry = np.zeros(3)
        self.true_path = [self.sim.pose.copy()]
        self.estimated_path = [self.mapper.pose]

    def context(self) -> DecisionContext:
        """What a global policy sees now (its 8 x G x G state is built only if asked for)."""
        return DecisionContext(
            maps=self.mapper.maps,
            pose=self.mapper.pose,
            agent_cell=self.mapper.agent_cell,
            local_size=self.cfg.local_size,
        )

    def step(self, goal_cell: tuple[int, int]) -> NavStatus:
        """One low-level step toward ``goal_cell`` (map frame): plan, act, observe, map."""
        t0 = time.perf_counter()
        action, self.status = self.navigator.act(
            self.mapper.maps[0], self.mapper.pose, goal_cell, self._odometry
        )
        t1 = time.perf_counter()
        obs = self.sim.step(action)
        t2 = time.perf_counter()
        self._odometry = obs.odometry
        self.mapper.update(obs.depth, obs.odometry, relative(self.true_path[-1], self.sim.pose))
        t3 = time.perf_counter()
        self.seconds["plan"] += t1 - t0
        self.seconds["simulate"] += t2 - t1
        self.seconds["map"] += t3 - t2
        self.steps += 1
        self.true_path.append(self.sim.pose.copy())
        self.estimated_path.append(self.mapper.pose)  # Mapper.pose is already a copy
        return self.status

    def area_seen_m2(self) -> float:
        return self.sim.area_seen_m2()

    def pose_error_m(self) -> float:
        """Distance between the estimated and the true position, both in the map (start) frame."""
        true_in_map = compose(self.cfg.mapper.start_pose(), relative(self.true_path[0], self.sim.pose))
        return float(np.hypot(*(true_in_map[:2] - self.mapper.pose[:2])))
