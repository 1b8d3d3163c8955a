"""Print a Markdown table of every results.json under a folder: split, policy, mean +- std over the seeds."""

import json
import sys
from pathlib import Path

rows = []
for path in sorted(Path(sys.argv[1]).rglob("results.json")):
    res = json.loads(path.read_text())
    cfg, summary = res["config"], res["summary"]
    rows.append((cfg["scenes"], cfg["policy"], summary["mean"], summary["std"], len(summary["per_seed_mean"]),
                 len(res["episodes"])))
print("| split | policy | area at T=1000 (m2), mean +- std over seeds | seeds | episodes |")
print("|---|---|---|---|---|")
for split, policy, mean, std, seeds, n in rows:
    print(f"| {split} | {policy} | {mean:.1f} +- {std:.1f} | {seeds} | {n} |")
