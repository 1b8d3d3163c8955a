"""Trajectories of this tree against an older checkout, on the same episodes: ``python scripts/compare_trajectories.py
OLD_TREE [--steps 300]``.

The golden digests of tests/env/test_trajectory_digest.py only compare on the CPU they were recorded on; this runs
the old and the new code side by side on this machine instead. Each case (policy, episode) runs once with each
tree's library first on ``sys.path``, in a fresh process, and its sha256 over the true and estimated paths, the
area curve and the goals (noise on, scan matching) is compared. Exits 1 if any trajectory differs.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CASES = [  # (policy, split or scene spec, episode index): classical, privileged and learned policies
    ("fbe", "procedural:small:0", 0),
    ("frontier", "procedural-small/val", 3),
    ("random", "procedural-small/test", 1),
    ("oracle", "procedural-small/test", 2),
    ("s-ans-fc", "mp3d/test", 0),
    ("fbe-rl", "procedural-small/val", 5),
]

# Run with the library of argv[1] first on sys.path: the episode's digest, computed through the public API that
# both trees have.
CHILD = r"""
import hashlib, sys
sys.path.insert(0, sys.argv[1])
import numpy as np
from symnav.env import AgentConfig, Explorer, run_episode
from symnav.policy import make_policy
from symnav.world import episodes, load_scene
policy, spec, index, steps = sys.argv[2], sys.argv[3], int(sys.argv[4]), int(sys.argv[5])
episode = episodes(spec)[index]
explorer = Explorer(load_scene(episode.scene), episode, AgentConfig(), index)
record = run_episode(explorer, make_policy(policy), np.random.default_rng(index), steps)
digest = hashlib.sha256()
for part in (record.true_path, record.estimated_path, np.array(record.area_seen_m2)):
    digest.update(np.ascontiguousarray(part, dtype=np.float64).tobytes())
digest.update(repr(record.goals).encode())
print(digest.hexdigest(), f"{record.final_area_m2:.2f}")
"""


def digest(tree: Path, case: tuple[str, str, int], steps: int) -> tuple[str, str]:
    env = {**os.environ, "PYTHONPATH": str(tree)}
    out = subprocess.run([sys.executable, "-c", CHILD, str(tree), *map(str, case), str(steps)], env=env,
                         capture_output=True, text=True, check=True, cwd=tree).stdout.split()
    return out[0], out[1]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("old", type=Path, help="checkout of the old code (e.g. a git worktree of main)")
    parser.add_argument("--steps", type=int, default=300, help="low-level steps of each episode")
    args = parser.parse_args()
    differ = 0
    for case in CASES:
        (old, area), (new, _) = digest(args.old.resolve(), case, args.steps), digest(ROOT, case, args.steps)
        differ += old != new
        print(f"{case[0]:9} {case[1]:22} #{case[2]}: {'equal' if old == new else 'DIFFERENT'} "
              f"({area} m2 seen, sha256 {new[:16]})")
    print(f"{len(CASES) - differ} of {len(CASES)} trajectories equal over {args.steps} steps")
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main())
