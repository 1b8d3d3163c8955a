"""``symnav/Explore-v0``: the exploration task at the level of global decisions, for reinforcement learning.

One ``step`` is one global decision of the paper (Sec. 3.2): the action ``a = 16 * row + col`` picks a cell of the
16 x 16 goal grid over the agent's local window, whose centre pixel becomes the long-term goal, and the agent stack
then runs ``decision_period`` (25, the task's: :mod:`symnav.task`) low-level steps toward it. The observation is the
8 x G x G state (docs/design.md, "Global policy"); the reward is the newly seen area in m2 times ``reward_scale``,
0.02 as Neural-SLAM's, so that an episode's return is of order one (docs/training.md, "Settings"; the scale tried
first: results/val/NOTES.md, "Tuning history"). An episode is ``episode_steps`` (1000) low-level steps = 40
decisions, then it is truncated. ``info`` carries ``area_seen_m2`` and the local ``frontier`` map (for FBE-RL); with
``teacher`` set (imitation, :mod:`symnav.policy.teachers`) also the teacher's label of the state just observed,
``teacher_action`` and ``teacher_logits`` (256,), computed here, where the ground truth is, and never part of the
observation.
"""

from __future__ import annotations

import contextlib
import dataclasses
from collections.abc import Iterator
from dataclasses import dataclass, field

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from symnav.env.agent import AgentConfig, Explorer
from symnav.errors import SymnavError
from symnav.policy.base import GRID
from symnav.policy.teachers import TEACHERS, Teacher, make_teacher
from symnav.task import task_field
from symnav.world import episodes, load_scene


@dataclass
class EnvConfig:
    """The RL task: which episodes, how long, how rewarded, and the agent stack under the policy."""

    scenes: str = "procedural-small/train"
    agent: AgentConfig = field(default_factory=AgentConfig)
    episode_steps: int = task_field("episode_steps")
    decision_period: int = task_field("decision_period")
    reward_scale: float = 0.02
    teacher: str | None = None  # label every decision in ``info`` (one of symnav.policy.teachers.TEACHERS)

    def __post_init__(self) -> None:
        if self.teacher is not None and self.teacher not in TEACHERS:
            raise SymnavError(f"unknown teacher '{self.teacher}'; choose one of: {', '.join(TEACHERS)}.")
        if self.episode_steps <= 0 or self.decision_period <= 0:
            raise SymnavError(
                f"episode_steps ({self.episode_steps}) and decision_period ({self.decision_period}) must be "
                "positive; pass positive step counts."
            )


class ExploreEnv(gym.Env):
    """Gymnasium environment over the episodes of ``cfg.scenes`` (one drawn at random at each reset).

    The settings are an :class:`EnvConfig` or, as gymnasium's own environments take theirs, its fields as keyword
    arguments: ``gymnasium.make("symnav/Explore-v0", scenes="mp3d/val", episode_steps=500)``.
    """

    metadata = {"render_modes": []}

    def __init__(self, cfg: EnvConfig | None = None, **settings):
        if settings:
            if cfg is not None:
                raise SymnavError("ExploreEnv takes an EnvConfig or its fields as keywords, not both; pass "
                                  f"cfg=EnvConfig({', '.join(f'{k}=...' for k in settings)}) alone.")
            fields = {f.name for f in dataclasses.fields(EnvConfig)}
            unknown = sorted(set(settings) - fields)
            if unknown:
                raise SymnavError(f"symnav/Explore-v0 has no setting {', '.join(unknown)}; its settings are the "
                                  f"fields of EnvConfig: {', '.join(sorted(fields))}.")
            cfg = EnvConfig(**settings)
        self.cfg = cfg or EnvConfig()
        self.episodes = episodes(self.cfg.scenes)
        g = self.cfg.agent.local_size
        self.observation_space = spaces.Box(0.0, 1.0, (8, g, g), np.float32)
        self.action_space = spaces.Discrete(GRID * GRID)
        self.explorer: Explorer | None = None
        self.teacher: Teacher | None = None
        if self.cfg.teacher is not None:
            self.teacher = make_teacher(self.cfg.teacher, self.cfg.agent.planner)
        self._area = 0.0
        self._episode: tuple[int, str, int | None] = (-1, "", None)  # index, scene, reset seed

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        index = (options or {}).get("episode")
        if index is None:
            index = int(self.np_random.integers(len(self.episodes)))
        episode = self.episodes[index]
        self._episode = (index, episode.scene, seed)
        with self._named_failures():
            self.explorer = Explorer(
                load_scene(episode.scene), episode, self.cfg.agent, int(self.np_random.integers(2**31))
            )
            self.explorer.reset()
            if self.teacher is not None:
                self.teacher.reset(np.random.default_rng(int(self.np_random.integers(2**31))))
            self._area = self.explorer.area_seen_m2()
            return self._observe()

    def step(self, action):
        if self.explorer is None:
            raise RuntimeError("call reset() before step()")
        with self._named_failures():
            ctx = self.explorer.context()
            goal = ctx.goal_cell(int(action))
            for _ in range(self.cfg.decision_period):
                self.explorer.step(goal)
                if self.explorer.steps >= self.cfg.episode_steps:
                    break
            area = self.explorer.area_seen_m2()
            reward = (area - self._area) * self.cfg.reward_scale
            self._area = area
            truncated = self.explorer.steps >= self.cfg.episode_steps
            obs, info = self._observe()
            return obs, float(reward), False, truncated, info

    @contextlib.contextmanager
    def _named_failures(self) -> Iterator[None]:
        """An error inside the agent stack becomes one sentence naming the episode, its scene and its seed (a
        training run stops with it and resumes from its last checkpoint when started again)."""
        try:
            yield
        except SymnavError:
            raise
        except Exception as exc:
            index, scene, seed = self._episode
            steps = 0 if self.explorer is None else self.explorer.steps
            raise SymnavError(
                f"episode {index} of '{self.cfg.scenes}' (scene {scene}, reset seed {seed}) failed at step {steps} "
                f"with {type(exc).__name__}: {exc}; run the same command again to resume from the last checkpoint."
            ) from exc

    def _observe(self) -> tuple[np.ndarray, dict]:
        ctx = self.explorer.context(privileged=self.teacher is not None and self.teacher.privileged)
        info = {
            "area_seen_m2": self._area,
            "frontier": ctx.frontier.astype(np.uint8),
            "steps": self.explorer.steps,
        }
        if self.teacher is not None:
            label = self.teacher.label(ctx)
            info["teacher_action"], info["teacher_logits"] = label.action, label.logits
        return ctx.state, info


def make_vector_env(cfg: EnvConfig, num_envs: int) -> gym.vector.VectorEnv:
    """``num_envs`` copies of :class:`ExploreEnv` in subprocesses, reset in the same step they truncate.

    Every episode has the same length, so all copies truncate together and the observation returned with
    ``truncated`` is already the first of the next episode (``info["final_obs"]`` holds the last one).
    Seed it with ``vec.reset(seed=s)``: copy ``k`` gets seed ``s + k``.
    """
    if num_envs <= 0:
        raise SymnavError(f"{num_envs} is not a positive number of environments; give 1 or more.")
    return gym.vector.AsyncVectorEnv(
        [lambda: ExploreEnv(cfg) for _ in range(num_envs)],
        autoreset_mode=gym.vector.AutoresetMode.SAME_STEP,
    )
