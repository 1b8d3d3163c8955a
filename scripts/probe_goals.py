"""Does a trained global policy avoid explored goal cells? (the probe of docs/training.md, "Settings")

Records 24 decision states of random-goal episodes 0-2 of procedural-small/val (run 0, noise on) and prints the
goal statistics of :mod:`symnav.experiments.goals` for the policy in CHECKPOINT: goal entropy (uniform: 5.55), the
probability mass on goal cells more than half explored (beside the share of such cells, what a uniform policy puts
there), the mean total-variation distance between the goal distributions of different states, and the mean
probability of the overall favourite cell.

    .venv/bin/python scripts/probe_goals.py checkpoints/imitation-ppo/procedural-small/ans/seed0 ans
"""

import argparse

import torch

from symnav.eval.evaluate import EvalConfig
from symnav.experiments.goals import goal_statistics
from symnav.experiments.states import sample_states
from symnav.policy.checkpoint import load_policy

parser = argparse.ArgumentParser()
parser.add_argument("checkpoint", help="a policy/ export or checkpoints/<recipe>/<domain>/<policy>/seed<k> folder")
parser.add_argument("policy", help="the network name the checkpoint must hold, e.g. s-ans")
args = parser.parse_args()

torch.set_num_threads(1)
model, _, _ = load_policy(args.checkpoint, expected_name=args.policy)
states = sample_states(EvalConfig(policy="random", scenes="procedural-small/val"), [0, 1, 2], 24)
stats = goal_statistics(model, states["states"], states["frontiers"])
print(f"entropy {stats['entropy']:.2f} | mass on explored cells {stats['mass_explored']:.3f} "
      f"(uniform {stats['share_explored']:.3f}) | TV between states {stats['state_tv']:.3f} | "
      f"favourite cell {stats['favourite']:.3f}")
