"""``symnav reproduce`` end to end on a tiny benchmark: training, shipping, evaluation, analyses, figures, report in
Chromium, a second run that redoes nothing, and one after retraining that redoes what the new weights change; and,
without training, shipped weights of another SHA-256 and missing weights refused."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest
from browser_helpers import not_blank

from symnav.cli import main
from symnav.errors import SymnavError
from symnav.experiments.reproduce import reproduce
from symnav.io import sha256_file

TINY = """\
name: tiny
steps: 100
seeds: 2
training:
  steps: 200
  envs: 2
  train_dir: {train}
  checkpoints: {checkpoints}
  env: {{episode_steps: 100}}
  ppo: {{rollout: 2}}
  runs:
    - {{policy: ans, seeds: [0, 1], scenes: "procedural:small:5"}}
    - {{policy: s-ans, scenes: "procedural:small:5"}}
    - {{policy: ans, domain: other, scenes: "procedural:small:6"}}
table2:
  policies: [fbe, ans, s-ans, random]
  tests: ["procedural:small:1", "procedural:small:2"]
ablation: {{policies: [ans, s-ans]}}
appendix: {{policies: [ans], trained_on: other, tests: ["procedural:small:2"]}}
analysis: {{critic_policies: [ans, s-ans], symmetry_policies: [ans, s-ans], rotations: 4, episodes: 1, states: 3}}
paths: {{scenes: "procedural:small:1", episodes: [0], policies: [ans, s-ans], layouts: ["procedural-small/test"],
         layouts_per_domain: 2}}
orderings:
  - {{claim: "Table 2", chain: [s-ans, ans, fbe], tests: ["procedural:small:1", "procedural:small:2"]}}
  - {{claim: "appendix", chain: [ans@other, fbe], tests: ["procedural:small:2"]}}
