"""The agent stack, the episode loop and the gymnasium environment ``symnav/Explore-v0`` (registered by
``import symnav``)."""

from symnav.env.agent import AgentConfig, Explorer
from symnav.env.episode import EpisodeRecord, EpisodeRun, run_episode
from symnav.env.gym_env import EnvConfig, ExploreEnv, make_vector_env

__all__ = ["AgentConfig", "EnvConfig", "EpisodeRecord", "EpisodeRun", "Explorer", "ExploreEnv", "make_vector_env",
           "run_episode"]
