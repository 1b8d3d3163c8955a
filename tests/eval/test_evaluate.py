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


def test_a_folder_written_before_a_setting_existed_resumes_with_its_default(tmp_path):
    cfg = config(seeds=1, steps=25, scenes="procedural:small:4")
    first = evaluate(cfg, tmp_path, workers=1, progress=False)
    stored = json.loads((tmp_path / "config.json").read_text())
    del stored["early"], stored["agent"]["sim"]["camera"]["fx"]  # settings added later, at their defaults
    (tmp_path / "config.json").write_text(json.dumps(stored))
    assert evaluate(cfg, tmp_path, workers=1, progress=False)["episodes"] == first["episodes"]
    with pytest.raises(SymnavError, match="different evaluation"):
        evaluate(config(seeds=1, steps=25, scenes="procedural:small:5"), tmp_path, workers=1,
                 progress=False)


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


def test_an_explorers_predictor_moved_to_another_folder_resumes_and_other_weights_are_refused(tmp_path):
    """The predictor's SHA-256, not its folder, is what an evaluation of frontier-gain depends on."""
    torch = pytest.importorskip("torch")
    import shutil

    from symnav.policy.predictor import GainUNet, PredictorConfig, save_predictor

    def save(folder, seed):
        torch.manual_seed(seed)
        save_predictor(folder, GainUNet(PredictorConfig("plain-unet", width=2)))

    save(tmp_path / "a", 0)
    cfg = config(policy="frontier-gain", options={"predictor": str(tmp_path / "a")}, seeds=1, steps=25,
                 scenes="procedural:small:4")
    first = evaluate(cfg, tmp_path / "out", workers=1, progress=False)
    shutil.copytree(tmp_path / "a", tmp_path / "b")
    moved = config(policy="frontier-gain", options={"predictor": str(tmp_path / "b")}, seeds=1, steps=25,
                   scenes="procedural:small:4")
    assert evaluate(moved, tmp_path / "out", workers=1, progress=False)["episodes"] == first["episodes"]
    save(tmp_path / "b", 1)
    with pytest.raises(SymnavError, match="other weights of this policy"):
        evaluate(moved, tmp_path / "out", workers=1, progress=False)
    with pytest.raises(SymnavError, match="different evaluation"):  # the folder is no setting but for the weights
        evaluate(config(policy="frontier-gain", options={"predictor": str(tmp_path / "a"), "c_m": 2.0}, seeds=1,
                        steps=25, scenes="procedural:small:4"), tmp_path / "out", workers=1, progress=False)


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
    threads, decide = [], module.decide_together
    monkeypatch.setattr(module, "decide_together", lambda *a: threads.append(torch.get_num_threads()) or decide(*a))
    previous = torch.get_num_threads()
    torch.set_num_threads(2)
    try:
        here = evaluate(cfg, tmp_path / "here", workers=1, progress=False)
        assert threads == [1] * 4 and torch.get_num_threads() == 2  # 2 episodes deciding at steps 0 and 25
    finally:
        torch.set_num_threads(previous)
    there = evaluate(cfg, tmp_path / "there", workers=2, progress=False)
    assert here["episodes"] == there["episodes"]


def flaky_explorers(module, monkeypatch, broken: dict[int, int], built: list[int] | None = None) -> None:
    """Explorers whose episode (by simulator seed, mapped to its index) raises at its 10th step; ``built`` collects
    the seed of every explorer made."""
    class Flaky(module.Explorer):
        def __init__(self, scene, episode, cfg, seed, recorder=None):
            super().__init__(scene, episode, cfg, seed, recorder)
            self.index = broken.get(seed)
            if built is not None:
                built.append(seed)

        def step(self, goal_cell):
            if self.index is not None and self.steps == 10:
                raise RuntimeError(f"planner blew up in episode {self.index}")
            return super().step(goal_cell)

    monkeypatch.setattr(module, "Explorer", Flaky)


