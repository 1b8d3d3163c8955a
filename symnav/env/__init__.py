"""The agent stack, the episode loop and the gymnasium environment ``symnav/Explore-v0``."""

import gymnasium as gym

from symnav.env.agent import AgentConfig, Explorer
from symnav.env.episode import EpisodeRecord, run_episode
from symnav.env.gym_env import EnvConfig, ExploreEnv, make_vector_env

if "symnav/Explore-v0" not in gym.registry:
    gym.register(id="symnav/Explore-v0", entry_point="symnav.env.gym_env:ExploreEnv")

__all__ = ["AgentConfig", "EnvConfig", "EpisodeRecord", "Explorer", "ExploreEnv", "make_vector_env", "run_episode"]
