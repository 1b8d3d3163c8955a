#!/usr/bin/env bash
# A short imitation + PPO run of s-ans-fc on procedural-small/train, then its evaluation on procedural-small/val:
# the shipped recipe (docs/training.md, "Imitation") at a small budget. With the defaults it takes about half an
# hour on two cores; the sizes are settings:
#   IMITATE_STEPS=20000 PPO_STEPS=4000 ENVS=2 SEEDS=1 OUT=runs/train-small bash examples/train_small.sh
# EXTRA takes more --set options for both stages (the tests pass a 50-step episode).
set -euo pipefail
SYMNAV=${SYMNAV:-symnav}
POLICY=${POLICY:-s-ans-fc}
IMITATE_STEPS=${IMITATE_STEPS:-20000}
PPO_STEPS=${PPO_STEPS:-4000}
ENVS=${ENVS:-2}
SEEDS=${SEEDS:-1}
OUT=${OUT:-runs/train-small}
read -r -a EXTRA <<< "${EXTRA:-}"

# 1. DAgger on the labels of the privileged oracle (it sees the true floor; only the teacher does)
$SYMNAV imitate --policy "$POLICY" --teacher oracle --scenes procedural-small/train --steps "$IMITATE_STEPS" \
  --envs "$ENVS" --out "$OUT/imitation" "${EXTRA[@]}"
# 2. PPO from that export, the critic trained alone for its first updates
$SYMNAV train --policy "$POLICY" --init "$OUT/imitation/policy" --scenes procedural-small/train \
  --steps "$PPO_STEPS" --envs "$ENVS" --set ppo.critic_warmup=10 --out "$OUT/ppo" "${EXTRA[@]}"
# 3. its evaluation, T=1000, noise on, as every table of the README is measured
$SYMNAV evaluate --policy "$POLICY" --checkpoint "$OUT/ppo/policy" --scenes procedural-small/val \
  --seeds "$SEEDS" --out "$OUT/eval" ${EVAL_STEPS:+--steps "$EVAL_STEPS"}
