"""The training loop on the stand-in env: outputs, exact resume (in-process and after a real SIGKILL), errors."""

import csv
import json
import signal
import subprocess
import sys
import time
from dataclasses import replace
from pathlib import Path

import pytest
import torch
from rl_standins import make_standin_envs, standin_run
from safetensors.torch import load_file

from symnav.errors import SymnavError
from symnav.policy.checkpoint import load_policy
from symnav.policy.networks import net_config
from symnav.rl.checkpoint import latest_checkpoint
from symnav.rl.loop import episode_seeds, run_training
from symnav.rl.ppo import PPO

SCRIPT = Path(__file__).with_name("rl_train_script.py")
ROUND = 2 * 100  # envs x episode_steps of standin_run(): the steps of one episode round


def train(out, run, steps):
    return run_training(out, run, steps, lambda n: make_standin_envs(run.env, n), progress=False)


def assert_same_weights(a: dict, b: dict):
    assert a.keys() == b.keys()
    for key in a:
        assert torch.equal(a[key], b[key]), key


def test_a_run_writes_checkpoint_logs_curve_and_export(tmp_path):
    result = train(tmp_path / "out", standin_run(), 2 * ROUND - 50)  # rounded up to 2 rounds
    out = tmp_path / "out"
    assert (result.state.episode, result.state.updates, result.state.steps) == (2, 4, 2 * ROUND)
    assert latest_checkpoint(out).name == "episode-000002"
    assert sorted(p.name for p in (out / "checkpoints").iterdir()) == ["episode-000002"]
    assert sorted(p.name for p in latest_checkpoint(out).iterdir()) == [
        "config.json", "model.safetensors", "optimizer.json", "optimizer.safetensors", "state.json"
    ]
    model, cfg, extra = load_policy(out / "policy", expected_name="ans")
    assert cfg == net_config("ans", "tiny") and extra["steps"] == 2 * ROUND and extra["run"]["envs"] == 2
    assert_same_weights(model.state_dict(), result.model.state_dict())
    assert load_policy(latest_checkpoint(out))[2] == {"steps": 2 * ROUND}
    rows = list(csv.DictReader((out / "curve.csv").open()))
    assert [int(r["steps"]) for r in rows] == [ROUND, 2 * ROUND]
    # Each decision's reward is at most 1 and 0.2 for a uniform policy: the area of a 4-decision episode.
    assert all(0.3 < float(r["mean_episode_area_m2"]) < 2.0 for r in rows)
    assert float(rows[0]["wall_s"]) < float(rows[1]["wall_s"])
    assert any((out / "tb").glob("events.out.tfevents.*"))
    assert json.loads((out / "run.json").read_text())["ranks"] == 1
    # The export is what ships: the budget, the wall time and the curve travel with the weights.
    assert extra["budget_steps"] == 2 * ROUND and 0 < extra["wall_s"] <= float(rows[1]["wall_s"]) + 0.1
    assert (out / "policy" / "curve.csv").read_text() == (out / "curve.csv").read_text()
    assert (out / "policy" / "curve.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_the_same_run_gives_the_same_weights_and_another_seed_does_not(tmp_path):
    a = train(tmp_path / "a", standin_run(), ROUND).model.state_dict()
    b = train(tmp_path / "b", standin_run(), ROUND).model.state_dict()
    c = train(tmp_path / "c", standin_run(seed=1), ROUND).model.state_dict()
    assert_same_weights(a, b)
    assert not all(torch.equal(a[k], c[k]) for k in a)


def test_extending_a_finished_run_equals_the_longer_run(tmp_path):
    train(tmp_path / "short", standin_run(), ROUND)
    extended = train(tmp_path / "short", standin_run(), 3 * ROUND)
    straight = train(tmp_path / "long", standin_run(), 3 * ROUND)
    assert_same_weights(extended.model.state_dict(), straight.model.state_dict())
    assert [row[:2] for row in extended.state.curve] == [row[:2] for row in straight.state.curve]
    assert extended.state.updates == straight.state.updates == 6


@pytest.mark.parametrize("algorithm", ["ppo", "imitation"])
def test_a_run_killed_by_sigkill_resumes_to_the_same_weights(tmp_path, algorithm):
    """Rounds of 4 decisions x 0.4 s; kill once the first checkpoint is on disk, then run the same command."""
    def command(out):
        return [sys.executable, SCRIPT, str(out), str(4 * ROUND), "0.4", algorithm]

    killed_out, straight_out = tmp_path / "killed" / "out", tmp_path / "straight" / "out"
    proc = subprocess.Popen(command(killed_out))
    deadline = time.monotonic() + 120
    while latest_checkpoint(killed_out) is None and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert proc.returncode == -signal.SIGKILL
    killed_at = latest_checkpoint(killed_out).name
    assert killed_at in ("episode-000001", "episode-000002")
    for out in (killed_out, straight_out):
        subprocess.run(command(out), check=True)
    resumed = load_file(killed_out.parent / "rank-0.safetensors")
    assert_same_weights(resumed, load_file(straight_out.parent / "rank-0.safetensors"))
    curves = [(out / "curve.csv").read_text().splitlines() for out in (killed_out, straight_out)]
    assert [row.rsplit(",", 1)[0] for row in curves[0]] == [row.rsplit(",", 1)[0] for row in curves[1]]


def test_a_folder_of_another_run_is_refused(tmp_path):
    train(tmp_path / "out", standin_run(), ROUND)
    with pytest.raises(SymnavError, match=r"holds a different run \(envs: 2 there, 4 here\)"):
        train(tmp_path / "out", standin_run(envs=4), ROUND)
    with pytest.raises(SymnavError, match=r"ppo.lr: 0.0001 there, 0.001 here"):
        run = standin_run()
        train(tmp_path / "out", replace(run, algorithm=PPO(replace(run.algorithm.cfg, lr=1e-3))), ROUND)


def test_a_folder_that_is_not_a_run_is_refused(tmp_path):
    (tmp_path / "notes.txt").write_text("mine")
    with pytest.raises(SymnavError, match="not empty and holds no symnav training run"):
        train(tmp_path, standin_run(), ROUND)


def test_an_unknown_policy_is_refused_before_anything_is_written(tmp_path):
    with pytest.raises(SymnavError, match="policy network 'nope' is unknown"):
        train(tmp_path / "out", replace(standin_run(), policy="nope", net=None), ROUND)
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"steps": 0}, "steps = 0 is not a positive number"),
        ({"envs": 0}, "envs = 0 is not a positive number"),
        ({"seed": -1}, "seed = -1 is negative"),
        ({"episode_steps": 110}, "episode_steps 110 is not a whole number of decisions"),
        ({"episode_steps": 75}, "an episode of 3 decisions does not split into rollouts of ppo.rollout=2"),
        ({"envs": 3, "minibatches": 4}, "does not split into ppo.minibatches=4 equal parts"),
    ],
)
def test_bad_settings_are_one_sentence(tmp_path, change, message):
    run = standin_run(envs=change.get("envs", 2), seed=change.get("seed", 0))
    run = replace(
        run,
        env=replace(run.env, episode_steps=change.get("episode_steps", 100)),
        algorithm=PPO(replace(run.algorithm.cfg, minibatches=change.get("minibatches", 2))),
    )
    with pytest.raises(SymnavError, match=message):
        train(tmp_path / "out", run, change.get("steps", ROUND))


def test_envs_that_end_episodes_early_stop_the_run(tmp_path):
    with pytest.raises(RuntimeError, match="after exactly 4 decisions"):
        train(tmp_path / "out", standin_run(end_early=True), ROUND)


def test_episode_seeds_differ_by_rank_and_round_and_repeat():
    seeds = {(r, e): episode_seeds(7, r, e, 3) for r in range(2) for e in range(3)}
    flat = [s for v in seeds.values() for s in (v.torch, v.numpy, *v.envs)]
    assert len(set(flat)) == len(flat)
    assert episode_seeds(7, 1, 2, 3) == seeds[1, 2]


def test_an_env_that_fails_to_start_leaves_the_output_folder_untouched(tmp_path):
    def broken_envs(num_envs):
        raise SymnavError("scene spec 'nowhere' names nothing; use a split.")

    with pytest.raises(SymnavError, match="names nothing"):
        run_training(tmp_path / "out", standin_run(), ROUND, broken_envs, progress=False)
    assert not (tmp_path / "out").exists()
