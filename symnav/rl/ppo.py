"""PPO with generalised advantage estimation for the global policy (paper Sec. 3.2; docs/design.md, "Training").

One PPO update consumes one rollout of ``rollout`` global decisions in every environment of every rank: GAE
(Schulman et al. 2016) gives advantages and returns, the advantages are normalised over the whole rollout of all
ranks, and ``epochs`` passes over ``minibatches`` minibatches each take one Adam step on the clipped surrogate
plus the value loss minus the entropy bonus, with the gradient averaged over the ranks and its norm clipped.

The minibatch plan is an explicit list of index sets into the rank's own samples. Under ``torch.distributed`` the
k-th minibatch of the update is the union of every rank's k-th index set: each rank averages its loss over its
own equal share, and averaging the gradients over ranks then gives exactly the gradient of the loss averaged
over the union, so R ranks take the same steps as one process on the union of their batches.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch
from torch import nn

from symnav.errors import SymnavError
from symnav.policy.networks import GlobalPolicyNet
from symnav.rl.algorithm import Algorithm
from symnav.rl.distributed import Ranks
from symnav.rl.rollout import Rollout, check_episode_end, compute_gae

STAT_NAMES = ("policy_loss", "value_loss", "entropy", "approx_kl", "clip_fraction", "grad_norm")


@dataclass(frozen=True)
class PPOConfig:
    """PPO settings (docs/background.md, "RL"), adapted to training on a CPU (docs/training.md, "Settings").

    From Neural-SLAM: ``clip`` 0.2, ``epochs`` 4, ``value_coef`` 0.5, ``max_grad_norm`` 0.5, ``gamma`` 0.99 and
    ``rollout`` 40 decisions (a whole 1000-step episode, so no rollout ends mid-episode); from OccAnt's ANS
    ``gae_lambda`` 0.95. Those systems update on 720 (OccAnt, lr 2.5e-4) to 2,880 samples (Neural-SLAM, lr
    2.5e-5); 4 CPU environments give 160, in ``minibatches`` 2 of 80, so ``lr`` is 1e-4, between the two, and
    ``entropy_coef`` 0.01, PPO's setting for discrete actions (Schulman et al. 2017), not their 1e-3 (the runs
    that led here: results/val/NOTES.md, "Tuning history"). The value loss is ``0.5 (return - value)^2``
    (unclipped), ``adam_eps`` 1e-5 as habitat-baselines, the learning rate constant.
    """

    lr: float = 1e-4
    clip: float = 0.2
    epochs: int = 4
    minibatches: int = 2
    entropy_coef: float = 0.01
    value_coef: float = 0.5
    max_grad_norm: float = 0.5
    gamma: float = 0.99
    gae_lambda: float = 0.95
    rollout: int = 40
    adam_eps: float = 1e-5
    critic_warmup: int = 0  # the first updates train the critic's head alone (fine-tuning from imitation)

    def __post_init__(self) -> None:
        if self.critic_warmup < 0:
            raise SymnavError(f"ppo.critic_warmup is {self.critic_warmup}; pass 0 or more updates.")
        for name in ("epochs", "minibatches", "rollout"):
            if getattr(self, name) < 1:
                raise SymnavError(f"ppo.{name} is {getattr(self, name)}; pass a positive whole number.")
        for name in ("lr", "max_grad_norm", "adam_eps"):
            if not getattr(self, name) > 0:
                raise SymnavError(f"ppo.{name} is {getattr(self, name)}; pass a positive number.")
        for name in ("clip", "gamma", "gae_lambda"):
            if not 0 <= getattr(self, name) <= 1:
                raise SymnavError(f"ppo.{name} is {getattr(self, name)}; pass a number between 0 and 1.")


@dataclass
class Batch:
    """A rollout flattened to ``N = T x E`` samples, with its advantages and returns (the update's input)."""

    states: torch.Tensor
    frontiers: torch.Tensor | None
    actions: torch.Tensor
    log_probs: torch.Tensor
    advantages: torch.Tensor
    returns: torch.Tensor

    def __len__(self) -> int:
        return len(self.actions)

    @classmethod
    def from_rollout(cls, rollout: Rollout, last_value: torch.Tensor, cfg: PPOConfig) -> Batch:
        advantages, returns = compute_gae(
            rollout.rewards, rollout.values, rollout.dones, last_value, cfg.gamma, cfg.gae_lambda
        )
        return cls(
            states=rollout.states.flatten(0, 1),
            frontiers=None if rollout.frontiers is None else rollout.frontiers.flatten(0, 1),
            actions=rollout.actions.flatten(),
            log_probs=rollout.log_probs.flatten(),
            advantages=advantages.flatten(),
            returns=returns.flatten(),
        )


def minibatch_plan(num_samples: int, cfg: PPOConfig, rng: np.random.Generator) -> list[torch.Tensor]:
    """Index sets of the update's minibatches: per epoch, a fresh permutation cut into equal parts."""
    return [
        torch.from_numpy(part)
        for _ in range(cfg.epochs)
        for part in np.split(rng.permutation(num_samples), cfg.minibatches)
    ]


def normalise_advantages(advantages: torch.Tensor, ranks: Ranks) -> torch.Tensor:
    """Advantages minus their mean over all ranks' samples, over that population's standard deviation."""
    adv = advantages.to(torch.float64)
    moments = torch.stack([adv.sum(), adv.square().sum(), adv.new_tensor(adv.numel())])
    total, squares, count = ranks.all_reduce_sum(moments).tolist()
    mean = total / count
    std = max(squares / count - mean * mean, 0.0) ** 0.5
    return (advantages - mean) / (std + 1e-8)


def ppo_update(
    model: GlobalPolicyNet,
    optimizer: torch.optim.Optimizer,
    batch: Batch,
    plan: list[torch.Tensor],
    cfg: PPOConfig,
    ranks: Ranks,
    critic_only: bool = False,
) -> dict[str, float]:
    """One PPO update over the minibatches of ``plan``; returns the mean of :data:`STAT_NAMES` over them. With
    ``critic_only`` (a critic warm-up) the loss is the value loss alone and only the critic's head moves."""
    advantages = normalise_advantages(batch.advantages, ranks)
    params = [p for p in (model.critic_head if critic_only else model).parameters() if p.requires_grad]
    totals = torch.zeros(len(STAT_NAMES), dtype=torch.float64)
    states = model.pool_states(batch.states)  # once, not in every minibatch: the same outputs bit for bit
    for idx in plan:
        idx = idx.to(batch.actions.device)
        frontier = None if batch.frontiers is None else batch.frontiers[idx]
        step = model.act(states[idx].float(), frontier, batch.actions[idx])
        log_ratio = step.log_prob - batch.log_probs[idx]
        ratio = log_ratio.exp()
        adv = advantages[idx]
        policy_loss = -torch.min(ratio * adv, ratio.clamp(1 - cfg.clip, 1 + cfg.clip) * adv).mean()
        value_loss = 0.5 * (batch.returns[idx] - step.value).square().mean()
        entropy = step.entropy.mean()
        loss = policy_loss + cfg.value_coef * value_loss - cfg.entropy_coef * entropy
        if critic_only:
            loss = cfg.value_coef * value_loss

        optimizer.zero_grad(set_to_none=True)
        loss.backward()
        if critic_only:  # the trunk's gradients from the value loss must not move the actor either
            kept = {id(p) for p in params}
            for p in model.parameters():
                if id(p) not in kept:
                    p.grad = None
        ranks.average_gradients(params)
        grad_norm = nn.utils.clip_grad_norm_(params, cfg.max_grad_norm)
        optimizer.step()

        with torch.no_grad():
            approx_kl = ((ratio - 1) - log_ratio).mean()
            clip_fraction = ((ratio - 1).abs() > cfg.clip).float().mean()
            step = torch.stack([policy_loss, value_loss, entropy, approx_kl, clip_fraction, grad_norm])
            totals += step.detach().cpu().to(torch.float64)
    means = ranks.all_reduce_mean((totals / len(plan)).to(ranks.device)).tolist()
    return dict(zip(STAT_NAMES, means, strict=True))


class PPO(Algorithm):
    """PPO in the one training loop: ``decisions / rollout`` rollouts a round, each followed by one update."""

    name = "ppo"
    config = PPOConfig
    cfg: PPOConfig

    def validate(self, decisions: int, envs: int) -> None:
        cfg = self.cfg
        if decisions % cfg.rollout:
            raise SymnavError(
                f"an episode of {decisions} decisions does not split into rollouts of ppo.rollout={cfg.rollout}; "
                "pass a rollout that divides it (40 or 20 for 1000-step episodes)."
            )
        if (cfg.rollout * envs) % cfg.minibatches:
            raise SymnavError(
                f"a rollout of {cfg.rollout} decisions x {envs} environments does not split into "
                f"ppo.minibatches={cfg.minibatches} equal parts; give a number of environments or minibatches "
                "that divide it."
            )

    def horizon(self, decisions: int) -> int:
        return self.cfg.rollout

    def round(self, loop, rng: np.random.Generator) -> None:
        cfg, decisions = self.cfg, loop.run_spec.decisions_per_episode
        rollouts = decisions // cfg.rollout
        for k in range(rollouts):
            with loop.timed("collect"):
                rollout, last_value = loop.sampler.collect(loop.on_decision)
            check_episode_end(rollout.dones, ends=k == rollouts - 1, decisions=decisions)
            with loop.timed("update"):
                batch = Batch.from_rollout(rollout, last_value, cfg)
                plan = minibatch_plan(len(batch), cfg, rng)
                warmup = loop.state.updates < cfg.critic_warmup
                stats = ppo_update(loop.model, loop.optimizer, batch, plan, cfg, loop.ranks, critic_only=warmup)
            stats["reward"] = loop.ranks.all_reduce_mean(rollout.rewards.mean()).item()
            loop.count_update(loop.round_steps * cfg.rollout // decisions, stats)
