#!/usr/bin/env bash
# The imitation + PPO recipe (docs/training.md, "Imitation"): for each POLICY given, DAgger on the oracle's labels
# (IMITATION_STEPS), then PPO fine-tuning from its export (PPO_STEPS, critic warm-up, lower lr), on
# DOMAIN/train with SEED. Each stage resumes from its last checkpoint, so re-running after a kill (or in the next
# session) continues where it stopped; a finished stage only re-exports its policy/ folder. Two lanes use the two
# cores:
#   nohup scripts/train_imitation_ppo.sh ans s-ans e-ans > runs/lane-a.log 2>&1 &
#   nohup scripts/train_imitation_ppo.sh s-ans-fc fbe-rl g-ans > runs/lane-b.log 2>&1 &
set -euo pipefail
cd "$(dirname "$0")/.."
SYMNAV=${SYMNAV:-.venv/bin/symnav}
DOMAIN=${DOMAIN:-procedural-small}
SEED=${SEED:-0}
TEACHER=${TEACHER:-oracle}
IMITATION_STEPS=${IMITATION_STEPS:-400000}
PPO_STEPS=${PPO_STEPS:-100000}
IMITATION=${IMITATION:-"imitation.augment=true"}
FINETUNE=${FINETUNE:-"ppo.lr=5e-05 ppo.critic_warmup=10"}
for policy in "$@"; do
  out="runs/imitation-ppo/$DOMAIN/$policy/seed$SEED"
  sets=()
  for s in $IMITATION; do sets+=(--set "$s"); done
  "$SYMNAV" imitate --policy "$policy" --teacher "$TEACHER" --scenes "$DOMAIN/train" --steps "$IMITATION_STEPS" \
    --envs 4 --seed "$SEED" "${sets[@]}" --out "$out/imitation"
  sets=()
  for s in $FINETUNE; do sets+=(--set "$s"); done
  "$SYMNAV" train --policy "$policy" --init "$out/imitation/policy" --scenes "$DOMAIN/train" \
    --steps "$PPO_STEPS" --envs 4 --seed "$SEED" "${sets[@]}" --out "$out/ppo"
done