"""


def told(capsys) -> str:
    """What reproduce wrote on stderr but its stage lines ("reproduce NAME: ..."): its notes and errors."""
    return "\n".join(line for line in capsys.readouterr().err.strip().splitlines() if not line.startswith("reproduce "))


@pytest.fixture(scope="module")
def tiny_report(tmp_path_factory):
    root = tmp_path_factory.mktemp("reproduce")
    spec = root / "tiny.yaml"
    spec.write_text(TINY.format(train=root / "train", checkpoints=root / "checkpoints"))
    report = reproduce(spec, root / "out", workers=1, progress=False, train_missing=True)
    return root, spec, report


@pytest.mark.slow
def test_results_hold_every_evaluation_of_the_tables(tiny_report):
    root, _, report = tiny_report
    records = json.loads((root / "out" / "results.json").read_text())
    pairs = {(r["label"], r["test"]) for r in records}
    tests = ["procedural:small:1", "procedural:small:2"]
    labels = ["fbe", "random", "ans@procedural-small#0", "ans@procedural-small#1", "s-ans@procedural-small#0"]
    assert pairs == {(label, t) for label in labels for t in tests} | {("ans@other#0", "procedural:small:2")}
    for r in records:
        assert len(r["episodes"]) == 2 and len(r["summary"]["per_seed_mean"]) == 2
        assert 0 < r["summary"]["mean"] < 200 and r["episodes"][0]["area_seen_m2"][-1][0] == 100
    assert (root / "out" / "figures" / "paths.png").is_file() and report.stat().st_size > 50_000
    markdown = (root / "out" / "tables.md").read_text()
    assert markdown.startswith("**Area seen at T=100 (m2) and coverage ratio (% of the seeable area), trained on "
                               "procedural-small (the paper's Table 2)**")
    assert "| policy | procedural:small:1 | procedural:small:2 | paper |" in markdown
    assert "**Ablation: area seen at T=100 (m2) and coverage ratio (% of the seeable area), trained on " in markdown
    for r in records:  # both metrics in every record and summary
        assert 0 < r["episodes"][0]["final_coverage"] <= 1.05 and r["episodes"][0]["seeable_m2"] > 0
        assert 0 < r["summary"]["coverage"]["mean"] <= 1.05
    shipped = root / "checkpoints" / "ppo" / "procedural-small" / "ans" / "seed1" / "model.safetensors"
    assert json.loads((root / "out" / "weights.json").read_text())["ans@procedural-small#1"] == sha256_file(shipped)
    assert "| ans@procedural-small#0 |" in markdown and "ans trained on other" in markdown


@pytest.mark.slow
def test_the_report_renders_in_chromium(tiny_report, chromium_driver):
    from selenium.webdriver.common.by import By

    _, _, report = tiny_report
    driver = chromium_driver
    driver.get(report.resolve().as_uri())
    ids = [s.get_attribute("id") for s in driver.find_elements(By.CSS_SELECTOR, "section")]
    assert ids[:2] == ["set-up", "table-2"] and ids[-1] == "where-symnav-departs-from-the-paper"
    table2 = driver.find_element(By.CSS_SELECTOR, "#table-2 table.results")
    rows = [[td.text for td in tr.find_elements(By.TAG_NAME, "td")]
            for tr in table2.find_elements(By.CSS_SELECTOR, "tbody tr")]
    # four policies and ANS over its two training seeds; the paper's column beside ours
    assert [r[0] for r in rows] == ["fbe", "ans (training seed 0)", "s-ans", "random", "ans (training seeds 0, 1)"]
    assert rows[0][-1] == "26.5 / 69.6" and all("±" in c for r in rows for c in r[1:3])
    assert len(driver.find_elements(By.CSS_SELECTOR, "table.results")) >= 7
    images = driver.execute_script(
        "return Array.from(document.images).map(i => [i.complete, i.naturalWidth, i.naturalHeight]);")
    # two ablation curves, two critic heat maps per test set, paths, layouts
    assert len(images) == 2 + 4 + 2 and all(ok and w > 0 and h > 0 for ok, w, h in images)
    goal_tables = driver.find_elements(By.CSS_SELECTOR, "#what-the-actors-learned-to-choose table.results")
    assert [len(t.find_elements(By.CSS_SELECTOR, "tbody tr")) for t in goal_tables] == [2, 2]
    orderings = driver.find_element(By.CSS_SELECTOR, "#the-paper-s-orderings table.results")
    rows = [[td.text for td in tr.find_elements(By.TAG_NAME, "td")]
            for tr in orderings.find_elements(By.CSS_SELECTOR, "tbody tr")]
    assert [r[:3] for r in rows] == [["s-ans > ans > fbe", "Table 2", "procedural:small:1"],
                                     ["s-ans > ans > fbe", "Table 2", "procedural:small:2"],
                                     ["ans@other > fbe", "appendix", "procedural:small:2"]]
    assert all(r[4] in ("holds", "does not hold", "not resolved") for r in rows)
    assert rows[0][3].startswith("s-ans > ans: ") and "; ans > fbe: " in rows[0][3]
    not_blank(driver.get_screenshot_as_png(), min_colours=200, min_ink=0.02)


@pytest.mark.slow
def test_a_second_run_redoes_nothing_and_another_benchmark_is_refused(tiny_report):
    root, spec, report = tiny_report
    watched = [root / "checkpoints" / "ppo" / "procedural-small" / "ans" / "seed0" / "model.safetensors",
               *sorted((root / "out" / "eval").rglob("episodes.jsonl")), root / "out" / "figures" / "paths.png",
               *sorted((root / "out" / "analysis").rglob("*.json"))]
    before = {p: p.stat().st_mtime_ns for p in watched}
    reproduce(spec, root / "out", workers=1, progress=False)
    assert {p: p.stat().st_mtime_ns for p in watched} == before
    with pytest.raises(SymnavError, match="holds a different benchmark"):
        reproduce(spec, root / "out", ["seeds=3"], workers=1, progress=False)


@pytest.mark.slow
def test_shipped_weights_that_are_not_the_recorded_ones_are_refused_and_change_nothing(tiny_report, capsys):
    import torch

    from symnav.policy.checkpoint import load_policy, save_policy

    root, spec, report = tiny_report
    shipped = root / "checkpoints" / "ppo" / "procedural-small" / "ans" / "seed0"
    before = root / "ans-seed0-as-shipped"
    shutil.copytree(shipped, before)
    model, cfg, extra = load_policy(shipped)
    with torch.no_grad():
        for parameter in model.parameters():
            parameter.mul_(-1.0)
    save_policy(shipped, model, cfg, extra)  # other weights where the shipped ones were
    stamp = report.stat().st_mtime_ns
    assert main(["reproduce", str(spec), "--out", str(root / "out"), "--workers", "1"]) == 2
    err = told(capsys)
    assert err.startswith("error: the weights of ans@procedural-small#0 in ") and "\n" not in err
    assert "are not the weights its results were made with" in err and "weights.json" in err
    assert report.stat().st_mtime_ns == stamp
    for name in ("model.safetensors", "config.json"):
        shutil.copy(before / name, shipped / name)
    shutil.rmtree(before)


@pytest.mark.slow
def test_a_run_trained_anew_is_evaluated_and_analysed_again(tiny_report):
    """A run whose shipped folder is gone trains again with --train-missing (here it only re-exports its finished
    run); where its new weights differ from out/weights.json, what out holds of them is made again."""
    root, spec, _ = tiny_report
    marker = root / "out" / "weights.json"
    digests = json.loads(marker.read_text())
    marker.write_text(json.dumps({**digests, "ans@procedural-small#0": "0" * 64}))  # as if other weights made it
    shutil.rmtree(root / "checkpoints" / "ppo" / "procedural-small" / "ans" / "seed0")
    goals = root / "out" / "analysis" / "procedural_small_1" / "goals.json"
    retrained = sorted((root / "out" / "eval" / "ans-procedural-small-seed0").rglob("episodes.jsonl"))
    untouched = sorted((root / "out" / "eval" / "fbe").rglob("episodes.jsonl"))
    before = {p: p.stat().st_mtime_ns for p in [*retrained, *untouched, goals]}
    reproduce(spec, root / "out", workers=1, progress=False, train_missing=True)
    after = {p: p.stat().st_mtime_ns for p in before}
    assert all(after[p] != before[p] for p in [*retrained, goals]) and all(after[p] == before[p] for p in untouched)
    assert json.loads(marker.read_text()) == digests


CLASSICAL = """\
name: classical
steps: 20
seeds: 2
table2: {policies: [fbe, random], tests: ["procedural:small:1"]}
ablation: {policies: [fbe]}
appendix: {policies: [random], trained_on: procedural-small, tests: ["procedural:small:1"]}
analysis: {critic_policies: [], symmetry_policies: [], states_from: fbe, rotations: 4, episodes: 1, states: 3}
paths: {scenes: "procedural:small:1", episodes: [0], policies: [fbe], layouts: ["procedural-small/test"]}
"""


def test_a_failed_episode_stops_the_benchmark_before_any_report_and_keeps_the_rest(tmp_path, monkeypatch):
    from symnav.eval import evaluate as module

    start = module.start_episode

    def fbe_seed_one_raises(cfg, seed, index, policy):
        if cfg.policy == "fbe" and seed == 1:
            raise RuntimeError("boom")
        return start(cfg, seed, index, policy)

    monkeypatch.setattr(module, "start_episode", fbe_seed_one_raises)
    spec, out = tmp_path / "classical.yaml", tmp_path / "out"
    spec.write_text(CLASSICAL)
    out.mkdir()
    (out / "report.html").write_text("an earlier, complete report")
    with pytest.raises(SymnavError, match=r"1 evaluation episodes failed, so benchmark 'classical' is incomplete.*"
                                          r"fbe on procedural:small:1: 1 \(see .*failed.jsonl\)"):
        reproduce(spec, out, workers=1, progress=False)
    assert not (out / "report.html").exists() and not (out / "results.json").exists()
    fbe, rand = (json.loads((out / "eval" / p / "procedural_small_1" / "results.json").read_text())
                 for p in ("fbe", "random"))
    assert not fbe["complete"] and len(fbe["episodes"]) == 1 and rand["complete"] and len(rand["episodes"]) == 2


LEARNED = """\
name: shipped
steps: 20
seeds: 2
training:
  steps: 200
  envs: 1
  env: {episode_steps: 100}
  ppo: {rollout: 2}
  train_dir: runs/train
  runs: [{policy: ans, scenes: "procedural:small:5"}, {policy: s-ans, scenes: "procedural:small:5"}]
