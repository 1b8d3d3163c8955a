"""The benchmark file of ``symnav reproduce``: the committed one loads, and every bad one is one sentence, exit 2,
before anything is trained or written."""

from __future__ import annotations

from pathlib import Path

import pytest

from symnav.cli import main
from symnav.experiments.runs import evaluations, training_runs
from symnav.experiments.spec import load_benchmark

PAPER = Path(__file__).resolve().parents[2] / "benchmarks" / "paper.yaml"


def test_the_committed_benchmark_is_the_papers_protocol():
    spec = load_benchmark(PAPER)
    assert (spec.steps, spec.seeds, spec.training.steps, spec.analysis.rotations) == (1000, 5, 500_000, 24)
    runs = [c.label for c, _ in training_runs(spec)]
    assert {"ans@procedural-small#2", "s-ans@procedural-small#2", "ans@mp3d#0", "s-ans@mp3d#0"} <= set(runs)
    pairs = {(c.label, test) for c, test in evaluations(spec)}
    for test in ("procedural-small/test", "mp3d/test", "s3dis/all"):
        for label in ("fbe", "frontier", "random", "fbe-rl@procedural-small#0", "s-ans-fc@procedural-small#0",
                      "s-ans@procedural-small#1", "g-ans@procedural-small#0"):
            assert (label, test) in pairs
    assert ("s-ans@mp3d#0", "procedural-small/test") in pairs and len(pairs) == len(evaluations(spec))


@pytest.mark.parametrize("text, words", [
    ("name: x\ntabel2: {}\n", "tabel2"),
    ("name: x\ntable2: {policies: [teleport]}\n", "teleport"),
    ("name: x\ntable2: {policies: [fbe], tests: [nowhere/test]}\nablation: {policies: []}\n"
     "appendix: {policies: []}\nanalysis: {critic_policies: [], symmetry_policies: []}\npaths: {policies: []}\n",
     "nowhere/test"),
    ("name: x\nseeds: 0\n", "seeds 0"),
    ("name: x\ntable2: {policies: [s-ans]}\n", "training section has no such run"),
])
def test_a_bad_benchmark_is_one_sentence_and_writes_nothing(text, words, tmp_path, capsys):
    path = tmp_path / "bench.yaml"
    path.write_text(text)
    assert main(["reproduce", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("error: ") and "\n" not in err and words in err
    assert not (tmp_path / "out").exists()


def test_a_missing_benchmark_file(tmp_path, capsys):
    assert main(["reproduce", str(tmp_path / "nope.yaml"), "--out", str(tmp_path / "out")]) == 2
    assert "does not exist" in capsys.readouterr().err
