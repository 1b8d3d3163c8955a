"""One exploration episode driven by a global policy, and its record (docs/design.md, "Evaluation").

The global policy decides every ``decision_period`` steps (25, the paper's) and may re-target in between
(:meth:`~symnav.policy.base.GlobalPolicy.retarget`), timed as on a robot (docs/robot.md); a privileged policy
(the oracle) also gets the ground truth with each context; the area seen (the paper's metric) is logged at step 0
and every ``record_every`` steps.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from symnav.env.agent import Explorer
from symnav.policy.base import GlobalPolicy
from symnav.robot import GoalSchedule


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


def run_episode(
    explorer: Explorer,
    policy: GlobalPolicy,
    rng: np.random.Generator,
    steps: int = 1000,
    decision_period: int = 25,
    record_every: int = 25,
    on_step: Callable[[Explorer], None] | None = None,
) -> EpisodeRecord:
    """Run ``steps`` low-level steps of ``policy`` on ``explorer`` from its episode's start, the goals timed by
    the agent's :class:`~symnav.robot.GoalSchedule` as :meth:`~symnav.robot.ExplorationAgent.act` times them."""
    explorer.reset()
    schedule = GoalSchedule(policy, rng, decision_period)
    area = [(0, explorer.area_seen_m2())]
    for t in range(steps):
        ctx = explorer.context(privileged=policy.privileged)
        explorer.step(schedule.next_goal(ctx, explorer.status))
        if on_step is not None:
            on_step(explorer)
        if (t + 1) % record_every == 0 or t + 1 == steps:
            area.append((t + 1, explorer.area_seen_m2()))
    return EpisodeRecord(
        area_seen_m2=area,
        true_path=np.array(explorer.true_path),
        estimated_path=np.array(explorer.estimated_path),
        goals=schedule.goals,
        pose_error_m=explorer.pose_error_m(),
    )
