"""The agent stack on a robot's own sensor stream: :class:`ExplorationAgent` (depth + odometry in, actions out)
and recorded streams (docs/robot.md). The simulator's episode loop (:mod:`symnav.env`) is built on it."""

from symnav.robot.agent import AgentConfig, AgentMap, AgentStep, ExplorationAgent, GoalSchedule
from symnav.robot.recording import Recorder, Recording, load_recording

__all__ = ["AgentConfig", "AgentMap", "AgentStep", "ExplorationAgent", "GoalSchedule", "Recorder", "Recording",
           "load_recording"]
