"""Training throughput for ``symnav bench --train``: environment steps per second of PPO training."""

from __future__ import annotations

import tempfile

from symnav.rl.trainer import train


def bench_training(
    policy: str, envs: int = 2, steps: int = 2000, scenes: str = "procedural-small/train", threads: int = 1
) -> dict:
    """Run a real, short training (rollouts, PPO updates, checkpoints) into a temporary folder and time it.

    ``steps`` is rounded up to whole episode rounds (envs x T). ``steps_per_s`` counts the low-level steps
    of all environments over ``loop_s``, the time spent collecting rollouts (resets, simulation, mapping,
    planning, policy forward), in PPO updates and writing checkpoints (environment start-up excluded); the
    ``*_share`` figures split ``loop_s`` between those three.
    """
    with tempfile.TemporaryDirectory(prefix="symnav-bench-") as out:
        result = train(policy, scenes, steps, envs=envs, seed=0, out=out, progress=False, threads=threads)
    loop_s = sum(result.seconds.values())
    return {
        "policy": policy,
        "envs": envs,
        "steps": result.state.steps,
        "loop_s": loop_s,
        "steps_per_s": result.state.steps / loop_s,
        **{f"{name}_share": seconds / loop_s for name, seconds in result.seconds.items()},
    }
