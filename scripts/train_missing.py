"""One training lane of a benchmark's missing runs: ``symnav reproduce BENCHMARK --lane`` (docs/experiments.md)."""

import sys

from symnav.cli import main

sys.exit(main(["reproduce", *sys.argv[1:], "--lane"]))
