#!/usr/bin/env bash
# Ship finished seed-0 training runs as checkpoints/<recipe>/procedural-small/<policy>/seed0/ (the weights-only
# export: model.safetensors, config.json with recipe, teacher, budgets, wall time and seed, curve.csv, curve.png),
# then compare every shipped policy with random, fbe, frontier and the teachers on procedural-small/val (3 seeds,
# noise on, T=1000) in results/val/<recipe>/<policy>. Resumable; re-run after more training runs finish.
#   RECIPE=ppo            runs/train/procedural-small/<policy>-seed0 (scripts/train_all.sh)
#   RECIPE=imitation-ppo  runs/imitation-ppo/procedural-small/<policy>/seed0/{imitation,ppo}
#                         (scripts/train_imitation_ppo.sh): ships both the imitation phase (recipe imitation)
#                         and the fine-tuned policy (recipe imitation-ppo)
# Every network is evaluated twice: sampling its goals (the paper's rule) into $VAL/<recipe>/<policy>, and taking
# its most likely goal (--deterministic) into $VAL/<recipe>-argmax/<policy>; MODES="sample" or "argmax" picks one.
# SPLIT and VAL pick another validation split and its folder, POLICIES the networks evaluated there, e.g.
#   SPLIT=mp3d/val VAL=results/val-mp3d POLICIES="s-ans s-ans-fc" scripts/ship_and_validate.sh
set -euo pipefail
cd "$(dirname "$0")/.."
SYMNAV=${SYMNAV:-.venv/bin/symnav}
RECIPE=${RECIPE:-imitation-ppo}
SPLIT=${SPLIT:-procedural-small/val}
VAL=${VAL:-results/val}
POLICIES=${POLICIES:-"ans s-ans e-ans g-ans fbe-rl s-ans-fc"}
MODES=${MODES:-"sample argmax"}
ship() {  # ship RUN_POLICY_FOLDER RECIPE POLICY
  local dest="checkpoints/$2/procedural-small/$3/seed0"
  [ -f "$1/config.json" ] || return 0
  mkdir -p "$(dirname "$dest")"
  rm -rf "$dest.tmp"
  cp -r "$1" "$dest.tmp"
  # new weights make the earlier validation of this policy stale
  cmp -s "$1/model.safetensors" "$dest/model.safetensors" 2>/dev/null || rm -rf results/val*/"$2/$3" results/val*/"$2-argmax/$3"
  rm -rf "$dest"
  mv "$dest.tmp" "$dest"
}
recipes=()
for policy in ans s-ans e-ans g-ans fbe-rl s-ans-fc; do
  case $RECIPE in
    ppo) ship "runs/train/procedural-small/$policy-seed0/policy" ppo "$policy"; recipes=(ppo) ;;
    imitation-ppo)
      ship "runs/imitation-ppo/procedural-small/$policy/seed0/imitation/policy" imitation "$policy"
      ship "runs/imitation-ppo/procedural-small/$policy/seed0/ppo/policy" imitation-ppo "$policy"
      recipes=(imitation imitation-ppo) ;;
    *) echo "RECIPE must be ppo or imitation-ppo, not '$RECIPE'" >&2; exit 2 ;;
  esac
done
for policy in random fbe frontier oracle; do
  "$SYMNAV" evaluate --policy "$policy" --scenes "$SPLIT" --seeds 3 --out "$VAL/$policy"
done
for recipe in "${recipes[@]}"; do
  for policy in $POLICIES; do
    folder="checkpoints/$recipe/procedural-small/$policy/seed0"
    [ -f "$folder/config.json" ] || continue
    for mode in $MODES; do
      case $mode in
        sample) "$SYMNAV" evaluate --policy "$policy" --checkpoint "$folder" --scenes "$SPLIT" --seeds 3 \
                  --out "$VAL/$recipe/$policy" ;;
        argmax) "$SYMNAV" evaluate --policy "$policy" --checkpoint "$folder" --scenes "$SPLIT" --seeds 3 \
                  --deterministic --out "$VAL/$recipe-argmax/$policy" ;;
        *) echo "MODES holds sample and/or argmax, not '$mode'" >&2; exit 2 ;;
      esac
    done
  done
done
.venv/bin/python scripts/summarise_results.py "$VAL" --against random