@pytest.mark.parametrize("batch", [1, 3])
def test_a_failing_episode_is_recorded_the_others_go_on_and_a_resume_retries_it(tmp_path, monkeypatch, batch):
    from symnav.eval import evaluate as module
    from symnav.eval.evaluate import episode_seed

    broken = {episode_seed(1, 3): 3}
    flaky_explorers(module, monkeypatch, broken)
    cfg = config(steps=25, batch=batch)
    first = evaluate(cfg, tmp_path, workers=1, progress=False)
    assert not first["complete"] and len(first["episodes"]) == 39
    assert first["summary"]["failed"] == 1 and first["summary"]["episodes"] == 39
    assert first["failed"] == [{"scene": first["failed"][0]["scene"], "start": first["failed"][0]["start"],
                                "seed": 1, "index": 3, "error": "RuntimeError: planner blew up in episode 3"}]
    (logged,) = [json.loads(line) for line in (tmp_path / "failed.jsonl").read_text().splitlines()]
    assert "Traceback" in logged["traceback"] and "in step" in logged["traceback"]
    stored = json.loads((tmp_path / "results.json").read_text())
    assert stored["complete"] is False and stored["summary"]["failed"] == 1
    # the mean is over the finished episodes: seed 1 without its episode 3
    seed1 = [r["final_area_m2"] for r in first["episodes"] if r["seed"] == 1]
    assert len(seed1) == 19 and np.isclose(first["summary"]["per_seed_mean"][1], np.mean(seed1))

    broken.clear()  # the cause fixed: the same call reruns only the failed episode's group
    built = []
    flaky_explorers(module, monkeypatch, broken, built)
    resumed = evaluate(cfg, tmp_path, workers=1, progress=False)
    group = [(1, 3)] if batch == 1 else [(1, 1), (1, 2), (1, 3)]  # pairs 21-23 of the evaluation's order
    assert built == [episode_seed(*key) for key in group] and resumed["complete"] and resumed["failed"] == []
    assert resumed["episodes"] == evaluate(config(steps=25), tmp_path / "clean", workers=1, progress=False)["episodes"]
    assert resumed["summary"]["failed"] == 0
    assert len((tmp_path / "failed.jsonl").read_text().splitlines()) == 1  # the failed attempt stays on record


def test_every_episode_failing_leaves_no_mean(tmp_path, monkeypatch):
    from symnav.eval import evaluate as module

    def broken(*args, **kwargs):
        raise ValueError("no map")

    monkeypatch.setattr(module, "Explorer", broken)
    results = evaluate(config(seeds=2, steps=10, scenes="procedural:small:4"), tmp_path, workers=1, progress=False)
    assert not results["complete"] and results["episodes"] == []
    assert results["summary"]["per_seed_mean"] == [None, None] and results["summary"]["mean"] is None
    assert results["summary"]["failed"] == 2


def test_shards_merge_into_the_results_of_one_unsharded_run_bit_for_bit(tmp_path):
    from symnav.eval.evaluate import merge, parse_shard, shard_groups

    cfg = config(scenes="procedural:small:2", seeds=3, steps=20)
    evaluate(cfg, tmp_path / "whole", workers=1, progress=False)
    parts = [tmp_path / f"part{k}" for k in range(2)]
    for k, folder in enumerate(parts):
        evaluate(cfg, folder, workers=1, progress=False, shard=(k, 2))
    assert sorted(shard_groups(3, 1, (0, 2)) + shard_groups(3, 1, (1, 2))) == shard_groups(3, 1)
    assert shard_groups(2, 3, (1, 2), batch=2) == [[(0, 2), (1, 0)]]  # whole groups: batched alike in every shard
    merge(tmp_path / "merged", parts[::-1])
    for name in ("results.json", "config.json"):
        assert (tmp_path / "merged" / name).read_bytes() == (tmp_path / "whole" / name).read_bytes()
    with pytest.raises(SymnavError, match=r"the shards 1/2 are missing"):
        merge(tmp_path / "bad", parts[:1])
    with pytest.raises(SymnavError, match="is shard 0/2 again"):
        merge(tmp_path / "bad", [parts[0], parts[0]])
    with pytest.raises(SymnavError, match="is not K/N"):
        parse_shard("two")
    with pytest.raises(SymnavError, match="0 <= K < N"):
        parse_shard("2/2")


def test_batched_decisions_keep_each_episodes_draws_and_batched_shards_merge_bit_for_bit(tmp_path):
    """Three episodes stepped in lockstep, two and one at a time (batch 2), the network deciding for both in one
    forward pass: each episode still draws from its own generator, so its record is the lone episode's (a draw
    could only tip where the logits' last bits differ, which these do not); sharded, the batched run merges into
    the unsharded batched one bit for bit."""
    from symnav.eval.evaluate import merge

    lone = config(policy="s-ans-fc", scenes="procedural:small:5", seeds=3, steps=60)
    batched = config(policy="s-ans-fc", scenes="procedural:small:5", seeds=3, steps=60, batch=2)
    alone = evaluate(lone, tmp_path / "lone", workers=1, progress=False)
    together = evaluate(batched, tmp_path / "batched", workers=1, progress=False)
    assert together["episodes"] == alone["episodes"]
    assert json.loads((tmp_path / "batched" / "config.json").read_text())["batch"] == 2
    parts = [tmp_path / f"part{k}" for k in range(2)]
    for k, folder in enumerate(parts):
        evaluate(batched, folder, workers=1, progress=False, shard=(k, 2))
    merge(tmp_path / "merged", parts)
    assert (tmp_path / "merged" / "results.json").read_bytes() == (tmp_path / "batched" / "results.json").read_bytes()
    with pytest.raises(SymnavError, match="batch = 0 is not a positive number of episodes"):
        evaluate(config(batch=0), tmp_path / "bad", workers=1, progress=False)
    assert not (tmp_path / "bad").exists()
