"""Run the evaluations of a benchmark file whose policies are ready, without training anything.

``symnav reproduce`` trains first and evaluates after. On a machine whose training leaves a core idle (PPO's update
is single-threaded), this script fills the same evaluation folders beside the training: classical policies and
every finished run, one worker, in the order of the tables, looking again every few minutes for runs that have
finished since, until every evaluation is done; once no run is left to train, it uses every core. ``symnav
reproduce`` later finds them done (evaluations resume episode by episode and are tied to their weights).

    nohup .venv/bin/python scripts/evaluate_ready.py benchmarks/paper.yaml results/paper > runs/eval_ready.log 2>&1 &
"""

from __future__ import annotations

import os
import sys
import time

from symnav.eval.evaluate import evaluate
from symnav.experiments.reproduce import claim
from symnav.experiments.runs import eval_config, eval_folder, evaluations, is_trained, training_runs
from symnav.experiments.spec import load_benchmark


def main(benchmark: str, out: str, workers: int = 1, wait_s: int = 300) -> None:
    spec = load_benchmark(benchmark)
    folder = claim(out, spec)
    waiting = evaluations(spec)
    while waiting:
        ready = [(c, test) for c, test in waiting if is_trained(spec, c)]
        for contender, test in ready:
            training = not all(is_trained(spec, run) for run, _ in training_runs(spec))
            evaluate(eval_config(spec, contender, test), eval_folder(folder, contender, test),
                     workers=workers if training else os.cpu_count(), progress=False)
            print(f"done {contender.label} on {test}", flush=True)
        waiting = [pair for pair in waiting if pair not in ready]
        if waiting and not ready:
            time.sleep(wait_s)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2], *(int(a) for a in sys.argv[3:]))
