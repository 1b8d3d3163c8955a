"""A global policy of your own, written outside the package, evaluated beside ``frontier``.

A policy is a subclass of ``symnav.policy.GlobalPolicy`` with a ``decide`` method: every 25 steps it returns a
map cell, the long-term goal, which symnav's planner then drives to. symnav finds it by name in one of two ways
(docs/policies.md, "Your own policy"), both of which reach ``symnav evaluate``'s worker processes:

- ``module:Class``, importable from ``sys.path``: ``PYTHONPATH=examples symnav evaluate --policy
  custom_policy:NearestFrontierByAir --scenes procedural-small/val --seeds 3 --out runs/custom``;
- an entry point of the group ``symnav.policies`` in your package's ``pyproject.toml``:
  ``[project.entry-points."symnav.policies"] nearest-by-air = "custom_policy:NearestFrontierByAir"``.

    python examples/custom_policy.py --scenes procedural-small/val --seeds 3
"""

from __future__ import annotations

import argparse
from typing import ClassVar

import numpy as np

from symnav.eval.evaluate import EvalConfig, evaluate
from symnav.policy import DecisionContext, GlobalPolicy


class NearestFrontierByAir(GlobalPolicy):
    """The frontier cell (explored free space beside unexplored space) nearest to the agent in a straight line,
    at least ``min_m`` away; a random cell of the local window when no frontier is left."""

    name: ClassVar[str] = "nearest-by-air"

    def __init__(self, min_m: float = 1.0, res_m: float = 0.05):
        self.min_cells = min_m / res_m

    def decide(self, ctx: DecisionContext) -> tuple[int, int]:
        cells = np.argwhere(ctx.global_frontier)
        if len(cells):
            distance = np.hypot(*(cells - np.asarray(ctx.agent_cell)).T)
            far_enough = distance >= self.min_cells
            if far_enough.any():
                k = np.flatnonzero(far_enough)[np.argmin(distance[far_enough])]
                return int(cells[k, 0]), int(cells[k, 1])
        return ctx.goal_cell(int(self.rng.integers(256)))


def main(argv: list[str] | None = None) -> dict[str, float]:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenes", default="procedural-small/val")
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--steps", type=int, default=1000)
    parser.add_argument("--workers", type=int, default=None)
    parser.add_argument("--out", default="runs/custom-policy")
    args = parser.parse_args(argv)

    means = {}
    # the policy is named, not passed: evaluate's workers start afresh (spawn) and import it by that name
    for policy in ("custom_policy:NearestFrontierByAir", "frontier"):
        cfg = EvalConfig(policy=policy, scenes=args.scenes, seeds=args.seeds, steps=args.steps)
        results = evaluate(cfg, f"{args.out}/{policy.replace(':', '.')}", workers=args.workers, progress=False)
        means[policy] = results["summary"]["mean"]
        print(f"{policy} on {args.scenes}: {means[policy]:.2f} m2 seen at T={args.steps} over {args.seeds} runs")
    return means


if __name__ == "__main__":
    main()
