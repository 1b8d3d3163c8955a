"""The runs and evaluations of a benchmark: two training lanes never train one run at once and a killed lane's run
is taken over (``claimed``); an explorer with each predictor is a contender; identical evaluations of a reuse
folder are copied."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

from symnav.eval.evaluate import evaluate
from symnav.experiments.runs import (
    Contender,
    claimed,
    eval_config,
    eval_folder,
    evaluations,
    explorer_rows,
    reuse_evaluations,
)
from symnav.experiments.spec import BenchmarkSpec, load_benchmark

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


EXPLORERS = """\
name: {name}
steps: {steps}
seeds: 2
table2: {{policies: [frontier, random], tests: ["procedural:small:0"]}}
explorers: {{predictors: {predictors}, runs: [{{arch: p4-unet, seeds: [0, 1]}}]}}
ablation: {{policies: []}}
appendix: {{policies: []}}
analysis: {{critic_policies: [], symmetry_policies: []}}
paths: {{policies: [], layouts: []}}
reuse: [{reuse}]
"""


def explorers_benchmark(tmp_path: Path, predictors: Path, name: str = "explorers", steps: int = 40,
                        reuse: Path | str = "") -> BenchmarkSpec:
    path = tmp_path / f"{name}.yaml"
    path.write_text(EXPLORERS.format(name=name, steps=steps, predictors=predictors, reuse=reuse))
    return load_benchmark(path)


def test_an_explorer_with_each_predictor_is_a_contender_evaluated_with_that_predictors_folder(tmp_path,
                                                                                              tiny_predictors):
    spec = explorers_benchmark(tmp_path, tiny_predictors)
    explorers = [Contender("frontier-gain", seed=k, predictor="p4-unet") for k in (0, 1)]
    assert explorer_rows(spec) == [("p4-unet", explorers)]
    test = "procedural:small:0"
    assert evaluations(spec) == [(Contender("frontier"), test), (Contender("random"), test),
                                 *((c, test) for c in explorers)]
    assert [c.label for c in explorers] == ["frontier-gain[p4-unet#0]", "frontier-gain[p4-unet#1]"]
    assert eval_folder(tmp_path, explorers[1], test) == tmp_path / "eval" / "frontier-gain-p4-unet-seed1" / (
        "procedural_small_0")
    cfg = eval_config(spec, explorers[1], test)
    assert (cfg.policy, cfg.checkpoint, cfg.options) == (
        "frontier-gain", None, {"predictor": str(tiny_predictors / "p4-unet" / "seed1")})


def test_an_identical_evaluation_of_a_reuse_folder_is_copied_and_a_differing_one_is_not(tmp_path, tiny_predictors):
    test = "procedural:small:0"
    source = tmp_path / "source"
    first = explorers_benchmark(tmp_path, tiny_predictors, name="first")
    frontier, explorer = Contender("frontier"), Contender("frontier-gain", seed=0, predictor="p4-unet")
    made = {c: evaluate(eval_config(first, c, test), eval_folder(source, c, test), workers=1, progress=False)
            for c in (frontier, explorer)}
    shorter = explorers_benchmark(tmp_path, tiny_predictors, name="shorter", steps=20)
    evaluate(eval_config(shorter, Contender("random"), test), eval_folder(source, Contender("random"), test),
             workers=1, progress=False)  # another T: another evaluation
    moved = tmp_path / "moved"  # the same predictors in another folder: the same weights, the same evaluations
    shutil.copytree(tiny_predictors, moved)
    spec = explorers_benchmark(tmp_path, moved, name="second", reuse=source)
    out = tmp_path / "out"
    copied = reuse_evaluations(spec, out)
    assert [(c, t) for c, t, _ in copied] == [(frontier, test), (explorer, test)]
    assert not eval_folder(out, Contender("random"), test).exists()
    assert not list((out / "eval").rglob("*.partial"))
    for c in (frontier, explorer):
        log = eval_folder(out, c, test) / "episodes.jsonl"
        assert log.read_bytes() == (eval_folder(source, c, test) / "episodes.jsonl").read_bytes()
        again = evaluate(eval_config(spec, c, test), eval_folder(out, c, test), workers=1, progress=False)
        assert again["episodes"] == made[c]["episodes"] and again["summary"] == made[c]["summary"]
    assert reuse_evaluations(spec, out) == []  # what out holds is never replaced
    other = tmp_path / "other"  # other weights under the same name are not reused
    shutil.copytree(moved, other)
    shutil.rmtree(other / "p4-unet" / "seed0")
    shutil.copytree(moved / "p4-unet" / "seed1", other / "p4-unet" / "seed0")
    retrained = explorers_benchmark(tmp_path, other, name="third", reuse=source)
    assert [c for c, _, _ in reuse_evaluations(retrained, tmp_path / "out3")] == [frontier]
