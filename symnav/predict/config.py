"""The gain predictor's typed configs, torch-free (the CLI reads their defaults): the dataset and the training run
(docs/training.md, "Gain predictor")."""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field

from symnav.env import AgentConfig
from symnav.errors import SymnavError
from symnav.task import task_field, task_value
from symnav.world import episodes

FORMAT = "symnav-gain-dataset/1"
PLANES = ("obstacle", "explored", "visible", "free")  # bit planes: the agent's map, then the label of each target
CAST = "cast"  # the coarse plane: the exact gain of each cast_factor x cast_factor block (float16 m2, NaN: none)
TRAIN_SPLITS = ("procedural-small/train", "mp3d/train")


@dataclass
class DatasetConfig:
    """What a dataset is: two builds with equal configs may share an output folder."""

    splits: tuple[str, ...] = TRAIN_SPLITS
    visits: tuple[str, ...] = ("frontier", "frontier-gain-cast-oracle")  # explorers, in turn over the episodes
    every: int = 4  # keep every ``every``-th global decision of an episode, from the first
    crop: int = 384  # map cells of the square cut around the agent (19.2 m at 5 cm)
    cast_factor: int = 8  # map cells per block (a side) of the cast plane: the predictor's coarse cell
    steps: int = task_field("episode_steps")
    episodes: int | None = None  # only the first EPISODES episodes of each split (None: all)
    seed: int = 0
    max_gb: float = 2.0  # bound of the packed planes; a build that would pass it is refused before it starts
    agent: AgentConfig = field(default_factory=AgentConfig)

    def __post_init__(self) -> None:
        if self.crop % 8 or self.crop <= 0:
            raise SymnavError(f"dataset crop = {self.crop} is not a positive multiple of 8 map cells; use e.g. 384.")
        if self.cast_factor < 1 or self.crop % self.cast_factor:
            raise SymnavError(f"dataset cast_factor = {self.cast_factor} does not divide the crop of {self.crop} map "
                              "cells; use a divisor of it, e.g. 8.")
        if self.every < 1:
            raise SymnavError(f"dataset every = {self.every} is not a positive number of decisions; use 1 or more.")

    @property
    def state_bytes(self) -> int:
        """Bytes of one stored state: the packed bit planes and the float16 cast plane."""
        return len(PLANES) * self.crop * self.crop // 8 + 2 * (self.crop // self.cast_factor) ** 2

    def jobs(self) -> list[tuple[str, int, str]]:
        """The (split, episode index, explorer) of every episode the dataset visits, in build order: the splits
        taken in turn, so that any part of a build covers each of them, and the explorers in turn."""
        lists = [[(split, index) for index in range(len(episodes(split)))[: self.episodes]] for split in self.splits]
        order = [pair for turn in itertools.zip_longest(*lists) for pair in turn if pair is not None]
        return [(split, index, self.visits[k % len(self.visits)]) for k, (split, index) in enumerate(order)]

    def bound_bytes(self) -> int:
        """The most bytes the packed states can take: every kept decision of every episode."""
        decisions = -(-self.steps // task_value("decision_period"))  # the episode loop's
        return len(self.jobs()) * -(-decisions // self.every) * self.state_bytes