table2: {policies: [fbe, ans, s-ans], tests: ["procedural:small:1"]}
ablation: {policies: [fbe]}
appendix: {policies: [random], trained_on: procedural-small, tests: ["procedural:small:1"]}
analysis: {critic_policies: [], symmetry_policies: [], states_from: fbe, rotations: 4, episodes: 1, states: 3}
paths: {scenes: "procedural:small:1", episodes: [0], policies: [fbe], layouts: ["procedural-small/test"]}
"""


def ship_untrained(policy: str, wall_s: float) -> str:
    """An untrained network shipped as a finished run of LEARNED's recipe (200 PPO steps of 100-step episodes,
    one environment) into ./checkpoints; its weights' SHA-256."""
    import torch

    from symnav.config import to_dict
    from symnav.env import EnvConfig
    from symnav.policy.checkpoint import save_policy
    from symnav.policy.networks import build_global_policy
    from symnav.rl.ppo import PPOConfig

    torch.manual_seed(0)
    model = build_global_policy(policy)
    run = {"policy": policy, "algorithm": "ppo", "ppo": to_dict(PPOConfig(rollout=2)), "envs": 1, "seed": 0,
           "ranks": 1, "env": to_dict(EnvConfig(episode_steps=100))}
    folder = save_policy(f"checkpoints/ppo/procedural-small/{policy}/seed0", model, model.cfg,
                         {"recipe": "ppo", "steps": 200, "budget_steps": 200, "wall_s": wall_s, "run": run})
    return sha256_file(folder / "model.safetensors")


