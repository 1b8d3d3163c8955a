"""The runnable examples of examples/ run, each at a small size, and do what their docstrings say."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from symnav.policy import DEFAULT_POLICY

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"


def run(argv: list[str], cwd: Path, env: dict | None = None, timeout: float = 600) -> str:
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]), **(env or {})}
    done = subprocess.run(argv, cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)
    assert done.returncode == 0, done.stderr[-3000:]
    return done.stdout


def test_robot_loop_drives_the_agent_from_frames_and_writes_its_map(tmp_path):
    printed = run([sys.executable, str(EXAMPLES / "robot_loop.py"), "--steps", "150", "--out", "map"], tmp_path)
    assert printed.startswith(f"150 steps with {DEFAULT_POLICY}: ")
    explored = float(printed.split(": ")[1].split(" m2")[0])
    assert explored > 10
    meta = yaml.safe_load((tmp_path / "map" / "map.yaml").read_text())
    assert meta["image"] == "map.pgm" and (tmp_path / "map" / "map.pgm").stat().st_size > 1000


def test_gym_env_plays_an_episode_on_the_chosen_split(tmp_path):
    printed = run([sys.executable, str(EXAMPLES / "gym_env.py"), "--scenes", "procedural-small/val",
                   "--decisions", "3"], tmp_path)
    assert printed.startswith("75 steps on procedural-small/val (seed 0): return ")
    assert "observation (8, 240, 240) float32" in printed


def test_custom_policy_is_evaluated_beside_frontier_in_spawned_workers(tmp_path):
    printed = run([sys.executable, str(EXAMPLES / "custom_policy.py"), "--scenes", "procedural:small:3", "--seeds",
                   "2", "--steps", "150", "--workers", "2", "--out", "eval"], tmp_path)
    lines = printed.splitlines()
    assert lines[0].startswith("custom_policy:NearestFrontierByAir on procedural:small:3: ")
    assert lines[1].startswith("frontier on procedural:small:3: ")
    assert (tmp_path / "eval" / "custom_policy.NearestFrontierByAir" / "results.json").is_file()


def test_the_custom_policy_is_a_command_line_policy_by_module_and_class(tmp_path):
    printed = run([sys.executable, "-m", "symnav", "explore", "--policy", "custom_policy:NearestFrontierByAir",
                   "--scene", "procedural:small:3", "--steps", "50", "--out", "a"], tmp_path,
                  env={"PYTHONPATH": os.pathsep.join([str(EXAMPLES), str(ROOT)])})
    assert printed.startswith("custom_policy:NearestFrontierByAir on procedural:small:3, 50 steps: ")


@pytest.mark.slow
def test_train_small_trains_imitation_then_ppo_and_evaluates(tmp_path):
    tiny = "--set env.episode_steps=50 --set ppo.rollout=2 --set imitation.updates=1 --set imitation.batch=8"
    run(["bash", str(EXAMPLES / "train_small.sh")], tmp_path,
        env={"SYMNAV": f"{sys.executable} -m symnav", "POLICY": "ans", "IMITATE_STEPS": "100", "PPO_STEPS": "100",
             "ENVS": "1", "OUT": "small", "EXTRA": tiny, "EVAL_STEPS": "50"})
    assert (tmp_path / "small" / "imitation" / "policy" / "model.safetensors").is_file()
    assert (tmp_path / "small" / "ppo" / "policy" / "model.safetensors").is_file()
    assert (tmp_path / "small" / "eval" / "results.json").is_file()
