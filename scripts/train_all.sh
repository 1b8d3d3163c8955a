#!/usr/bin/env bash
# The PPO-only runs of benchmarks/paper.yaml, one training lane (resumable; start one per core): symnav reproduce --lane.
cd "$(dirname "$0")/.." && exec "${SYMNAV:-.venv/bin/symnav}" reproduce "benchmarks/paper.yaml" --lane "$@"
