"""Train a benchmark's missing runs in lanes, one per core, without evaluating anything (docs/experiments.md).

``symnav reproduce BENCHMARK --train-missing`` trains the runs whose weights are not shipped one after another,
then evaluates. On a machine with two cores, two lanes of this script train two runs at once: each takes the next
run, in the benchmark file's order, that is neither shipped nor claimed by another lane
(:func:`symnav.experiments.runs.claimed`), trains it with the benchmark's recipe (resumably: a killed lane's run
goes on from its last checkpoint, a finished one only re-exports) and ships it into the checkpoint layout, until
none is left. ``scripts/evaluate_ready.py`` evaluates the runs as they are shipped; ``symnav reproduce`` then
finds everything done and writes the report.

    nohup .venv/bin/python scripts/train_missing.py benchmarks/paper-imitation.yaml > runs/lane-a.log 2>&1 &
    nohup .venv/bin/python scripts/train_missing.py benchmarks/paper-imitation.yaml > runs/lane-b.log 2>&1 &
"""

import argparse

from symnav.experiments.runs import claimed, is_shipped, train_runs, training_runs
from symnav.experiments.spec import load_benchmark

parser = argparse.ArgumentParser()
parser.add_argument("benchmark", help="a benchmark file, e.g. benchmarks/paper-imitation.yaml")
args = parser.parse_args()

spec = load_benchmark(args.benchmark)
for run, scenes in training_runs(spec):
    if is_shipped(spec, run):
        continue
    with claimed(spec, run) as mine:
        if mine and not is_shipped(spec, run):
            train_runs(spec, [(run, scenes)], progress=True)
            print(f"shipped {run.label} into {run.shipped(spec)}", flush=True)
print(f"no run of {spec.name} is left to train here (the others are shipped or claimed by another lane)")
