#!/usr/bin/env bash
# Ship the finished seed-0 training runs of scripts/train_all.sh as checkpoints/procedural-small/<policy>/ (the
# weights-only export: model.safetensors, config.json with budget, wall time and seed, curve.csv, curve.png), then
# compare every shipped policy with random, fbe and frontier on procedural-small/val (3 seeds, noise on, T=1000).
# Resumable; re-run after more training runs finish.
set -euo pipefail
cd "$(dirname "$0")/.."
SYMNAV=${SYMNAV:-.venv/bin/symnav}
for policy in ans s-ans e-ans g-ans fbe-rl s-ans-fc; do
  run="runs/train/procedural-small/$policy-seed0"
  [ -f "$run/policy/config.json" ] || continue
  # a finished run only re-exports: the same command as scripts/train_all.sh
  "$SYMNAV" train --policy "$policy" --scenes procedural-small/train --steps 500000 --envs 4 --seed 0 --out "$run"
  mkdir -p checkpoints/procedural-small
  rm -rf "checkpoints/procedural-small/$policy.tmp"
  cp -r "$run/policy" "checkpoints/procedural-small/$policy.tmp"
  # new weights make the earlier validation of this policy stale
  cmp -s "$run/policy/model.safetensors" "checkpoints/procedural-small/$policy/model.safetensors" \
    || rm -rf "results/val/$policy"
  rm -rf "checkpoints/procedural-small/$policy"
  mv "checkpoints/procedural-small/$policy.tmp" "checkpoints/procedural-small/$policy"
done
for policy in random fbe frontier ans s-ans e-ans g-ans fbe-rl s-ans-fc; do
  case $policy in random|fbe|frontier) ;; *) [ -f "checkpoints/procedural-small/$policy/config.json" ] || continue ;; esac
  "$SYMNAV" evaluate --policy "$policy" --scenes procedural-small/val --seeds 3 --out "results/val/$policy"
done
.venv/bin/python scripts/summarise_results.py results/val --against random
