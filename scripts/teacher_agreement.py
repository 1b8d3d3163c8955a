"""How good are a policy's goals by its teacher's own measure, in and out of the training distribution?
(results/val/NOTES.md, "Status of the recipe's runs", mp3d/val)

Runs POLICY on the first EPISODES episodes of SPLIT (run 0, noise on, T=1000, exactly as ``symnav evaluate``)
and scores every one of its decisions with the privileged oracle (:class:`~symnav.policy.oracle.OracleScorer`,
the recipe's teacher): the score of the goal cell the policy chose over the best cell's score (0 for a cell the
agent's map cannot reach), and whether it chose the oracle's own cell. Prints their means over all decisions,
the share of decisions where the best cell scores nothing (the oracle falls back), and the mean area seen.

    .venv/bin/python scripts/teacher_agreement.py s-ans-fc procedural-small/val --episodes 10
    .venv/bin/python scripts/teacher_agreement.py s-ans-fc mp3d/val --episodes 10
"""

import argparse

import numpy as np

from symnav.eval.evaluate import EvalConfig, replay
from symnav.policy import make_policy
from symnav.policy.base import Cell, DecisionContext, GlobalPolicy
from symnav.policy.labels import window_cell
from symnav.policy.oracle import OracleScorer


class Scored(GlobalPolicy):
    """``policy`` unchanged (it gets the ground truth only to score its goals), each decision scored by the
    oracle."""

    privileged = True

    def __init__(self, policy: GlobalPolicy):
        self.policy = policy
        self.name = policy.name
        self.scorer = OracleScorer()
        self.ratios: list[float] = []
        self.agree: list[bool] = []
        self.nothing = 0  # decisions where no cell scores above zero

    def reset(self, rng: np.random.Generator) -> None:
        self.policy.reset(rng)

    def decide(self, ctx: DecisionContext) -> Cell:
        goal = self.policy.decide(ctx)
        scores = self.scorer.score(ctx).scores
        best = float(scores.max())
        if best <= 0.0:
            self.nothing += 1
            return goal
        action = window_cell(ctx, goal)
        chosen = scores[action] if action is not None and np.isfinite(scores[action]) else 0.0
        self.ratios.append(chosen / best)
        self.agree.append(action == int(np.argmax(scores)))
        return goal

    def retarget(self, ctx, status):
        return self.policy.retarget(ctx, status)


parser = argparse.ArgumentParser()
parser.add_argument("policy", help="a policy name, e.g. s-ans-fc (its shipped weights), random or frontier")
parser.add_argument("split", help="a split, e.g. mp3d/val")
parser.add_argument("--episodes", type=int, default=20, help="the first N episodes of the split (default 20)")
parser.add_argument("--checkpoint", default=None, help="a policy/ export instead of the shipped weights")
args = parser.parse_args()

cfg = EvalConfig(policy=args.policy, scenes=args.split, checkpoint=args.checkpoint)
scored = Scored(make_policy(args.policy, checkpoint=args.checkpoint))
areas = [replay(cfg, 0, index, scored)[1].final_area_m2 for index in range(args.episodes)]
decisions = len(scored.ratios) + scored.nothing
print(f"{args.policy} on {args.split}, {args.episodes} episodes, {decisions} decisions: its goal's score "
      f"{np.mean(scored.ratios):.3f} of the oracle's best (median {np.median(scored.ratios):.3f}), the oracle's "
      f"own cell {100 * np.mean(scored.agree):.1f}% of the time, nothing scored at "
      f"{100 * scored.nothing / decisions:.1f}% of decisions; mean area seen {np.mean(areas):.1f} m2")