def test_shipped_weights_of_another_sha_than_the_benchmarks_weights_json_are_refused(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    Path("shipped.yaml").write_text(LEARNED)
    digests = {"ans@procedural-small#0": ship_untrained("ans", 36.0), "s-ans@procedural-small#0": "f" * 64}
    ship_untrained("s-ans", 36.0)
    Path("results/shipped").mkdir(parents=True)
    Path("results/shipped/weights.json").write_text(json.dumps(digests))  # what the committed results were made with
    assert main(["reproduce", "shipped.yaml", "--out", "out", "--workers", "1"]) == 2
    err = told(capsys)
    assert err.startswith("error: the weights of s-ans@procedural-small#0 in 'checkpoints/ppo/procedural-small/s-ans/"
                          "seed0' have SHA-256 ") and "\n" not in err
    assert "but 'results/shipped/weights.json' records ffffffffffff... for them" in err
    assert not Path("out").exists() and not Path("runs").exists()


def test_missing_weights_are_named_with_their_training_time_and_nothing_trains_without_train_missing(
        tmp_path, monkeypatch, capsys):
    """The shipped s-ans trained 200 steps in 6 minutes, so ANS, whose own rate is unknown here, is estimated at
    s-ans's rate; the shipped runs and the classical policies are evaluated, and no report is written."""
    monkeypatch.chdir(tmp_path)
    Path("shipped.yaml").write_text(LEARNED)
    ship_untrained("s-ans", 360.0)
    assert main(["reproduce", "shipped.yaml", "--out", "out", "--workers", "1"]) == 2
    err = told(capsys).splitlines()
    assert err[0].startswith("note: benchmark 'shipped' evaluates 1 training runs whose weights are not shipped")
    assert err[-1].startswith("error: benchmark 'shipped' evaluates 1 training runs whose weights are not shipped in "
                              "checkpoints/ppo/: ans@procedural-small#0 (about 6 min), about 6 min of training "
                              "here in all")
    assert "pass --train-missing to train only those" in err[-1] and "no report was written" in err[-1]
    assert not Path("runs").exists() and not Path("out/report.html").exists() and not Path("out/results.json").exists()
    done = {p.parent.parent.name for p in Path("out/eval").rglob("results.json")}
    assert done == {"fbe", "random", "s-ans-procedural-small-seed0"}
    assert json.loads(Path("out/weights.json").read_text()) == {
        "s-ans@procedural-small#0": sha256_file(Path("checkpoints/ppo/procedural-small/s-ans/seed0/model.safetensors"))}


def test_a_shipped_run_of_another_budget_is_refused_naming_it(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    Path("shipped.yaml").write_text(LEARNED.replace("  steps: 200\n", "  steps: 400\n"))
    ship_untrained("ans", 36.0)
    assert main(["reproduce", "shipped.yaml", "--out", "out"]) == 2
    err = told(capsys)
    assert err.startswith("error: shipped run 'checkpoints/ppo/procedural-small/ans/seed0' was trained with 200 ppo "
                          "steps, or with other settings, where benchmark 'shipped' trains 400 ppo steps")
    assert "\n" not in err and not Path("out").exists()


def _other_benchmark(folder, name, recipe, test, mean):
    """A results folder of benchmark ``name`` (recipe ``recipe``) holding one record of ans seed 1 on ``test``."""
    from symnav.config import to_dict
    from symnav.experiments.spec import BenchmarkSpec, TrainingSpec

    folder.mkdir(parents=True)
    training = TrainingSpec(recipe=recipe, imitation_steps=400 if recipe == "imitation-ppo" else 0)
    (folder / "benchmark.json").write_text(json.dumps(to_dict(BenchmarkSpec(name=name, training=training))))
    episodes = [{"scene": "procedural:small:4", "seed": s, "final_area_m2": a} for s, a in ((0, mean - 5),
                                                                                            (1, mean + 5))]
    record = {"label": "ans@procedural-small#1", "policy": "ans", "trained_on": "procedural-small",
              "training_seed": 1, "test": test, "config": {"seeds": 2, "agent": {}},
              "episodes": episodes, "summary": {"mean": mean, "std": 7.07}}
    (folder / "results.json").write_text(json.dumps([record]))


def test_the_other_recipes_results_are_read_with_their_coverage_ratio(tmp_path):
    """A results folder of another benchmark (its recipe from benchmark.json), written before the coverage ratio,
    gives its records keyed like this benchmark's contenders, with the ratio computed from the floors."""
    from symnav.experiments.reproduce import compared_results
    from symnav.experiments.runs import Contender
    from symnav.experiments.spec import BenchmarkSpec

    other = tmp_path / "results" / "other"
    _other_benchmark(other, "other", "imitation-ppo", "procedural-small/test", 35.0)
    spec = BenchmarkSpec(name="this", compare=(str(other), str(tmp_path / "results" / "empty")))
    [(name, results)] = compared_results(spec, tmp_path / "results" / "this")
    assert name == "other (imitation + PPO)"
    result = results[(Contender("ans", "procedural-small", 1), "procedural-small/test")]
    assert 0 < result["summary"]["coverage"]["mean"] < 1 and result["summary"]["mean"] == pytest.approx(35.0)


def test_benchmarks_of_one_recipe_share_a_column(tmp_path):
    """Two compared benchmarks of one recipe (``paper`` and ``paper-large``) make one column holding both's tests,
    the first folder's record kept where both hold one contender on one test; another recipe keeps its own."""
    from symnav.experiments.reproduce import compared_results
    from symnav.experiments.runs import Contender
    from symnav.experiments.spec import BenchmarkSpec

    folders = [tmp_path / name for name in ("small", "large", "again", "imitation")]
    _other_benchmark(folders[0], "small", "ppo", "procedural-small/test", 35.0)
    _other_benchmark(folders[1], "large", "ppo", "procedural-large/test", 80.0)
    _other_benchmark(folders[2], "again", "ppo", "procedural-small/test", 50.0)
    _other_benchmark(folders[3], "imitation", "imitation-ppo", "procedural-small/test", 40.0)
    spec = BenchmarkSpec(name="this", compare=tuple(map(str, folders)))
    (ppo, ppo_results), (imitation, _) = compared_results(spec, tmp_path / "this")
    assert (ppo, imitation) == ("small + large + again (PPO only)", "imitation (imitation + PPO)")
    ans = Contender("ans", "procedural-small", 1)
    assert set(ppo_results) == {(ans, "procedural-small/test"), (ans, "procedural-large/test")}
    assert ppo_results[(ans, "procedural-small/test")]["summary"]["mean"] == pytest.approx(35.0)
    assert ppo_results[(ans, "procedural-large/test")]["summary"]["mean"] == pytest.approx(80.0)


def test_reproduce_says_how_many_episodes_it_will_evaluate_and_how_long_they_take_here(tmp_path):
    from symnav.experiments.reproduce import evaluation_plan
    from symnav.experiments.spec import load_benchmark

    spec = load_benchmark(Path(__file__).resolve().parents[2] / "benchmarks" / "paper-imitation.yaml")
    assert evaluation_plan(spec, tmp_path, workers=2) == (
        f"68 evaluations of 16,200 episodes, 0 done in {tmp_path}: 16,200 to run, about 3.6 h on 2 workers here "
        "(1.6 CPU s an episode)")
    log = tmp_path / "eval" / "frontier" / "mp3d" / "test" / "episodes.jsonl"
    log.parent.mkdir(parents=True)
    log.write_text("{}\n" * 250)
    assert evaluation_plan(spec, tmp_path, workers=1).startswith("68 evaluations of 16,200 episodes, 250 done in ")


@pytest.mark.slow
def test_reproduce_says_what_each_stage_does(tiny_report, capsys):
    root, spec, _ = tiny_report
    capsys.readouterr()
    reproduce(spec, root / "out", workers=1, progress=True)
    said = [line for line in capsys.readouterr().err.splitlines() if line.startswith("reproduce ")]
    assert len(said) == 5 and said[0].startswith("reproduce tiny: checking the SHA-256 of the shipped ")
    assert said[1].endswith(f"done in {root / 'out'}: nothing left to evaluate")
    assert [line.split(": ", 1)[1].split(" ")[0] for line in said[2:]] == ["analysing", "drawing", "writing"]


EXPLORERS = """\
name: {name}
steps: 60
seeds: 2
table2: {{policies: [frontier, random], tests: ["procedural:small:0", "procedural:small:1"]}}
explorers:
  predictors: {predictors}
  runs: [{{arch: p4-unet, seeds: [0, 1]}}, {{arch: plain-unet, seeds: [0]}}]
ablation: {{policies: []}}
appendix: {{policies: []}}
analysis: {{critic_policies: [], symmetry_policies: []}}
paths: {{policies: [], layouts: []}}
reuse: [{reuse}]
compare: [{reuse}]
"""


def test_an_explorers_benchmark_tables_each_predictor_and_the_must_hold_rule_and_reuses_what_another_ran(
        tmp_path, tiny_predictors, capsys):
    """No training, analysis, ablation or paths: only the evaluations, their tables, and a second benchmark that
    copies the first one's identical evaluations instead of running them."""
    first = tmp_path / "first.yaml"
    first.write_text(EXPLORERS.format(name="first", predictors=tiny_predictors, reuse=""))
    report = reproduce(first, tmp_path / "a", workers=1, progress=False)
    markdown = (tmp_path / "a" / "tables.md").read_text()
    for row in ("frontier-gain[p4-unet#0]", "frontier-gain[p4-unet#1]", "frontier-gain[p4-unet] (seeds 0, 1)",
                "frontier-gain[plain-unet#0]"):
        assert f"| {row} | " in markdown
    assert "**Explorers: paired ratio over frontier**" in markdown
    table2, explorers = [line for line in markdown.splitlines() if line.startswith("| policy | ")][:2]
    assert explorers == table2 and table2.endswith(" | paper |")  # an explorer's row reads as Table 2's
    rule = markdown[markdown.index("**Must hold: frontier-gain[p4-unet] against frontier**"):].splitlines()
    assert rule[2].startswith("| test | frontier-gain[p4-unet] (m2) | frontier (m2) | difference | sum of stds |")
    assert [line.split(" | ")[0] for line in rule[4:6]] == ["| procedural:small:0", "| procedural:small:1"]
    assert all(line.split(" | ")[5] in ("holds", "fails") for line in rule[4:6])
    html = report.read_text()
    assert "Ablation" not in markdown and not any(
        title in html for title in ("Critic invariance", "Symmetries measured", "Paths and layouts", "orderings"))
    assert not (tmp_path / "a" / "analysis").exists() and not (tmp_path / "a" / "figures").exists()
    records = json.loads((tmp_path / "a" / "results.json").read_text())
    assert {(r["label"], r["predictor"], r["training_seed"]) for r in records if r["predictor"]} == {
        ("frontier-gain[p4-unet#0]", "p4-unet", 0), ("frontier-gain[p4-unet#1]", "p4-unet", 1),
        ("frontier-gain[plain-unet#0]", "plain-unet", 0)}

    second = tmp_path / "second.yaml"
    second.write_text(EXPLORERS.format(name="second", predictors=tiny_predictors, reuse=tmp_path / "a"))
    capsys.readouterr()
    reproduce(second, tmp_path / "b", workers=1, progress=True)
    assert "reproduce second: copied 10 identical evaluations from " in capsys.readouterr().err
    logs = sorted((tmp_path / "a" / "eval").rglob("episodes.jsonl"))
    assert len(logs) == 10 and all(
        log.read_bytes() == (tmp_path / "b" / log.relative_to(tmp_path / "a")).read_bytes() for log in logs)
    assert (tmp_path / "b" / "tables.md").read_text().startswith(markdown.rstrip())  # then the side-by-side table
    from symnav.experiments.reproduce import compared_results
    from symnav.experiments.runs import Contender
    from symnav.experiments.spec import load_benchmark

    (_, compared), = compared_results(load_benchmark(second), tmp_path / "b")
    assert (Contender("frontier-gain", seed=1, predictor="p4-unet"), "procedural:small:1") in compared
