#!/usr/bin/env bash
# Every training run of the README and of benchmarks/paper.yaml, one after another (two CPU cores run one at a
# time best): the six networks on procedural-small/train (seed 0), ANS and S-ANS with seeds 1 and 2, and ANS and
# S-ANS on mp3d/train. Each run resumes from its last checkpoint, so re-running after a kill (or in the next
# session) continues where it stopped; a finished run only re-exports its policy/ folder.
#   nohup scripts/train_all.sh > runs/train_all.log 2>&1 &
set -euo pipefail
cd "$(dirname "$0")/.."
SYMNAV=${SYMNAV:-.venv/bin/symnav}
STEPS=${STEPS:-500000}
run() {  # run DOMAIN POLICY SEED
  "$SYMNAV" train --policy "$2" --scenes "$1/train" --steps "$STEPS" --envs 4 --seed "$3" \
    --out "runs/train/$1/$2-seed$3"
}
for policy in s-ans-fc s-ans ans fbe-rl e-ans g-ans; do run procedural-small "$policy" 0; done
for seed in 1 2; do for policy in ans s-ans; do run procedural-small "$policy" "$seed"; done; done
for policy in ans s-ans; do run mp3d "$policy" 0; done
