"""``symnav/Explore-v0``: gymnasium's checker, rewards equal to the newly seen area, subprocess vectorisation."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import symnav.env  # noqa: F401  (registers symnav/Explore-v0)
from symnav.env import EnvConfig, ExploreEnv, make_vector_env
from symnav.errors import SymnavError

SCENE = "procedural:small:5"


def test_passes_gymnasium_checker():
    env = gym.make("symnav/Explore-v0", cfg=EnvConfig(scenes=SCENE)).unwrapped
    check_env(env, skip_render_check=True)


def test_rewards_sum_to_the_area_and_episode_is_40_decisions():
    cfg = EnvConfig(scenes=SCENE)
    env = ExploreEnv(cfg)
    obs, info = env.reset(seed=1)
    assert obs.shape == (8, 240, 240) and obs.dtype == np.float32
    assert obs[2, 119:121, 119:121].min() == 1.0  # the agent marker, centred 2 x 2
    start_area, total, steps = info["area_seen_m2"], 0.0, 0
    rng = np.random.default_rng(0)
    truncated = False
    while not truncated:
        obs, reward, terminated, truncated, info = env.step(int(rng.integers(256)))
        assert not terminated and reward >= 0
        total += reward
        steps += 1
    assert steps == 40 and info["steps"] == 1000
    assert np.isclose(total, (info["area_seen_m2"] - start_area) * cfg.reward_scale)
    assert info["frontier"].shape == (240, 240)


def test_vector_env_in_subprocesses_autoresets_together():
    vec = make_vector_env(EnvConfig(scenes=SCENE, episode_steps=50), 2)
    try:
        obs, _ = vec.reset(seed=3)
        assert obs.shape == (2, 8, 240, 240)
        _, _, _, trunc, _ = vec.step(np.array([0, 255]))
        assert not trunc.any()
        _, _, _, trunc, info = vec.step(np.array([17, 100]))
        assert trunc.all() and "final_obs" in info
    finally:
        vec.close()


def test_an_error_in_the_agent_stack_names_the_episode_its_scene_and_its_seed(monkeypatch):
    from symnav.env import Explorer
    from symnav.errors import SymnavError

    env = ExploreEnv(EnvConfig(scenes="procedural-small/val"))
    env.reset(seed=5, options={"episode": 3})

    def broken(self, goal):
        raise ValueError("no way through")

    monkeypatch.setattr(Explorer, "step", broken)
    with pytest.raises(SymnavError, match=r"episode 3 of 'procedural-small/val' \(scene procedural:small:\d+, reset "
                                          r"seed 5\) failed at step 0 with ValueError: no way through; run the same"):
        env.step(0)


def test_gymnasium_make_takes_the_settings_as_keywords():
    env = gym.make("symnav/Explore-v0", scenes="procedural-small/val", episode_steps=50)
    assert env.unwrapped.cfg.scenes == "procedural-small/val" and env.unwrapped.cfg.episode_steps == 50
    env.reset(seed=0)
    *_, truncated, info = env.step(0)
    *_, truncated, info = env.step(0)
    assert truncated and info["steps"] == 50
    with pytest.raises(SymnavError, match="has no setting scene; its settings are the fields of EnvConfig"):
        gym.make("symnav/Explore-v0", scene="mp3d/val")
