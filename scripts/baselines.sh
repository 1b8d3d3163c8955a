#!/usr/bin/env bash
# The classical baselines of the README's table, five seeds, T=1000 (symnav validate; resumable).
cd "$(dirname "$0")/.." && exec "${SYMNAV:-.venv/bin/symnav}" validate --scenes procedural-small/test mp3d/test --policies fbe frontier random --seeds 5 --out results/baselines "$@"
