"""One task config (symnav.task): the window, the goal grid, the decision period and the episode length are read
from TASK alone, so changing it in that one place changes the agent, the episode loop, the env, every network
and the command line's defaults together."""

import numpy as np
import pytest
import torch

from symnav import task
from symnav.cli import build_parser
from symnav.env import EnvConfig, ExploreEnv, Explorer, run_episode
from symnav.errors import SymnavError
from symnav.eval.evaluate import EvalConfig
from symnav.policy import make_policy
from symnav.policy.architectures import ARCHITECTURES
from symnav.policy.networks import build_global_policy, net_config
from symnav.robot import AgentConfig
from symnav.world import episodes, load_scene

WINDOW, PERIOD, STEPS = 192, 10, 60  # 192 = 12 x 16: every network's poolings stay exact (4, 2, 2 -> 12)


@pytest.fixture
def smaller_task(monkeypatch):
    monkeypatch.setattr(task, "TASK", task.TaskConfig(window=WINDOW, decision_period=PERIOD, episode_steps=STEPS))


def test_the_defaults_are_the_papers_task():
    assert task.TaskConfig(window=240, goal_grid=16, decision_period=25, episode_steps=1000) == task.TASK
    assert AgentConfig().local_size == net_config("s-ans").input_size == 240
    assert (EnvConfig().decision_period, EnvConfig().episode_steps) == (25, 1000)


def test_one_change_reaches_the_agent_the_env_the_networks_and_the_command_line(smaller_task):
    assert AgentConfig().local_size == WINDOW
    assert (EnvConfig().decision_period, EnvConfig().episode_steps) == (PERIOD, STEPS)
    assert EvalConfig("fbe", "mp3d/test").steps == STEPS
    parser = build_parser()
    assert [parser.parse_args(command).steps for command in (["explore"], ["bench"])] == [STEPS, STEPS]

    episode = episodes("procedural:small:0")[0]
    explorer = Explorer(load_scene(episode.scene), episode, AgentConfig(), 0)
    record = run_episode(explorer, make_policy("random"), np.random.default_rng(0))
    assert len(record.true_path) == STEPS + 1
    assert {step for step, _ in record.goals} <= set(range(0, STEPS, PERIOD))
    assert len(record.goals) >= 3  # a new random goal at most decisions of steps 0, 10, ..., 50
    ctx = explorer.context()
    assert ctx.state.shape == (8, WINDOW, WINDOW) and ctx.frontier.shape == (WINDOW, WINDOW)
    (i0, j0), s = ctx.window_origin, WINDOW // 16
    assert ctx.goal_cell(255) == (i0 + 15 * s + s // 2, j0 + 15 * s + s // 2)

    env = ExploreEnv(EnvConfig(scenes="procedural:small:0"))
    obs, info = env.reset(seed=0)
    assert obs.shape == env.observation_space.shape == (8, WINDOW, WINDOW)
    obs, _, _, truncated, info = env.step(0)
    assert info["steps"] == PERIOD and not truncated

    state = torch.from_numpy(np.stack([obs, ctx.state]))
    frontier = torch.from_numpy(np.stack([info["frontier"], ctx.frontier.astype(np.uint8)]))
    for name in ARCHITECTURES:
        model = build_global_policy(name)
        assert model.cfg.input_size == WINDOW
        logits, value = model(state, frontier)
        assert logits.shape == (2, 256) and value.shape == (2, 1), name
        assert torch.isfinite(value).all(), name


def test_a_window_the_goal_grid_does_not_divide_is_refused():
    with pytest.raises(SymnavError, match="window 200 is not an even multiple of the 16 x 16 goal grid"):
        task.TaskConfig(window=200)
    with pytest.raises(SymnavError, match="decision_period is 0"):
        task.TaskConfig(decision_period=0)
