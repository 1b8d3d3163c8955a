"""One exploration episode driven by a global policy, and its record (docs/design.md, "Evaluation").

The global policy decides every ``decision_period`` steps (the task's, 25: :mod:`symnav.task`) and may re-target
in between (:meth:`~symnav.policy.base.GlobalPolicy.retarget`), timed as on a robot (docs/robot.md); a privileged
policy (the oracle) also gets the ground truth with each context; the area seen (the paper's metric) is logged at
step 0 and every ``record_every`` steps.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from symnav.env.agent import Explorer
from symnav.policy.base import Cell, DecisionContext, GlobalPolicy
from symnav.robot import GoalSchedule
from symnav.task import task_value

RECORD_EVERY = 25  # steps between two points of the area curve


@dataclass
class EpisodeRecord:
    """What an episode leaves: the coverage curve, the paths and the final pose error."""

    area_seen_m2: list[tuple[int, float]]
    true_path: np.ndarray
    estimated_path: np.ndarray
    goals: list[tuple[int, tuple[int, int]]] = field(default_factory=list)
    pose_error_m: float = 0.0

    @property
    def final_area_m2(self) -> float:
        return self.area_seen_m2[-1][1]


class EpisodeRun:
    """One episode of ``policy`` on ``explorer`` stepped from outside, one low-level step at a time: what
    :func:`run_episode` loops over, and what a batched evaluation steps in lockstep with other episodes, taking
    their decisions together (:func:`symnav.policy.learned.decide_together`)."""

    def __init__(
        self,
        explorer: Explorer,
        policy: GlobalPolicy,
        rng: np.random.Generator,
        steps: int | None = None,
        decision_period: int | None = None,
        record_every: int = RECORD_EVERY,
        on_step: Callable[[Explorer], None] | None = None,
    ):
        self.explorer, self.policy, self.steps = explorer, policy, task_value("episode_steps", steps)
        self.record_every, self.on_step = record_every, on_step
        explorer.reset()
        self.schedule = GoalSchedule(policy, rng, decision_period)
        self.area = [(0, explorer.area_seen_m2())]
        self.t = 0

    @property
    def done(self) -> bool:
        return self.t >= self.steps

    @property
    def deciding(self) -> bool:
        """Whether this step is a global decision (every ``decision_period``-th step)."""
        return self.schedule.deciding

    def context(self) -> DecisionContext:
        """What the policy sees at this step."""
        return self.explorer.context(privileged=self.policy.privileged)

    def step(self, ctx: DecisionContext, decided: Cell | None = None) -> None:
        """One low-level step toward this step's goal, decided (or kept) at ``ctx``; ``decided`` is the goal of a
        decision the policy took outside (:meth:`~symnav.robot.GoalSchedule.next_goal`)."""
        self.explorer.step(self.schedule.next_goal(ctx, self.explorer.status, decided))
        if self.on_step is not None:
            self.on_step(self.explorer)
        self.t += 1
        if self.t % self.record_every == 0 or self.t == self.steps:
            self.area.append((self.t, self.explorer.area_seen_m2()))

    def finish(self) -> EpisodeRecord:
        """Step the episode to its end, alone; its record."""
        while not self.done:
            self.step(self.context())
        return self.record()

    def record(self) -> EpisodeRecord:
        explorer = self.explorer
        return EpisodeRecord(
            area_seen_m2=self.area,
            true_path=np.array(explorer.true_path),
            estimated_path=np.array(explorer.estimated_path),
            goals=self.schedule.goals,
            pose_error_m=explorer.pose_error_m(),
        )


def run_episode(
    explorer: Explorer, policy: GlobalPolicy, rng: np.random.Generator, steps: int | None = None, **options
) -> EpisodeRecord:
    """Run ``steps`` low-level steps (the task's T by default) of ``policy`` on ``explorer`` from its episode's
    start, the goals timed by the agent's :class:`~symnav.robot.GoalSchedule` as
    :meth:`~symnav.robot.ExplorationAgent.act` times them; ``options`` are :class:`EpisodeRun`'s
    (``decision_period``, ``record_every``, ``on_step``)."""
    return EpisodeRun(explorer, policy, rng, steps, **options).finish()
