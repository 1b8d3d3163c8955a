"""symnav: symmetry-aware Active Neural SLAM exploration (S-ANS, Liu & Okatani, CVPR 2022) on a CPU.

Stages, in import order (each sub-package imports only the ones before it): ``world`` (scenes, splits) -> ``sim``
(motion, noise, depth camera, ground-truth area seen) -> ``mapping`` (depth to global map, pose estimate, policy
state) -> ``planning`` (planner, local controller) -> ``nn`` (p4 layers) -> ``policy`` (global policies) ->
``robot`` (the agent on a sensor stream, :class:`ExplorationAgent`; recordings) -> ``env`` (agent stack in the
simulator, episode loop, gymnasium) -> ``rl`` (PPO, imitation) -> ``eval`` (explore, evaluate, invariance, replay)
-> ``experiments`` (reproduce, report) -> ``cli``. Conventions shared by every stage are in docs/architecture.md,
the reasons in docs/design.md.

Importing ``symnav`` registers the gymnasium environment ``symnav/Explore-v0`` (by name: its module, and torch,
load only when ``gymnasium.make`` builds it).
"""

import gymnasium as _gym

__version__ = "0.1.0"

if "symnav/Explore-v0" not in _gym.registry:
    _gym.register(id="symnav/Explore-v0", entry_point="symnav.env.gym_env:ExploreEnv")

__all__ = ["ExplorationAgent", "__version__"]


def __getattr__(name: str):
    """``symnav.ExplorationAgent`` (docs/robot.md), imported on first use so that ``import symnav`` stays light."""
    if name == "ExplorationAgent":
        from symnav.robot import ExplorationAgent

        return ExplorationAgent
    raise AttributeError(f"module 'symnav' has no attribute '{name}'")
