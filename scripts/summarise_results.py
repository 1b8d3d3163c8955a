"""Print a Markdown table of every results.json under a folder: split, policy (the results' folder under it, e.g.
``imitation-ppo/s-ans`` for a recipe's network), the area and the coverage ratio as mean +- std over the seeds (the
ratio computed from the floors where a results.json predates it, symnav.eval.coverage).

With ``--against POLICY`` a last column says, per split, whether each policy's mean exceeds POLICY's by more than
the sum of both standard deviations (the learned policies' test against random, issue 4).
"""

import argparse
import json
import sys
from pathlib import Path

from symnav.eval.evaluate import completed

parser = argparse.ArgumentParser()
parser.add_argument("folder")
parser.add_argument("--against", help="policy to compare every other one with, e.g. random")
args = parser.parse_args()

rows = []
for path in sorted(Path(args.folder).rglob("results.json")):
    res = json.loads(path.read_text())
    cfg, summary = res["config"], res["summary"]
    if not res.get("complete", True):  # an evaluation with failed episodes is never summarised as a result
        print(f"skipped {path}: {summary['failed']} episodes failed (see failed.jsonl beside it)", file=sys.stderr)
        continue
    label = str(path.parent.relative_to(args.folder))
    ratio = completed(res)["summary"]["coverage"]
    rows.append((cfg["scenes"], label, summary["mean"], summary["std"], ratio, len(summary["per_seed_mean"]),
                 len(res["episodes"])))
base = {split: (mean, std) for split, policy, mean, std, *_ in rows if policy == args.against}
extra = f" | beats {args.against} by > sum of stds" if args.against else ""
print(f"| split | policy | area at T=1000 (m2), mean +- std over seeds | coverage ratio (%) | seeds "
      f"| episodes{extra} |")
print("|---|---|---|---|---|---|" + ("---|" if args.against else ""))
for split, policy, mean, std, ratio, seeds, n in rows:
    verdict = ""
    if args.against and split in base and policy != args.against:
        margin = mean - base[split][0] - (std + base[split][1])
        verdict = f" | {'yes' if margin > 0 else 'no'} ({margin:+.1f})"
    elif args.against:
        verdict = " | "
    print(f"| {split} | {policy} | {mean:.1f} +- {std:.1f} | {100 * ratio['mean']:.1f} +- {100 * ratio['std']:.1f} "
          f"| {seeds} | {n}{verdict} |")
