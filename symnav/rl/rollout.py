"""Rollout storage and generalised advantage estimation, shared by the training algorithms (PPO and DAgger;
docs/design.md, "Training").

A :class:`Rollout` holds ``T`` decisions of ``E`` environments, time-major, as the sampler
(:mod:`symnav.rl.sampler`) fills it; :func:`compute_gae` turns its rewards and values into advantages and returns
(Schulman et al. 2016), and :func:`check_episode_end` checks that every episode ended with the round's last
decision, as the loop's episode rounds need.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch

from symnav.errors import SymnavError
from symnav.policy.base import GRID


@dataclass
class Rollout:
    """One rollout, time-major: ``T`` decisions x ``E`` environments (the policy's inputs and outputs)."""

    states: torch.Tensor  # (T, E, 8, G, G) uint8: every cell of a policy state is 0 or 1 (symnav.mapping.state)
    frontiers: torch.Tensor | None  # (T, E, G, G) uint8, for FBE-RL
    actions: torch.Tensor  # (T, E) int64
    log_probs: torch.Tensor  # (T, E)
    values: torch.Tensor  # (T, E)
    rewards: torch.Tensor  # (T, E)
    dones: torch.Tensor  # (T, E) bool: the episode ended with this decision
    labels: torch.Tensor | None = None  # (T, E) int64: the teacher's action, when the env gives labels
    label_logits: torch.Tensor | None = None  # (T, E, 256): the teacher's soft label logits

    @classmethod
    def empty(
        cls,
        horizon: int,
        num_envs: int,
        state_shape: tuple[int, ...],
        with_frontier: bool,
        device: torch.device,
        with_labels: bool = False,
        actions: int = GRID * GRID,
    ) -> Rollout:
        te = (horizon, num_envs)
        frontier_shape = te + tuple(state_shape[1:])
        return cls(
            states=torch.zeros(te + tuple(state_shape), dtype=torch.uint8, device=device),
            frontiers=torch.zeros(frontier_shape, dtype=torch.uint8, device=device) if with_frontier else None,
            actions=torch.zeros(te, dtype=torch.int64, device=device),
            log_probs=torch.zeros(te, device=device),
            values=torch.zeros(te, device=device),
            rewards=torch.zeros(te, device=device),
            dones=torch.zeros(te, dtype=torch.bool, device=device),
            labels=torch.zeros(te, dtype=torch.int64, device=device) if with_labels else None,
            label_logits=torch.zeros(te + (actions,), device=device) if with_labels else None,
        )

    def put_states(self, t: int, states: torch.Tensor) -> None:
        """Store decision ``t``'s float states (E, 8, G, G) as uint8, 4x smaller; refused unless uint8 keeps every
        value exactly (policy states are 0 or 1)."""
        packed = states.to(torch.uint8)
        if not torch.equal(packed.to(states.dtype), states):
            raise SymnavError("a policy state holds a value that the rollout's uint8 storage cannot keep exactly; "
                              "keep the map channels binary (0 or 1, symnav.mapping.state).")
        self.states[t] = packed



def compute_gae(
    rewards: torch.Tensor,
    values: torch.Tensor,
    dones: torch.Tensor,
    last_value: torch.Tensor,
    gamma: float,
    lam: float,
) -> tuple[torch.Tensor, torch.Tensor]:
    """GAE(gamma, lambda) advantages and returns ``advantages + values`` of a (T, E) rollout.

    ``last_value`` (E,) is the value of the state after the last decision. An episode's end is terminal (no
    bootstrap): the task is the area seen within its fixed 1000 steps, as in ANS and OccAnt.
    """
    advantages = torch.zeros_like(rewards)
    gae = torch.zeros_like(last_value)
    next_value = last_value
    for t in reversed(range(rewards.shape[0])):
        live = 1.0 - dones[t].to(rewards.dtype)
        delta = rewards[t] + gamma * live * next_value - values[t]
        gae = delta + gamma * lam * live * gae
        advantages[t] = gae
        next_value = values[t]
    return advantages, advantages + values



def check_episode_end(dones: torch.Tensor, ends: bool, decisions: int) -> None:
    """Every environment must end its episode exactly at the round's last decision (the loop relies on it)."""
    expected = torch.zeros_like(dones)
    expected[-1] = ends
    if not torch.equal(dones, expected):
        raise RuntimeError(
            f"the environments must all end their episodes after exactly {decisions} decisions "
            "(episode_steps / decision_period), and not before"
        )
