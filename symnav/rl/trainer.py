"""``symnav train``: PPO for a global-policy network on the exploration env (docs/design.md, "Training").

    symnav train --policy s-ans --scenes procedural-small/train --steps 1000000 --envs 4 --seed 0 --out runs/s-ans

runs :func:`train`; the same line under ``torchrun`` trains on several processes or machines
(:mod:`symnav.rl.distributed`), and the same line again after a kill resumes the run from its last checkpoint.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path

from symnav.env import EnvConfig, make_vector_env
from symnav.policy.networks import NetConfig
from symnav.rl.loop import TrainResult, TrainRun, run_training
from symnav.rl.ppo import PPOConfig


@dataclass
class TrainSettings:
    """What ``symnav train --config FILE --set key=value`` can change: PPO, the task (``env.agent.sim...``) and
    the network's sizes (``net.widths...``, over the policy's preset)."""

    ppo: PPOConfig = field(default_factory=PPOConfig)
    env: EnvConfig = field(default_factory=EnvConfig)
    net: NetConfig = field(default_factory=NetConfig)


def train(
    policy: str,
    scenes: str,
    steps: int,
    envs: int = 4,
    seed: int = 0,
    out: str | Path = "runs/train",
    *,
    net: NetConfig | None = None,
    ppo: PPOConfig | None = None,
    env: EnvConfig | None = None,
    progress: bool = True,
    threads: int = 1,
    device: str = "auto",
) -> TrainResult:
    """Train network ``policy`` on the episodes of ``scenes`` for ``steps`` low-level steps (all ranks).

    ``envs`` subprocess environments per rank; ``net`` the network's sizes (default: its default preset);
    ``env`` the task and agent settings (its ``scenes`` is replaced by ``scenes``); ``threads`` torch threads
    per rank. ``steps`` is rounded up to whole episode rounds of ranks x envs x 1000 steps. ``out`` receives
    ``run.json``, ``checkpoints/``, ``tb/`` (TensorBoard), and at the end ``curve.csv`` and ``policy/`` (the
    weights-only export for ``--checkpoint``). SymnavError for an unknown policy, bad settings, or an ``out``
    that holds a different run.
    """
    env_cfg = replace(env or EnvConfig(), scenes=scenes)
    run = TrainRun(policy=policy, env=env_cfg, net=net, envs=envs, seed=seed, ppo=ppo or PPOConfig())
    return run_training(
        out,
        run,
        steps,
        make_envs=lambda n: make_vector_env(env_cfg, n),
        progress=progress,
        threads=threads,
        device=device,
    )
