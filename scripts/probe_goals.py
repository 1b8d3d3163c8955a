"""Does a trained global policy avoid explored goal cells? (the probe of docs/training.md, "Settings")

Records 24 decision states of random-goal episodes 0-2 of procedural-small/val (run 0, noise on) and prints, for
the policy in CHECKPOINT: the mean entropy of its goal distribution (uniform: ln 256 = 5.55), the probability mass
it puts on goal cells that are more than half explored (against the share of such cells, which a uniform policy
would give), the same for cells more than 30% obstacle, the mean total-variation distance between the goal
distributions of different states (0: the same goals whatever the state) and the mean probability of the
overall favourite cell.

    .venv/bin/python scripts/probe_goals.py runs/train/procedural-small/ans-seed0/policy ans
"""

import argparse

import numpy as np
import torch

from symnav.eval.evaluate import EvalConfig
from symnav.experiments.states import sample_states
from symnav.policy.base import GRID
from symnav.policy.checkpoint import load_policy

parser = argparse.ArgumentParser()
parser.add_argument("checkpoint", help="a policy/ export or checkpoints/<domain>/<policy> folder")
parser.add_argument("policy", help="the network name the checkpoint must hold, e.g. s-ans")
args = parser.parse_args()

torch.set_num_threads(1)
model, _, _ = load_policy(args.checkpoint, expected_name=args.policy)
model.eval()
states = sample_states(EvalConfig(policy="random", scenes="procedural-small/val", steps=1000), [0, 1, 2], 24)
with torch.no_grad():
    logits, _ = model(states["states"], states["frontiers"] if model.masks_frontiers else None)
p = torch.softmax(logits, -1).numpy()


def cell_fraction(channel: np.ndarray) -> np.ndarray:
    """Mean of a local-map channel ``(N, G, G)`` over each of the 16 x 16 goal cells: ``(N, 256)``."""
    n, size = channel.shape[0], channel.shape[-1]
    cell = size // GRID
    return channel.reshape(n, GRID, cell, GRID, cell).mean((2, 4)).reshape(n, GRID * GRID)


explored = cell_fraction(states["states"][:, 1].numpy()) > 0.5
obstacle = cell_fraction(states["states"][:, 0].numpy()) > 0.3
entropy = -(p * np.log(p + 1e-12)).sum(1)
tv = np.mean([0.5 * np.abs(p[i] - p[j]).sum() for i in range(len(p)) for j in range(i)])
print(f"entropy {entropy.mean():.2f} | mass on explored cells {(p * explored).sum(1).mean():.3f} "
      f"(uniform {explored.mean():.3f}) | on obstacle cells {(p * obstacle).sum(1).mean():.3f} "
      f"(uniform {obstacle.mean():.3f}) | TV between states {tv:.3f} | "
      f"favourite cell {p[:, p.mean(0).argmax()].mean():.3f}")
