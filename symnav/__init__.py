"""symnav: symmetry-aware Active Neural SLAM exploration (S-ANS, Liu & Okatani, CVPR 2022) on a CPU.

Stages, in data-flow order (each sub-package imports only the ones before it):
``world`` (scenes, splits) -> ``sim`` (motion, noise, depth camera, ground-truth area seen) ->
``mapping`` (depth to global map, pose estimate, policy state) -> ``nn`` (p4 layers) ->
``policy`` (global policies) -> ``planning`` (planner, local controller) -> ``robot`` (the agent on a sensor
stream, :class:`ExplorationAgent`; recordings) -> ``env`` (episode loop, gymnasium) -> ``rl`` (PPO) ->
``eval`` (evaluation, figures, report) -> ``cli``.
Conventions shared by every stage are in ``docs/architecture.md``.
"""

__version__ = "0.1.0"

__all__ = ["ExplorationAgent", "__version__"]


def __getattr__(name: str):
    """``symnav.ExplorationAgent`` (docs/robot.md), imported on first use so that ``import symnav`` stays light."""
    if name == "ExplorationAgent":
        from symnav.robot import ExplorationAgent

        return ExplorationAgent
    raise AttributeError(f"module 'symnav' has no attribute '{name}'")
