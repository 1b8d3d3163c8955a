"""The fuzz campaign (docs/reliability.md) on hypothesis: generated floors, starts, policies, noise and pose
modes through the whole agent stack (symnav.testing.fuzz, profile ``campaign``), failures shrunk to a minimal case.

    python scripts/fuzz.py --examples 500 --minutes 10 --out runs/fuzz
    python scripts/fuzz.py --replay runs/fuzz/failures/0/case.json

Hypothesis runs of --batch examples (seeds --seed, --seed + 1, ...; run r pins the r-th policy and floor kind,
in turn) follow each other until --examples have run or --minutes have passed. Each distinct failure, shrunk, is
written to OUT/failures/N/ (case.json, error.txt with hypothesis' report and the traceback, floor/ as a ROS map);
OUT/summary.json and the printed summary give the examples and steps run (shrinking included), the failures, the
floors refused and the mix covered. Exit status 1 if anything failed.
"""

import argparse
import json
import sys
import traceback
from pathlib import Path

from symnav.testing.fuzz import FuzzCase, campaign, run_case

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--examples", type=int, default=500, help="at most this many examples (shrinking included)")
parser.add_argument("--minutes", type=float, default=float("inf"), help="start no hypothesis run after this long")
parser.add_argument("--seed", type=int, default=0, help="the first hypothesis run's seed")
parser.add_argument("--batch", type=int, default=4, help="examples per hypothesis run (each pins a policy and floor)")
parser.add_argument("--max-steps", type=int, default=300, help="episodes run 1 to this many steps")
parser.add_argument("--out", default="runs/fuzz")
parser.add_argument("--replay", metavar="CASE_JSON", help="rerun one case written by a campaign, and stop")
args = parser.parse_args()

if args.replay:
    case = FuzzCase.from_json(json.loads(Path(args.replay).read_text()))
    print(case)
    try:
        print(run_case(case))
    except Exception:
        traceback.print_exc()
        sys.exit(1)
    sys.exit(0)
summary = campaign(args.examples, args.seed, args.out, args.max_steps, args.minutes, args.batch)
print(json.dumps({k: v for k, v in summary.items() if k != "failures"}, indent=1))
for failure in summary["failures"]:
    print(f"FAILED {failure['failure']}: shrunk case in {failure['folder']}")
sys.exit(1 if summary["failed"] else 0)
