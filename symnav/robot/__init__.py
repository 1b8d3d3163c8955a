"""The agent stack on a robot's own sensor stream: :class:`ExplorationAgent` (depth + odometry in, actions out)
and recorded streams: ROS 2 bags and symnav's older ``recording.npz`` (docs/robot.md). The simulator's episode
loop (:mod:`symnav.env`) is built on it."""

from symnav.robot.agent import AgentConfig, AgentMap, AgentStep, ExplorationAgent, GoalSchedule
from symnav.robot.bagwriter import BagRecorder
from symnav.robot.recording import Recording, load_recording

__all__ = ["AgentConfig", "AgentMap", "AgentStep", "BagRecorder", "ExplorationAgent", "GoalSchedule", "Recording",
           "load_recording"]
