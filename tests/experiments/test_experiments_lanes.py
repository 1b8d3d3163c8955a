"""What the shell scripts did, as commands (symnav.experiments.lanes): a training lane skips shipped and claimed
runs, a recipe's stages are shipped under each stage's recipe (stale validations removed), validations land in the
scripts' folders and resume, and the summary table is the scripts' table."""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

import pytest

from symnav.cli import main
from symnav.experiments import lanes
from symnav.experiments.runs import Contender
from symnav.experiments.spec import load_benchmark

ROOT = Path(__file__).resolve().parents[2]
BENCHMARK = """\
name: lanes
training:
  recipe: imitation-ppo
  imitation_steps: 200
  steps: 200
  train_dir: {root}/runs
  checkpoints: {root}/checkpoints
  runs:
    - {{policy: ans, scenes: "procedural:small:5", seeds: [0, 1]}}
    - {{policy: s-ans, scenes: "procedural:small:5"}}
table2: {{policies: [fbe, ans, s-ans], tests: ["procedural:small:1"]}}
ablation: {{policies: [fbe]}}
appendix: {{policies: [random], trained_on: procedural-small, tests: ["procedural:small:1"]}}
analysis: {{critic_policies: [], symmetry_policies: [], states_from: fbe, rotations: 4, episodes: 1, states: 3}}
paths: {{scenes: "procedural:small:1", episodes: [0], policies: [fbe], layouts: ["procedural-small/test"]}}
orderings: []
"""


@pytest.fixture
def spec(tmp_path):
    path = tmp_path / "lanes.yaml"
    path.write_text(BENCHMARK.format(root=tmp_path))
    return load_benchmark(path)


def export(folder: Path, weights: bytes) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "config.json").write_text("{}")
    (folder / "model.safetensors").write_bytes(weights)


def test_a_lane_trains_the_runs_neither_shipped_nor_claimed(spec, tmp_path, monkeypatch):
    trained = []
    monkeypatch.setattr(lanes, "train_runs", lambda spec, runs, progress: trained.extend(r.label for r, _ in runs))
    export(Contender("ans", "procedural-small", 1).shipped(spec), b"w")  # shipped
    claim = Contender("s-ans", "procedural-small", 0).run_folder(spec) / "claim.pid"
    claim.parent.mkdir(parents=True)
    claim.write_text(str(os.getpid()))  # a live lane holds it
    assert lanes.train_lane(spec, progress=False) == ["ans@procedural-small#0"] == trained


def test_every_stage_is_shipped_under_its_recipe_and_new_weights_drop_stale_validations(spec, tmp_path):
    run = Contender("ans", "procedural-small", 0)
    export(run.stage_folder(spec, "imitation") / "policy", b"imitated")
    export(run.stage_folder(spec, "ppo") / "policy", b"fine-tuned")
    val = tmp_path / "val"
    stale = [val / "imitation" / "ans", val / "imitation-argmax" / "ans", tmp_path / "val-mp3d" / "imitation" / "ans"]
    kept = val / "imitation-ppo" / "ans"
    for folder in (*stale, kept):
        folder.mkdir(parents=True)
    assert lanes.stage_recipes(spec) == ["imitation", "imitation-ppo"]
    shipped = lanes.ship_stages(spec, val)
    checkpoints = tmp_path / "checkpoints"
    assert shipped == [checkpoints / "imitation/procedural-small/ans/seed0",
                       checkpoints / "imitation-ppo/procedural-small/ans/seed0"]
    assert (shipped[0] / "model.safetensors").read_bytes() == b"imitated"
    assert not any(folder.exists() for folder in stale[:2] + stale[2:]) and not kept.exists()
    kept.mkdir(parents=True)
    assert lanes.ship_stages(spec, val) == [] and kept.exists()  # the same weights: nothing to do


def test_validations_land_in_one_folder_a_split_resume_and_make_the_table(tmp_path, capsys):
    out = tmp_path / "baselines"
    argv = ["validate", "--scenes", "procedural:small:0", "procedural:small:1", "--policies", "random", "fbe",
            "--seeds", "2", "--steps", "30", "--workers", "1", "--against", "random", "--out", str(out)]
    assert main(argv) == 0
    table = capsys.readouterr().out.splitlines()
    assert table[0].startswith("| split | policy | area at T=30 (m2)") and len(table) == 2 + 4
    assert table[2].startswith("| procedural:small:0 | procedural:small:0/fbe | ")
    assert table[2].endswith(" | 2 | 2 |  |")  # per split, random is another folder: no verdict
    log = out / "procedural:small:1" / "random" / "episodes.jsonl"
    before = log.read_text()
    assert main(argv) == 0 and log.read_text() == before  # resumed: every episode already done


def test_the_summary_table_of_committed_results_and_a_failed_evaluation_named(tmp_path):
    for policy in ("random", "fbe"):
        shutil.copytree(ROOT / "results" / "val" / policy, tmp_path / policy)
    broken = tmp_path / "frontier"
    shutil.copytree(ROOT / "results" / "val" / "frontier", broken)
    results = json.loads((broken / "results.json").read_text())
    (broken / "results.json").write_text(json.dumps({**results, "complete": False,
                                                     "summary": {**results["summary"], "failed": 2}}))
    lines = lanes.summary_table(tmp_path, against="random").splitlines()
    assert lines[0] == ("| split | policy | area at T=1000 (m2), mean +- std over seeds | coverage ratio (%) | seeds "
                        "| episodes | beats random by > sum of stds |")
    assert lines[2].startswith("| procedural-small/val | fbe | ") and lines[2].endswith(") |")
    assert lines[3].startswith("| procedural-small/val | random | ") and lines[3].endswith("|  |")
    assert lines[4] == f"skipped {broken / 'results.json'}: 2 episodes failed (see failed.jsonl beside it)"


def test_lane_and_ready_only_are_one_or_the_other(capsys):
    assert main(["reproduce", "benchmarks/paper.yaml", "--lane", "--ready-only"]) == 2
    assert "argument --ready-only: not allowed with argument --lane" in capsys.readouterr().err


def test_ready_evaluations_run_first_and_the_others_once_their_runs_are_shipped(spec, tmp_path, monkeypatch):
    done = []
    monkeypatch.setattr(lanes, "evaluate", lambda cfg, folder, workers, progress: done.append((cfg.policy, workers)))

    def ship_all(seconds):  # while the lane waits, every run is shipped
        for run in ("ans", 0), ("ans", 1), ("s-ans", 0):
            export(Contender(run[0], "procedural-small", run[1]).shipped(spec), b"w")

    monkeypatch.setattr(lanes.time, "sleep", ship_all)
    lanes.evaluate_ready(spec, tmp_path / "out", workers=1, wait_s=0)
    assert done[:2] == [("fbe", 1), ("random", 1)]  # one worker beside the training
    assert done[2:] == [("ans", os.cpu_count())] * 2 + [("s-ans", os.cpu_count())]  # every core once all shipped
