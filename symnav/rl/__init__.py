"""Training of the global policy: vectorised, resumable, decentralised over ``torch.distributed``.

Modules, in the order a newcomer reads them:
``algorithm`` (what an algorithm is to the loop, and the registry of them), ``rollout`` (rollout storage, GAE),
``ppo`` (PPOConfig, the update), ``imitation`` (DAgger), ``sampler`` (rollouts from the vector env),
``distributed`` (ranks, all-reduce, launching on a cluster), ``checkpoint`` (the output folder), ``loop`` (episode
rounds, logs, resume), ``trainer`` (``train_stage``, behind ``symnav train`` and ``symnav imitate``; imports the env
and the networks) and ``bench`` (``bench_training``, behind ``symnav bench --train``).
"""

from symnav.rl.loop import TrainResult, TrainRun, run_training
from symnav.rl.ppo import PPOConfig

__all__ = ["PPOConfig", "TrainResult", "TrainRun", "run_training"]
