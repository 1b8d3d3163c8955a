"""``symnav reproduce`` end to end on a tiny benchmark: training, evaluation, analyses, figures, report in Chromium,
a second run that redoes nothing, and one after retraining that redoes what the new weights change."""

from __future__ import annotations

import json

import pytest
from browser_helpers import not_blank

from symnav.errors import SymnavError
from symnav.experiments.reproduce import reproduce

TINY = """\
name: tiny
steps: 100
seeds: 2
training:
  steps: 200
  envs: 2
  train_dir: {train}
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
"""


@pytest.fixture(scope="module")
def tiny_report(tmp_path_factory):
    root = tmp_path_factory.mktemp("reproduce")
    spec = root / "tiny.yaml"
    spec.write_text(TINY.format(train=root / "train"))
    report = reproduce(spec, root / "out", workers=1, progress=False)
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
    assert markdown.startswith("**Area seen at T=100 (m2), trained on procedural-small (the paper's Table 2)**")
    assert "| policy | procedural:small:1 | procedural:small:2 | paper |" in markdown
    assert "**Ablation: area seen at T=100 (m2), trained on procedural-small**" in markdown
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
    orderings = driver.find_element(By.ID, "the-paper-s-orderings").text
    for test in ("procedural:small:1", "procedural:small:2"):  # one verdict per ordering and test set, with numbers
        assert f"s-ans > ans on {test}: " in orderings and f"s-ans > ans > fbe on {test}: " in orderings
    assert sum(orderings.count(f": {v} (") for v in ("holds", "does not hold", "not resolved")) == 4
    not_blank(driver.get_screenshot_as_png(), min_colours=200, min_ink=0.02)


@pytest.mark.slow
def test_a_second_run_redoes_nothing_and_another_benchmark_is_refused(tiny_report):
    root, spec, report = tiny_report
    watched = [root / "train" / "procedural-small" / "ans-seed0" / "policy" / "model.safetensors",
               *sorted((root / "out" / "eval").rglob("episodes.jsonl")), root / "out" / "figures" / "paths.png",
               *sorted((root / "out" / "analysis").rglob("*.json"))]
    before = {p: p.stat().st_mtime_ns for p in watched}
    reproduce(spec, root / "out", workers=1, progress=False)
    assert {p: p.stat().st_mtime_ns for p in watched} == before
    with pytest.raises(SymnavError, match="holds a different benchmark"):
        reproduce(spec, root / "out", ["seeds=3"], workers=1, progress=False)


@pytest.mark.slow
def test_retrained_weights_are_evaluated_and_analysed_again(tiny_report):
    import torch

    from symnav.policy.checkpoint import load_policy, save_policy, weights_digest

    root, spec, _ = tiny_report
    export = root / "train" / "procedural-small" / "ans-seed0" / "policy"
    model, cfg, extra = load_policy(export)
    with torch.no_grad():
        for parameter in model.parameters():
            parameter.mul_(-1.0)
    save_policy(export, model, cfg, extra)  # as a finished retraining would leave it
    goals = root / "out" / "analysis" / "procedural_small_1" / "goals.json"
    goals_before = json.loads(goals.read_text())
    untouched = sorted((root / "out" / "eval" / "fbe").rglob("episodes.jsonl"))
    before = {p: p.stat().st_mtime_ns for p in untouched}
    reproduce(spec, root / "out", workers=1, progress=False)
    records = json.loads((root / "out" / "results.json").read_text())
    retrained = [r for r in records if r["label"] == "ans@procedural-small#0"]
    assert len(retrained) == 2 and all(r["config"]["weights_sha256"] == weights_digest(export) for r in retrained)
    assert {p: p.stat().st_mtime_ns for p in untouched} == before
    goals_after = json.loads(goals.read_text())  # the goal table was made again, with the new weights
    assert goals_after["ans@procedural-small#0"] != goals_before["ans@procedural-small#0"]
    assert goals_after["s-ans@procedural-small#0"] == goals_before["s-ans@procedural-small#0"]
    assert json.loads((root / "out" / "weights.json").read_text())["ans@procedural-small#0"] == weights_digest(export)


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

    replay = module.replay

    def fbe_seed_one_raises(cfg, seed, index, policy=None):
        if cfg.policy == "fbe" and seed == 1:
            raise RuntimeError("boom")
        return replay(cfg, seed, index, policy)

    monkeypatch.setattr(module, "replay", fbe_seed_one_raises)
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
