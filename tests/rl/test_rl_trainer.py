"""``train`` and ``bench_training`` on the real env and networks (one short episode each)."""

import csv

import pytest

from symnav.errors import SymnavError
from symnav.policy.checkpoint import load_policy
from symnav.rl.bench import bench_training
from symnav.rl.trainer import train


def test_train_fbe_rl_on_a_procedural_scene_writes_a_loadable_policy(tmp_path):
    result = train("fbe-rl", "procedural:small:0", 1000, envs=1, seed=0, out=tmp_path, progress=False)
    # one episode round, one update (rollout 40)
    assert (result.state.episode, result.state.updates, result.state.steps) == (1, 1, 1000)
    (row,) = list(csv.DictReader((tmp_path / "curve.csv").open()))
    assert int(row["steps"]) == 1000 and 5.0 < float(row["mean_episode_area_m2"]) < 300.0
    model, _, extra = load_policy(tmp_path / "policy", expected_name="fbe-rl")
    assert extra["run"]["env"]["scenes"] == "procedural:small:0" and extra["steps"] == 1000


def test_train_refuses_an_unknown_policy(tmp_path):
    with pytest.raises(SymnavError, match="policy network 'sans' is unknown"):
        train("sans", "procedural:small:0", 1000, out=tmp_path)


def test_bench_training_reports_steps_per_second_and_where_the_time_goes():
    figures = bench_training("ans", envs=1, steps=1000)
    assert figures["steps"] == 1000 and figures["steps_per_s"] > 0
    shares = [figures[f"{name}_share"] for name in ("collect", "update", "checkpoint")]
    assert sum(shares) == pytest.approx(1.0) and min(shares) > 0
