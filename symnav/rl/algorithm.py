"""What a training algorithm is to the one training loop (:mod:`symnav.rl.loop`): PPO
(:class:`symnav.rl.ppo.PPO`) and imitation (:class:`symnav.rl.imitation.DAgger`) plug into it.

The loop owns the episodes (seeded rounds in which every environment runs one whole episode), the run folder, the
checkpoints and resume, ``torchrun``, TensorBoard and the progress bar. An algorithm says what its run is
(:meth:`Algorithm.identity`, recorded in ``run.json``), how many decisions a collection holds, and what one episode
round does after the environments are reset (:meth:`Algorithm.round`: collect, update, count); an algorithm that
keeps data beside the weights saves it before each checkpoint and reloads it on resume.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, ClassVar

import numpy as np

if TYPE_CHECKING:
    from symnav.rl.loop import RoundLoop


class Algorithm:
    """A training algorithm of the loop; ``name`` is recorded as the run's recipe stage."""

    name: ClassVar[str]
    teacher: str | None = None  # the environments label every decision with this teacher

    lr: float  # Adam's learning rate and epsilon
    adam_eps: float

    def identity(self, budget_steps: int) -> dict:
        """The algorithm's settings for ``run.json`` (a run resumes only with the same)."""
        raise NotImplementedError

    def validate(self, decisions: int, envs: int) -> None:
        """Refuse settings that do not fit episodes of ``decisions`` decisions in ``envs`` environments."""

    def horizon(self, decisions: int) -> int:
        """Decisions per collection (dividing an episode's ``decisions``)."""
        raise NotImplementedError

    def start(self, loop: RoundLoop) -> None:
        """Prepare for the run (after the model and optimiser exist, before a resume)."""

    def round(self, loop: RoundLoop, rng: np.random.Generator) -> None:
        """One episode round after the reset: collect, update, and ``loop.count_update`` each update."""
        raise NotImplementedError

    def save(self, loop: RoundLoop) -> None:
        """Persist what the next checkpoint's resume needs besides weights and optimiser (every rank calls it)."""

    def resume(self, loop: RoundLoop) -> None:
        """Reload what :meth:`save` wrote up to the resumed checkpoint (every rank calls it)."""
