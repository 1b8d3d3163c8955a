"""The exploration task as a gymnasium environment on a chosen split: one step is one global decision.

The settings are keyword arguments of ``gymnasium.make`` (the fields of ``symnav.env.EnvConfig``). This loop
plays a random goal at every decision; a reinforcement-learning agent would choose ``action`` from ``obs``, the
8 x 240 x 240 map state (docs/training.md).

    python examples/gym_env.py --scenes mp3d/val --decisions 40
"""

from __future__ import annotations

import argparse

import gymnasium

import symnav  # noqa: F401  (registers symnav/Explore-v0)


def main(argv: list[str] | None = None) -> float:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenes", default="procedural-small/val", help="split (mp3d/val needs `symnav data fetch`)")
    parser.add_argument("--decisions", type=int, default=40, help="global decisions (of 25 steps each)")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)

    env = gymnasium.make("symnav/Explore-v0", scenes=args.scenes, episode_steps=25 * args.decisions)
    obs, info = env.reset(seed=args.seed)
    env.action_space.seed(args.seed)
    total, truncated = 0.0, False
    while not truncated:
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
        total += reward
    env.close()
    print(f"{info['steps']} steps on {args.scenes} (seed {args.seed}): return {total:.3f}, "
          f"{info['area_seen_m2']:.2f} m2 seen, observation {obs.shape} {obs.dtype}")
    return info["area_seen_m2"]


if __name__ == "__main__":
    main()
