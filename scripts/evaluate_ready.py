"""Evaluate a benchmark's ready policies beside training lanes: ``symnav reproduce BENCHMARK --ready-only``.

    python scripts/evaluate_ready.py BENCHMARK.yaml OUT [WORKERS]
"""

import sys

from symnav.cli import main

benchmark, out, *workers = sys.argv[1:]
sys.exit(main(["reproduce", benchmark, "--out", out, "--ready-only", *(["--workers", *workers] if workers else [])]))
