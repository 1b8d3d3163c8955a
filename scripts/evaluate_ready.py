"""Run the evaluations of a benchmark file whose policies are ready, without training anything, while runs train.

``symnav reproduce`` evaluates what is shipped and stops at runs whose weights are missing. On a machine whose
training leaves a core idle (PPO's update is single-threaded), this script fills the same evaluation folders beside
the training: classical policies and every run shipped into the checkpoint layout (``scripts/ship_and_validate.sh``
ships finished seed-0 runs), one worker, in the order of the tables, looking again every few minutes for runs
shipped since, until every evaluation is done; once every run is shipped, it uses every core. ``symnav reproduce``
later finds them done (evaluations resume episode by episode and are tied to their weights).

    nohup .venv/bin/python scripts/evaluate_ready.py benchmarks/paper.yaml results/paper > runs/eval_ready.log 2>&1 &
"""

from __future__ import annotations

import os
import sys
import time

from symnav.eval.evaluate import evaluate
from symnav.experiments.reproduce import claim
from symnav.experiments.runs import eval_config, eval_folder, evaluations, is_shipped, training_runs
from symnav.experiments.spec import load_benchmark


def main(benchmark: str, out: str, workers: int = 1, wait_s: int = 300) -> None:
    spec = load_benchmark(benchmark)
    folder = claim(out, spec)
    waiting = evaluations(spec)
    while waiting:
        ready = [(c, test) for c, test in waiting if is_shipped(spec, c)]
        for contender, test in ready:
            training = not all(is_shipped(spec, run) for run, _ in training_runs(spec))
            evaluate(eval_config(spec, contender, test), eval_folder(folder, contender, test),
                     workers=workers if training else os.cpu_count(), progress=False)
            print(f"done {contender.label} on {test}", flush=True)
        waiting = [pair for pair in waiting if pair not in ready]
        if waiting and not ready:
            time.sleep(wait_s)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2], *(int(a) for a in sys.argv[3:]))
