#!/usr/bin/env bash
# The non-learned baselines of the README's table: fbe, frontier and random, noise on, T=1000, five seeds, on
# mp3d/test and procedural-small/test (needs `symnav data fetch` for mp3d). Resumable: re-run to finish.
set -euo pipefail
cd "$(dirname "$0")/.."
SYMNAV=${SYMNAV:-.venv/bin/symnav}
for split in procedural-small/test mp3d/test; do
  for policy in fbe frontier random; do
    "$SYMNAV" evaluate --policy "$policy" --scenes "$split" --seeds 5 --out "results/baselines/$split/$policy"
  done
done
.venv/bin/python scripts/summarise_results.py results/baselines
