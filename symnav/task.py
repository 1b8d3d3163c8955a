"""The exploration task's shape, in one place: the local window, the goal grid, the decision period and the
episode length (paper Sec. 3.1-3.2; docs/architecture.md, "Global policies").

Every stage reads these numbers from :data:`TASK` when it builds a default: the policy state's window
(:func:`symnav.mapping.policy_state`), the agent's ``local_size`` and ``decision_period``
(:class:`symnav.robot.AgentConfig`, :class:`symnav.robot.ExplorationAgent`), the episode loop, the gymnasium
env's ``episode_steps`` and ``decision_period``, the networks' ``input_size`` (:class:`symnav.policy.NetConfig`),
the evaluation's and benchmark's T, and the command line's ``--steps`` defaults. A config that gives a value of
its own (a checkpoint's ``config.json``, ``--set env.decision_period=...``) keeps it; a default is taken when the
config is made, so the task is changed for a whole process by rebinding :data:`TASK` before anything is built.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from symnav.errors import SymnavError


@dataclass(frozen=True)
class TaskConfig:
    """The task: a ``window`` x ``window`` local map around the agent (G), a ``goal_grid`` x ``goal_grid`` grid of
    goal cells over it (the learned policies' actions), a global decision every ``decision_period`` low-level
    steps, episodes of ``episode_steps`` low-level steps (T). The paper's: G = 240, 16 x 16, 25, T = 1000.

    The goal grid is read once, when :mod:`symnav.policy.base` is imported (every network outputs
    ``goal_grid ** 2`` logits and every labelled dataset stores that many), so it is changed by changing its
    default here."""

    window: int = 240
    goal_grid: int = 16
    decision_period: int = 25
    episode_steps: int = 1000

    def __post_init__(self) -> None:
        for name in ("window", "goal_grid", "decision_period", "episode_steps"):
            if getattr(self, name) < 1:
                raise SymnavError(f"task {name} is {getattr(self, name)}; pass a positive whole number.")
        if self.window % self.goal_grid or self.window % 2:
            raise SymnavError(f"task window {self.window} is not an even multiple of the {self.goal_grid} x "
                              f"{self.goal_grid} goal grid; pass an even multiple of it (the paper's: 240).")


TASK = TaskConfig()


def task_value(name: str, value: int | None = None) -> int:
    """``value``, or when it is None the current task's ``name`` (``window``, ``decision_period``, ...)."""
    return getattr(TASK, name) if value is None else value


def task_field(name: str):
    """A dataclass field whose default is the current task's ``name``, read when the config is made."""
    return field(default_factory=lambda: getattr(TASK, name))
