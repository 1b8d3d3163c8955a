"""Training lanes of a benchmark (``symnav.experiments.runs.claimed``): two lanes never train one run at once, and
a killed lane's run is taken over."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

from symnav.experiments.runs import Contender, claimed
from symnav.experiments.spec import load_benchmark

BENCHMARK = """\
name: lanes
training:
  steps: 200
  train_dir: {train}
  runs:
    - {{policy: ans, scenes: "procedural:small:5"}}
table2: {{policies: [fbe, ans], tests: ["procedural:small:1"]}}
ablation: {{policies: [fbe]}}
appendix: {{policies: [random], trained_on: procedural-small, tests: ["procedural:small:1"]}}
analysis: {{critic_policies: [], symmetry_policies: [], states_from: fbe, rotations: 4, episodes: 1, states: 3}}
paths: {{scenes: "procedural:small:1", episodes: [0], policies: [fbe], layouts: ["procedural-small/test"]}}
orderings: []
"""


def test_a_claimed_run_is_refused_to_a_second_lane_and_a_dead_lanes_claim_is_taken_over(tmp_path):
    path = tmp_path / "lanes.yaml"
    path.write_text(BENCHMARK.format(train=tmp_path / "runs"))
    spec = load_benchmark(path)
    run = Contender("ans", "procedural-small", 0)
    claim = tmp_path / "runs" / "procedural-small" / "ans" / "seed0" / "claim.pid"
    with claimed(spec, run) as mine:
        assert mine and claim.read_text() == str(os.getpid())
        with claimed(spec, run) as second:  # this process's own claim is a live one
            assert not second
        assert claim.exists()
    assert not claim.exists()
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True)
    claim.write_text(dead.stdout.strip())  # a lane killed while training
    with claimed(spec, run) as mine:
        assert mine and claim.read_text() == str(os.getpid())
    assert not Path(claim).exists()
