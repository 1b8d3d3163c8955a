"""``symnav train`` (PPO) and ``symnav imitate`` (DAgger) for a global-policy network on the exploration env
(docs/design.md, "Training"; docs/training.md).

    symnav imitate --policy s-ans --teacher oracle --scenes procedural-small/train --steps 200000 --out runs/im
    symnav train --policy s-ans --init runs/im/policy --steps 300000 --out runs/ft

both are entries of :func:`train_stage`, which runs the one training loop (:mod:`symnav.rl.loop`) with any
registered algorithm (:mod:`symnav.rl.algorithm`); the same line under ``torchrun``
trains on several processes or machines (:mod:`symnav.rl.distributed`), and the same line again after a kill
resumes the run from its last checkpoint.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path

from symnav.config import to_dict
from symnav.env import EnvConfig, make_vector_env
from symnav.policy.networks import NetConfig
from symnav.rl.algorithm import Algorithm, make_algorithm
from symnav.rl.imitation import ImitationConfig
from symnav.rl.loop import TrainResult, TrainRun, run_training
from symnav.rl.ppo import PPOConfig


@dataclass
class TrainSettings:
    """What ``--config FILE --set key=value`` can change: PPO, imitation, the task (``env.agent.sim...``) and the
    network's sizes (``net.widths...``, over the policy's preset)."""

    ppo: PPOConfig = field(default_factory=PPOConfig)
    imitation: ImitationConfig = field(default_factory=ImitationConfig)
    env: EnvConfig = field(default_factory=EnvConfig)
    net: NetConfig = field(default_factory=NetConfig)


def train_stage(
    algorithm: Algorithm,
    policy: str,
    scenes: str,
    steps: int,
    envs: int = 4,
    seed: int = 0,
    out: str | Path = "runs/train",
    *,
    net: NetConfig | None = None,
    env: EnvConfig | None = None,
    init: str | Path | None = None,
    progress: bool = True,
    threads: int = 1,
    device: str = "auto",
) -> TrainResult:
    """Train network ``policy`` with ``algorithm`` (any of the registry, :func:`symnav.rl.algorithm.make_algorithm`)
    on the episodes of ``scenes`` for ``steps`` low-level steps (all ranks): one stage of a recipe.

    ``envs`` subprocess environments per rank; ``net`` the network's sizes (default: its default preset, or
    ``init``'s); ``env`` the task and agent settings (its ``scenes`` is replaced by ``scenes``, its teacher by the
    algorithm's); ``init`` an exported policy folder of the same architecture to start from (fine-tuning after
    imitation); ``threads`` torch threads per rank. ``steps`` is rounded up to whole episode rounds of ranks x
    envs x episode steps. ``out`` receives ``run.json``, ``checkpoints/``, ``tb/`` (TensorBoard), what the
    algorithm keeps (imitation: ``dataset/``), and at the end ``curve.csv`` and ``policy/`` (the weights-only
    export for ``--checkpoint``). SymnavError for an unknown policy, bad settings, an ``init`` of another
    architecture or unreadable, or an ``out`` that holds a different run.
    """
    env_cfg = replace(env or EnvConfig(), scenes=scenes, teacher=algorithm.teacher)
    run = TrainRun(policy=policy, env=env_cfg, net=net, envs=envs, seed=seed, algorithm=algorithm,
                   init=None if init is None else str(init))
    return run_training(out, run, steps, make_envs=lambda n: make_vector_env(env_cfg, n), progress=progress,
                        threads=threads, device=device)


def train(policy: str, scenes: str, steps: int, *, ppo: PPOConfig | None = None, out: str | Path = "runs/train",
          **options) -> TrainResult:
    """``symnav train``: :func:`train_stage` with the registry's ``ppo`` (``ppo`` its settings); ``options`` are
    :func:`train_stage`'s (``envs``, ``seed``, ``net``, ``env``, ``init``, ``progress``, ``threads``, ``device``)."""
    algorithm = make_algorithm("ppo", {} if ppo is None else to_dict(ppo))
    return train_stage(algorithm, policy, scenes, steps, out=out, **options)


def imitate(policy: str, teacher: str, scenes: str, steps: int, *, imitation: ImitationConfig | None = None,
            out: str | Path = "runs/imitate", **options) -> TrainResult:
    """``symnav imitate``: :func:`train_stage` with the registry's ``imitation``, DAgger on ``teacher``'s labels
    (:mod:`symnav.rl.imitation`), from no ``init``; ``options`` as :func:`train`'s."""
    algorithm = make_algorithm("imitation", {"teacher": teacher, **({} if imitation is None else to_dict(imitation))})
    return train_stage(algorithm, policy, scenes, steps, out=out, **options)
