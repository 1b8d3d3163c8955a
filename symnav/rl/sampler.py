"""Collecting rollouts: the policy acting in a vector of environments, one global decision per env step.

The environments are reset explicitly, with given seeds, at every episode boundary (every episode has the same
number of decisions, so all of them end together): the episodes a run sees depend only on those seeds, which is
what makes a resumed run repeat the one it continues. Whatever the vector env's autoreset mode does after the
last decision is overridden by that reset.

When the environments label their decisions (``EnvConfig.teacher``), the labels travel in ``info``
(``teacher_action``, ``teacher_logits``) beside the state, never inside it, and are stored with the rollout; with
``beta`` > 0 each environment's decision is the teacher's action with probability ``beta`` (DAgger's mixture),
else the student's draw.
"""

from __future__ import annotations

from collections.abc import Callable

import gymnasium as gym
import numpy as np
import torch

from symnav.policy.networks import GlobalPolicyNet
from symnav.rl.rollout import Rollout


class RolloutSampler:
    """Steps ``envs`` with ``model``'s sampled actions and fills one reused :class:`Rollout` of ``horizon``."""

    def __init__(self, envs: gym.vector.VectorEnv, model: GlobalPolicyNet, horizon: int, device: torch.device):
        self.envs = envs
        self.model = model
        self.horizon = horizon
        self.device = device
        self.rollout: Rollout | None = None
        self.state: torch.Tensor | None = None
        self.frontier: torch.Tensor | None = None
        self.label: torch.Tensor | None = None
        self.label_logits: torch.Tensor | None = None
        self.area_m2 = np.zeros(envs.num_envs)
        self.agreement = (0, 0)  # decisions whose student arg-max is the teacher's label, decisions labelled

    def reset(self, seeds: list[int]) -> None:
        """Start new episodes in every environment, environment ``k`` seeded with ``seeds[k]``."""
        obs, info = self.envs.reset(seed=seeds)
        if self.rollout is None:
            self.rollout = Rollout.empty(
                self.horizon, self.envs.num_envs, obs.shape[1:], "frontier" in info, self.device,
                with_labels="teacher_action" in info,
            )  # fmt: skip
        self.agreement = (0, 0)
        self._observe(obs, info)

    def collect(
        self, on_decision: Callable[[], None] | None = None, beta: float = 0.0
    ) -> tuple[Rollout, torch.Tensor]:
        """The next ``horizon`` decisions and the value of the state after them (E,); ``on_decision()`` is
        called after each decision (progress display). With ``beta`` > 0 the teacher acts instead of the student
        in each environment with that probability (torch's global generator draws both)."""
        r = self.rollout
        with torch.no_grad():
            for t in range(self.horizon):
                step = self.model.act(self.state, self.frontier)
                action = step.action
                r.put_states(t, self.state)
                if r.frontiers is not None:
                    r.frontiers[t] = self.frontier
                if r.labels is not None:
                    r.labels[t], r.label_logits[t] = self.label, self.label_logits
                    agree, total = self.agreement
                    self.agreement = (agree + int((step.logits.argmax(-1) == self.label).sum()), total + len(action))
                    if beta > 0.0:
                        action = torch.where(torch.rand(len(action)) < beta, self.label, action)
                r.actions[t] = action
                r.log_probs[t] = step.log_prob
                r.values[t] = step.value
                obs, reward, terminated, truncated, info = self.envs.step(action.cpu().numpy())
                r.rewards[t] = torch.as_tensor(reward, dtype=torch.float32)
                r.dones[t] = torch.as_tensor(np.logical_or(terminated, truncated))
                # Under autoreset "same-step" the info of an ending step is the next episode's, and the
                # ending step's own info is under "final_info".
                self.area_m2 = np.asarray(info.get("final_info", info)["area_seen_m2"], dtype=np.float64)
                self._observe(obs, info)
                if on_decision is not None:
                    on_decision()
            last_value = self.model(self.state, self.frontier)[1].squeeze(-1)
        return r, last_value

    def _observe(self, obs: np.ndarray, info: dict) -> None:
        self.state = torch.as_tensor(obs, dtype=torch.float32, device=self.device)
        if self.rollout.frontiers is not None:
            self.frontier = torch.as_tensor(info["frontier"], dtype=torch.uint8, device=self.device)
        if self.rollout.labels is not None:
            self.label = torch.as_tensor(info["teacher_action"], dtype=torch.int64, device=self.device)
            self.label_logits = torch.as_tensor(info["teacher_logits"], dtype=torch.float32, device=self.device)
