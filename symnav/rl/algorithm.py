"""What a training algorithm is to the one training loop (:mod:`symnav.rl.loop`), and the registry of them: PPO
(:class:`symnav.rl.ppo.PPO`) and imitation (:class:`symnav.rl.imitation.DAgger`) plug into it.

The loop owns the episodes (seeded rounds in which every environment runs one whole episode), the run folder, the
checkpoints and resume, ``torchrun``, TensorBoard and the progress bar. An algorithm says what its run is
(:meth:`Algorithm.identity`, recorded in ``run.json``), how many decisions a collection holds, and what one episode
round does after the environments are reset (:meth:`Algorithm.round`: collect, update, count); an algorithm that
keeps data beside the weights saves it before each checkpoint and reloads it on resume. Each method's ``loop`` is
the loop's :class:`~symnav.rl.loop.RoundLoop`.

An algorithm joins by one line of :data:`ALGORITHMS` (its name, then ``"module:Class"``, imported on use) or, from
outside the package, one call of :func:`register_algorithm`; a recipe's stage names it with its settings
(:func:`make_algorithm`), and ``symnav train`` and ``symnav imitate`` are two of its entries.
"""

from __future__ import annotations

import importlib
from types import MappingProxyType
from typing import ClassVar

import numpy as np

from symnav.config import from_dict, to_dict
from symnav.errors import SymnavError, did_you_mean


class Algorithm:
    """A training algorithm of the loop; ``name`` is recorded as the run's recipe stage, ``config`` is the typed
    dataclass of its settings ``cfg`` (with Adam's ``lr`` and ``adam_eps``), recorded in ``run.json`` under the
    algorithm's name."""

    name: ClassVar[str]
    config: ClassVar[type]
    teacher: str | None = None  # the environments label every decision with this teacher

    def __init__(self, cfg=None):
        self.cfg = self.config() if cfg is None else cfg
        self.lr, self.adam_eps = self.cfg.lr, self.cfg.adam_eps

    @classmethod
    def from_settings(cls, settings: dict, where: str = "") -> Algorithm:
        """The algorithm with ``settings``, the fields of its ``config`` (SymnavError naming a bad key)."""
        return cls(from_dict(cls.config, settings, where or cls.name))

    def identity(self, budget_steps: int) -> dict:
        """The algorithm's settings for ``run.json`` (a run resumes only with the same)."""
        return {self.name: to_dict(self.cfg)}

    def recorded_as(self, run: dict, budget_steps: int) -> bool:
        """Whether a run's recorded ``run.json`` identity ``run`` was trained with these settings."""
        return from_dict(self.config, run[self.name]) == self.cfg

    def validate(self, decisions: int, envs: int) -> None:
        """Refuse settings that do not fit episodes of ``decisions`` decisions in ``envs`` environments."""

    def horizon(self, decisions: int) -> int:
        """Decisions per collection (dividing an episode's ``decisions``)."""
        raise NotImplementedError

    def start(self, loop) -> None:
        """Prepare for the run (after the model and optimiser exist, before a resume)."""

    def round(self, loop, rng: np.random.Generator) -> None:
        """One episode round after the reset: collect, update, and ``loop.count_update`` each update."""
        raise NotImplementedError

    def save(self, loop) -> None:
        """Persist what the next checkpoint's resume needs besides weights and optimiser (every rank calls it)."""

    def resume(self, loop) -> None:
        """Reload what :meth:`save` wrote up to the resumed checkpoint (every rank calls it)."""


_REGISTERED: dict[str, str | type[Algorithm]] = {
    "ppo": "symnav.rl.ppo:PPO",
    "imitation": "symnav.rl.imitation:DAgger",
}
ALGORITHMS = MappingProxyType(_REGISTERED)  # name -> "module:Class" or the class itself
LEGACY_ALGORITHM = "ppo"  # the algorithm of a run recorded before run.json named it


def register_algorithm(name: str, algorithm: str | type[Algorithm]) -> None:
    """Make ``algorithm`` (a class, or ``"module:Class"``) a training algorithm named ``name``; a recipe's stage
    then names it. A name is one word (a recipe is its stages' names joined by ``-``)."""
    if not name or "-" in name or name in _REGISTERED:
        raise SymnavError(f"algorithm name '{name}' is empty, holds a '-' or is taken; register another name.")
    _REGISTERED[name] = algorithm


def algorithm_class(name: str) -> type[Algorithm]:
    """The class of the algorithm registered as ``name``."""
    if name not in ALGORITHMS:
        raise SymnavError(f"unknown training algorithm '{name}'{did_you_mean(name, ALGORITHMS)}; choose one of: "
                          f"{', '.join(ALGORITHMS)}.")
    target = ALGORITHMS[name]
    if isinstance(target, str):
        module, attribute = target.split(":")
        target = getattr(importlib.import_module(module), attribute)
    return target


def make_algorithm(name: str, settings: dict | None = None) -> Algorithm:
    """The algorithm ``name`` with ``settings`` (its config's fields, and for imitation its ``teacher``)."""
    return algorithm_class(name).from_settings(dict(settings or {}))
