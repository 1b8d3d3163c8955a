"""``symnav evaluate``: the results format, resuming a killed run, refusing a folder of another run, the same
records in this process and in workers."""

import json

import numpy as np
import pytest

from symnav.errors import SymnavError
from symnav.eval.evaluate import EvalConfig, evaluate


def config(**kw):
    return EvalConfig(**{"policy": "random", "scenes": "procedural-small/val", "seeds": 2, "steps": 50, **kw})


def test_results_and_resume_after_a_torn_log(tmp_path):
    cfg = config()
    full = evaluate(cfg, tmp_path / "a", workers=2, progress=False)
    assert len(full["episodes"]) == 2 * 20
    first = full["episodes"][0]
    assert set(first) >= {"scene", "start", "seed", "area_seen_m2", "final_area_m2"}
    assert [s for s, _ in first["area_seen_m2"]] == [0, 25, 50]
    summary = full["summary"]
    assert summary["ddof"] == 1 and len(summary["per_seed_mean"]) == 2
    assert np.isclose(summary["mean"], np.mean(summary["per_seed_mean"]))

    # a killed run: 7 finished episodes and a torn eighth line; the same call finishes the rest identically
    log = (tmp_path / "a" / "episodes.jsonl").read_text().splitlines()
    (tmp_path / "a" / "episodes.jsonl").write_text("\n".join(log[:7]) + "\n" + log[7][:30])
    (tmp_path / "a" / "results.json").unlink()
    resumed = evaluate(cfg, tmp_path / "a", workers=1, progress=False)
    assert resumed["episodes"] == full["episodes"]
    assert len((tmp_path / "a" / "episodes.jsonl").read_text().splitlines()) == 40


def test_refuses_a_folder_of_another_run(tmp_path):
    evaluate(config(seeds=1, steps=25, scenes="procedural:small:4"), tmp_path, workers=1, progress=False)
    with pytest.raises(SymnavError, match="different evaluation"):
        evaluate(config(seeds=1, steps=30, scenes="procedural:small:4"), tmp_path, workers=1, progress=False)
    assert json.loads((tmp_path / "config.json").read_text())["steps"] == 25


def test_refuses_a_folder_of_other_weights(tmp_path):
    """Retrained weights in the same checkpoint folder never resume (or mix with) the old weights' episodes."""
    torch = pytest.importorskip("torch")
    from symnav.policy.checkpoint import save_policy
    from symnav.policy.networks import build_global_policy

    def save(seed):
        torch.manual_seed(seed)
        model = build_global_policy("s-ans-fc")
        save_policy(tmp_path / "weights", model, model.cfg)

    save(0)
    cfg = config(policy="s-ans-fc", checkpoint=str(tmp_path / "weights"), seeds=1, steps=25,
                 scenes="procedural:small:4")
    first = evaluate(cfg, tmp_path / "out", workers=1, progress=False)
    assert len(first["config"]["weights_sha256"]) == 64
    assert evaluate(cfg, tmp_path / "out", workers=1, progress=False) == first
    save(1)
    with pytest.raises(SymnavError, match="other weights of this policy"):
        evaluate(cfg, tmp_path / "out", workers=1, progress=False)


def test_a_learned_policy_gives_the_same_records_in_process_and_in_workers(tmp_path, monkeypatch):
    """In this process the episodes run on one torch thread, as in the workers, and the caller's setting returns."""
    torch = pytest.importorskip("torch")
    from symnav.eval import evaluate as module
    from symnav.policy.checkpoint import save_policy
    from symnav.policy.networks import build_global_policy

    torch.manual_seed(0)
    model = build_global_policy("s-ans")
    save_policy(tmp_path / "weights", model, model.cfg)
    cfg = config(policy="s-ans", checkpoint=str(tmp_path / "weights"), seeds=2, steps=50, scenes="procedural:small:4")
    threads, run_episode = [], module.run_episode
    monkeypatch.setattr(module, "run_episode", lambda *a: threads.append(torch.get_num_threads()) or run_episode(*a))
    previous = torch.get_num_threads()
    torch.set_num_threads(2)
    try:
        here = evaluate(cfg, tmp_path / "here", workers=1, progress=False)
        assert threads == [1, 1] and torch.get_num_threads() == 2
    finally:
        torch.set_num_threads(previous)
    there = evaluate(cfg, tmp_path / "there", workers=2, progress=False)
    assert here["episodes"] == there["episodes"]
