"""Cheap stand-ins for the trainer's tests: an env with ExploreEnv's spaces and a tiny policy network.

``StandInEnv`` has the observation (8, 240, 240) float32 and action Discrete(256) of ``symnav/Explore-v0``, an
``info`` with ``area_seen_m2`` and ``frontier``, and fixed-length episodes that truncate, but its state is a
drawn target cell of the 16 x 16 goal grid painted into channel 0; the reward favours actions near the target.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

import gymnasium as gym
import numpy as np
import torch
import torch.nn.functional as F
from gymnasium import spaces
from safetensors.torch import save_file
from torch import nn

from symnav.errors import SymnavError
from symnav.rl.loop import TrainRun
from symnav.rl.ppo import PPOConfig

GRID = 16
CELL = 15
G = GRID * CELL


@dataclass(frozen=True)
class StandInEnvConfig:
    episode_steps: int = 100
    decision_period: int = 25
    delay_s: float = 0.0  # sleep per decision, to give a test time to kill a run
    end_early: bool = False  # episodes end one decision early (a broken env)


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
        return obs, {"area_seen_m2": self.area, "frontier": frontier}


def make_standin_envs(cfg: StandInEnvConfig, num_envs: int) -> gym.vector.VectorEnv:
    """Subprocess workers, autoreset in the same step as ``symnav.env.make_vector_env``."""
    return gym.vector.AsyncVectorEnv(
        [lambda: StandInEnv(cfg) for _ in range(num_envs)], autoreset_mode=gym.vector.AutoresetMode.SAME_STEP
    )


@dataclass(frozen=True)
class TinyConfig:
    hidden: int = 8


class TinyPolicy(nn.Module):
    """Pool the state to the 16 x 16 goal grid, a 1x1 conv trunk, a per-cell actor and a pooled critic."""

    def __init__(self, cfg: TinyConfig | None = None):
        super().__init__()
        self.cfg = cfg or TinyConfig()
        self.trunk = nn.Conv2d(8, self.cfg.hidden, 1)
        self.actor = nn.Conv2d(self.cfg.hidden, 1, 1)
        self.critic = nn.Linear(self.cfg.hidden, 1)

    def forward(self, state, frontier=None):
        h = torch.relu(self.trunk(F.avg_pool2d(state, CELL)))
        return self.actor(h).flatten(1), self.critic(h.mean((2, 3)))


def build_tiny(name: str) -> TinyPolicy:
    if name != "tiny":
        raise SymnavError(f"unknown policy '{name}'; pass tiny.")
    return TinyPolicy()


def export_weights(folder: Path, model: nn.Module) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    save_file({k: v.contiguous() for k, v in model.state_dict().items()}, folder / "model.safetensors")


def standin_run(envs: int = 2, seed: int = 0, **env_kwargs) -> TrainRun:
    """4 decisions an episode, rollouts of 2: two updates per episode round."""
    return TrainRun(
        policy="tiny", env=StandInEnvConfig(**env_kwargs), envs=envs, seed=seed,
        ppo=PPOConfig(rollout=2, epochs=2, minibatches=2),
    )
