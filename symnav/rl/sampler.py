"""Collecting rollouts: the policy acting in a vector of environments, one global decision per env step.

The environments are reset explicitly, with given seeds, at every episode boundary (every episode has the same
number of decisions, so all of them end together): the episodes a run sees depend only on those seeds, which is
what makes a resumed run repeat the one it continues. Whatever the vector env's autoreset mode does after the
last decision is overridden by that reset.
"""

from __future__ import annotations

from collections.abc import Callable

import gymnasium as gym
import numpy as np
import torch
from torch import nn
from torch.distributions import Categorical

from symnav.rl.ppo import Rollout


class RolloutSampler:
    """Steps ``envs`` with ``model``'s sampled actions and fills one reused :class:`Rollout` of ``horizon``."""

    def __init__(self, envs: gym.vector.VectorEnv, model: nn.Module, horizon: int, device: torch.device):
        self.envs = envs
        self.model = model
        self.horizon = horizon
        self.device = device
        self.rollout: Rollout | None = None
        self.state: torch.Tensor | None = None
        self.frontier: torch.Tensor | None = None
        self.area_m2 = np.zeros(envs.num_envs)

    def reset(self, seeds: list[int]) -> None:
        """Start new episodes in every environment, environment ``k`` seeded with ``seeds[k]``."""
        obs, info = self.envs.reset(seed=seeds)
        if self.rollout is None:
            self.rollout = Rollout.empty(
                self.horizon, self.envs.num_envs, obs.shape[1:], "frontier" in info, self.device
            )
        self._observe(obs, info)

    def collect(self, on_decision: Callable[[], None] | None = None) -> tuple[Rollout, torch.Tensor]:
        """The next ``horizon`` decisions and the value of the state after them (E,); ``on_decision()`` is
        called after each decision (progress display)."""
        r = self.rollout
        with torch.no_grad():
            for t in range(self.horizon):
                logits, value = self.model(self.state, frontier=self.frontier)
                dist = Categorical(logits=logits)
                action = dist.sample()
                r.put_states(t, self.state)
                if r.frontiers is not None:
                    r.frontiers[t] = self.frontier
                r.actions[t] = action
                r.log_probs[t] = dist.log_prob(action)
                r.values[t] = value.squeeze(-1)
                obs, reward, terminated, truncated, info = self.envs.step(action.cpu().numpy())
                r.rewards[t] = torch.as_tensor(reward, dtype=torch.float32)
                r.dones[t] = torch.as_tensor(np.logical_or(terminated, truncated))
                # Under autoreset "same-step" the info of an ending step is the next episode's, and the
                # ending step's own info is under "final_info".
                self.area_m2 = np.asarray(info.get("final_info", info)["area_seen_m2"], dtype=np.float64)
                self._observe(obs, info)
                if on_decision is not None:
                    on_decision()
            last_value = self.model(self.state, frontier=self.frontier)[1].squeeze(-1)
        return r, last_value

    def _observe(self, obs: np.ndarray, info: dict) -> None:
        self.state = torch.as_tensor(obs, dtype=torch.float32, device=self.device)
        if self.rollout.frontiers is not None:
            self.frontier = torch.as_tensor(info["frontier"], dtype=torch.uint8, device=self.device)
