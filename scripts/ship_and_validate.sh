#!/usr/bin/env bash
# Ship the imitation + PPO stages of the seed-0 runs and validate them beside the classical policies (symnav validate).
cd "$(dirname "$0")/.." && exec "${SYMNAV:-.venv/bin/symnav}" validate --benchmark benchmarks/paper-imitation.yaml --scenes procedural-small/val --policies random fbe frontier oracle --modes sample argmax --seeds 3 --against random --out results/val "$@"
