"""A cheap stand-in for ``symnav/Explore-v0`` in the trainer's tests, and the tiny real networks it feeds.

``StandInEnv`` has the spaces of the real env at the ``tiny`` network preset's 64 x 64 input (observation
(8, 64, 64) float32, action Discrete(256) over the 16 x 16 goal grid), an ``info`` with ``area_seen_m2`` and
``frontier``, and fixed-length episodes that truncate; its state is a drawn target cell painted into channel 0
and the reward favours actions near the target.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from symnav.policy.labels import grid_distance_logits
from symnav.policy.networks import GlobalPolicyNet, build_global_policy, net_config
from symnav.rl.imitation import DAgger, ImitationConfig
from symnav.rl.loop import TrainRun
from symnav.rl.ppo import PPO, PPOConfig

GRID = 16
G = net_config("ans", "tiny").input_size
CELL = G // GRID


@dataclass(frozen=True)
class StandInEnvConfig:
    scenes: str = "stand-in"
    episode_steps: int = 100
    decision_period: int = 25
    delay_s: float = 0.0  # sleep per decision, to give a test time to kill a run
    end_early: bool = False  # episodes end one decision early (a broken env)
    teacher: bool = False  # label each state in info with its target cell (imitation)


class StandInEnv(gym.Env):
    def __init__(self, cfg: StandInEnvConfig):
        self.cfg = cfg
        self.observation_space = spaces.Box(0.0, 1.0, (8, G, G), np.float32)
        self.action_space = spaces.Discrete(GRID * GRID)
        self.decisions = self.cfg.episode_steps // self.cfg.decision_period - int(self.cfg.end_early)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.t, self.area = 0, 0.0
        return self._observe()

    def step(self, action):
        time.sleep(self.cfg.delay_s)
        row, col = divmod(int(action), GRID)
        reward = float(np.exp(-np.hypot(row - self.target[0], col - self.target[1]) / 4))
        self.t += 1
        self.area += reward
        obs, info = self._observe()
        return obs, reward, False, self.t >= self.decisions, info

    def _observe(self):
        self.target = self.np_random.integers(GRID, size=2)
        obs = np.zeros((8, G, G), np.float32)
        i, j = self.target * CELL
        obs[0, i : i + CELL, j : j + CELL] = 1.0
        obs[1] = self.np_random.random((G, G), dtype=np.float32) < 0.1
        frontier = np.zeros((G, G), np.uint8)
        frontier[i : i + CELL, j : j + CELL] = 1
        info = {"area_seen_m2": self.area, "frontier": frontier}
        if self.cfg.teacher:
            action = int(self.target[0] * GRID + self.target[1])
            info["teacher_action"], info["teacher_logits"] = action, grid_distance_logits(action)
        return obs, info


def make_standin_envs(cfg: StandInEnvConfig, num_envs: int) -> gym.vector.VectorEnv:
    """Subprocess workers, autoreset in the same step, as ``symnav.env.make_vector_env``."""
    return gym.vector.AsyncVectorEnv(
        [lambda: StandInEnv(cfg) for _ in range(num_envs)], autoreset_mode=gym.vector.AutoresetMode.SAME_STEP
    )


def tiny_net(name: str = "ans") -> GlobalPolicyNet:
    return build_global_policy(name, net_config(name, "tiny"))


def standin_run(policy: str = "ans", envs: int = 2, seed: int = 0, imitation: bool = False, **env_kwargs) -> TrainRun:
    """A tiny network, 4 decisions an episode; PPO with rollouts of 2 (two updates per episode round), or with
    ``imitation`` DAgger on the stand-in's labels (three minibatches of 4 per round)."""
    algorithm = DAgger("stand-in", ImitationConfig(batch=4, updates=3)) if imitation else PPO(
        PPOConfig(rollout=2, epochs=2, minibatches=2)
    )
    return TrainRun(
        policy=policy, env=StandInEnvConfig(teacher=imitation, **env_kwargs), net=net_config(policy, "tiny"),
        envs=envs, seed=seed, algorithm=algorithm,
    )
