"""The fuzz campaign of issue 19: generated floors, starts, policies, noise and pose modes through the whole agent
stack (symnav.fuzz), case after case until the time is up.

    python scripts/fuzz.py --minutes 10 --out runs/fuzz

Each case's result is appended to OUT/results.jsonl as it finishes (a failure with its traceback); OUT/summary.json
and the printed summary give the cases run, the failures by message, the floors refused and the mix covered.
Rerun one case with ``--first-seed SEED --cases 1``.
"""

import argparse
import collections
import json
import sys
import time

from symnav.fuzz import campaign
from symnav.io import atomic_write_json, ensure_writable_dir

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--minutes", type=float, default=10.0, help="stop starting cases after this long")
parser.add_argument("--first-seed", type=int, default=0)
parser.add_argument("--cases", type=int, default=10**9, help="at most this many cases")
parser.add_argument("--max-steps", type=int, default=300, help="episode length is drawn in [max/4, max]")
parser.add_argument("--out", default="runs/fuzz")
args = parser.parse_args()

out = ensure_writable_dir(args.out)
t0 = time.perf_counter()
results = campaign(range(args.first_seed, args.first_seed + args.cases), args.max_steps, 60.0 * args.minutes, out)
failures = [r for r in results if not r.ok]
summary = {
    "cases": len(results),
    "seeds": [args.first_seed, args.first_seed + len(results) - 1],
    "steps": sum(r.steps_done for r in results),
    "wall_s": round(time.perf_counter() - t0, 1),
    "failed": len(failures),
    "failures": collections.Counter(r.failure.splitlines()[0] if r.failure else "" for r in failures).most_common(),
    "failed_seeds": [r.case.seed for r in failures],
    "refused_floors": len([r for r in results if r.refused]),
    "cases_off_the_map": len([r for r in results if r.off_map_steps]),
    "cases_with_unreachable_goals": len([r for r in results if r.unreachable_steps]),
    "by_floor": collections.Counter(r.case.floor for r in results),
    "by_policy": collections.Counter(r.case.policy for r in results),
    "by_pose_mode": collections.Counter(r.case.pose_mode for r in results),
    "noise_on": sum(r.case.noise for r in results),
}
atomic_write_json(out / "summary.json", summary)
print(json.dumps(summary, indent=1))
sys.exit(1 if failures else 0)
