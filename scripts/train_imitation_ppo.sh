#!/usr/bin/env bash
# The imitation + PPO runs of benchmarks/paper-imitation.yaml, one training lane (resumable; one per core).
cd "$(dirname "$0")/.." && exec "${SYMNAV:-.venv/bin/symnav}" reproduce "benchmarks/paper-imitation.yaml" --lane "$@"
