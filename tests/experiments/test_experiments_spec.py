"""The benchmark file of ``symnav reproduce``: the committed one loads, and every bad one is one sentence, exit 2,
before anything is trained or written."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import pytest

from symnav.cli import main
from symnav.experiments.runs import evaluations, shipped_digests, training_runs
from symnav.experiments.spec import load_benchmark

PAPER = Path(__file__).resolve().parents[2] / "benchmarks" / "paper.yaml"
IMITATION = PAPER.with_name("paper-imitation.yaml")
EXPLORERS = PAPER.with_name("frontier-gain.yaml")
TEACHER = PAPER.with_name("imitation-gain.yaml")
# a benchmark of classical policies only, with no ablation, appendix, analysis or paths
CLASSICAL = ("name: x\ntable2: {policies: [frontier], tests: [procedural-small/test]}\nablation: {policies: []}\n"
             "appendix: {policies: []}\nanalysis: {critic_policies: [], symmetry_policies: []}\n"
             "paths: {policies: []}\n")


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


def test_the_imitation_benchmark_is_the_same_experiments_with_the_imitation_recipe():
    paper, spec = load_benchmark(PAPER), load_benchmark(IMITATION)
    t = spec.training
    assert (t.recipe, t.teacher, t.imitation_steps, t.steps) == ("imitation-ppo", "oracle", 400_000, 100_000)
    assert [(s.algorithm, s.steps, s.settings.get("teacher")) for s in t.recipe_stages] == [
        ("imitation", 400_000, "oracle"), ("ppo", 100_000, None)]
    assert t.recipe_stages[0].settings["augment"] and t.recipe_stages[1].settings["lr"] == 5e-05
    assert t.imitation.augment and (t.ppo.lr, t.ppo.critic_warmup) == (5e-05, 10)
    assert paper.training.recipe_name == "ppo" and [s.algorithm for s in paper.training.recipe_stages] == ["ppo"]
    assert "oracle" in spec.table2.policies and set(paper.table2.policies) <= set(spec.table2.policies)
    assert spec.table2.tests == ("procedural-small/test", "procedural-large/test", "mp3d/test", "s3dis/all")
    assert (spec.ablation, spec.appendix, spec.analysis, spec.paths) == (
        paper.ablation, paper.appendix, paper.analysis, paper.paths)
    labels = {c.label for c, _ in training_runs(spec)}
    for policy in ("ans", "s-ans", "s-ans-fc"):
        assert {f"{policy}@procedural-small#{k}" for k in range(3)} <= labels
    shipped = {c.label: c.shipped(spec) for c, _ in training_runs(spec)}
    assert shipped["s-ans@mp3d#0"] == Path("checkpoints/imitation-ppo/mp3d/s-ans/seed0")


def test_orderings_come_from_the_benchmark_file_and_are_evaluated(tmp_path):
    path = tmp_path / "bench.yaml"
    path.write_text(PAPER.read_text().replace("orderings:\n", "orderings:\n  - {claim: mine, chain: [random, g-ans, "
                                                               "s-ans@mp3d], tests: [procedural-large/test]}\n"))
    spec = load_benchmark(path)
    mine = spec.orderings[0]
    assert (mine.claim, mine.members("procedural-small")) == (
        "mine", [("random", "procedural-small"), ("g-ans", "procedural-small"), ("s-ans", "mp3d")])
    pairs = {(c.label, test) for c, test in evaluations(spec)}
    assert {("random", "procedural-large/test"), ("g-ans@procedural-small#0", "procedural-large/test"),
            ("s-ans@mp3d#0", "procedural-large/test")} <= pairs
    assert [o.claim for o in load_benchmark(PAPER).orderings][:3] == [
        "Table 2, in distribution", "Table 2, out of distribution", "the ablation"]


def test_the_explorers_benchmark_judges_both_predictors_beside_table_2_reusing_the_imitation_evaluations(monkeypatch):
    monkeypatch.chdir(PAPER.parents[1])  # the checkpoints and results folders it names are the repository's
    spec, imitation = load_benchmark(EXPLORERS), load_benchmark(IMITATION)
    assert (spec.name, spec.steps, spec.seeds, spec.agent, spec.table2.tests) == (
        "frontier-gain", 1000, 5, imitation.agent, imitation.table2.tests)
    assert replace(spec.training, runs=()) == replace(imitation.training, runs=())  # the shipped weights' recipe
    assert {c.label for c, _ in training_runs(spec)} == {f"{p}@procedural-small#{k}" for p in ("s-ans", "s-ans-fc")
                                                         for k in range(3)}
    e = spec.explorers
    assert (e.policy, e.predictors, e.default, e.baseline) == ("frontier-gain", "checkpoints/predictor", "p4-unet",
                                                               "frontier")
    assert [(r.arch, r.seeds) for r in e.runs] == [("p4-unet", (0, 1, 2)), ("plain-unet", (0, 1, 2))]
    assert spec.reuse == ("results/paper-imitation",) and not spec.orderings
    assert not (spec.ablation.policies or spec.appendix.policies or spec.analysis.critic_policies
                or spec.analysis.symmetry_policies or spec.paths.policies)
    pairs = {(c.label, test) for c, test in evaluations(spec)}
    assert len(pairs) == 4 * (3 + 2 * 3 + 2 * 3) == len(evaluations(spec))  # classical, learned, explorers
    assert ("frontier-gain[plain-unet#2]", "s3dis/all") in pairs and ("s-ans@procedural-small#2", "mp3d/test") in pairs
    # reproduce checks the shipped networks against the benchmark's weights.json: paper-imitation's weights
    recorded = json.loads(Path("results/frontier-gain/weights.json").read_text())
    imitation_weights = json.loads(Path("results/paper-imitation/weights.json").read_text())
    assert recorded == shipped_digests(spec) == {label: imitation_weights[label] for label in recorded}


def test_the_teacher_benchmark_is_the_imitation_recipe_with_the_gain_explorer_as_teacher(monkeypatch):
    monkeypatch.chdir(PAPER.parents[1])
    spec, imitation = load_benchmark(TEACHER), load_benchmark(IMITATION)
    t, o = spec.training, imitation.training
    assert (t.teacher, o.teacher) == ("frontier-gain", "oracle")
    assert replace(t, teacher="oracle", runs=(), train_dir="", checkpoints="") == replace(
        o, runs=(), train_dir="", checkpoints="")  # the same recipe and budgets, another teacher
    assert t.checkpoints != o.checkpoints and t.train_dir != o.train_dir  # never the oracle-taught runs' folders
    runs = [c for c, _ in training_runs(spec)]
    assert {c.label for c in runs} == {"s-ans-fc@procedural-small#0", "s-ans@procedural-small#0"}
    assert not shipped_digests(spec)  # not trained yet: reproduce names them with --train-missing
    assert spec.reuse == spec.compare == ("results/paper-imitation",)
    assert {c.label for c, _ in evaluations(spec)} == {"frontier", "frontier-gain", *(c.label for c in runs)}


@pytest.mark.parametrize("text, words", [
    ("name: x\nexplorers: {runs: [{arch: resnet}]}\n", "explorers run arch 'resnet'"),
    ("name: x\nexplorers: {policy: frontier}\n", "explorers.policy 'frontier'"),
    ("name: x\nexplorers: {baseline: frontier-gain-oracle}\n", "explorers.baseline 'frontier-gain-oracle'"),
    ("name: x\nexplorers: {runs: [{arch: plain-unet}]}\n", "explorers.default 'p4-unet'"),
    (CLASSICAL + "explorers: {predictors: no/such/folder, runs: [{arch: p4-unet, seeds: [2]}]}\n",
     "not shipped in 'no/such/folder/p4-unet/seed2'; train a p4-unet predictor with seed 2 into that folder"),
    (CLASSICAL + "reuse: [no/such/results]\n", "reuses evaluations of 'no/such/results'"),
    ("name: x\ntabel2: {}\n", "tabel2"),
    ("name: x\ntable2: {policies: [teleport]}\n", "teleport"),
    ("name: x\ntable2: {policies: [fbe], tests: [nowhere/test]}\nablation: {policies: []}\n"
     "appendix: {policies: []}\nanalysis: {critic_policies: [], symmetry_policies: []}\npaths: {policies: []}\n",
     "nowhere/test"),
    ("name: x\nseeds: 0\n", "seeds 0"),
    ("name: x\ntable2: {policies: [s-ans]}\n", "training section has no such run"),
    ("name: x\ntraining: {recipe: dagger}\n", "training.recipe 'dagger'"),
    ("name: x\ntraining: {recipe: imitation-ppo}\n", "needs training.imitation_steps"),
    ("name: x\ntraining: {recipe: imitation-ppo, imitation_steps: 10, teacher: fbe}\n", "training.teacher 'fbe'"),
    ("name: x\norderings: [{chain: [s-ans], tests: [mp3d/test]}]\n", "at least two policies"),
    ("name: x\norderings: [{chain: [fbe, teleport], tests: [mp3d/test]}]\n", "teleport"),
    ("name: x\norderings: [{chain: [fbe, random], tests: [nowhere/test]}]\n", "nowhere/test"),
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
