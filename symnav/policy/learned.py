"""A trained global-policy network as a :class:`~symnav.policy.base.GlobalPolicy` (paper Sec. 3.2).

At each decision the network reads the 8 x G x G state (and, for ``fbe-rl``, the local frontier map) and the goal
is a cell of the 16 x 16 grid drawn from the actor's distribution, as the paper's evaluation samples it, or its
most likely cell with ``deterministic``. Without ``checkpoint`` the policy loads the shipped weights that
``checkpoints/default.json`` names for it (outside a clone, ``$SYMNAV_CHECKPOINTS`` names the folder). The
shipped weights live in one layout,
``checkpoints/<recipe>/<domain>/<policy>/seed<k>/``, with ``<recipe>`` ``ppo`` (PPO only), ``imitation`` (the end
of the imitation phase) or ``imitation-ppo`` (imitation, then PPO fine-tuning); see docs/training.md.
"""

from __future__ import annotations

import json
import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import torch

from symnav.errors import SymnavError
from symnav.policy.base import Cell, DecisionContext, GlobalPolicy
from symnav.policy.checkpoint import load_policy
from symnav.policy.networks import GlobalPolicyNet

CHECKPOINTS_ENV = "SYMNAV_CHECKPOINTS"  # names the folder of the shipped weights (docs/policies.md)
CLONE_CHECKPOINTS = Path(__file__).resolve().parents[2] / "checkpoints"  # a clone's (an editable install's)


def checkpoints_root() -> Path:
    """The folder of the shipped weights: ``$SYMNAV_CHECKPOINTS`` when set, else the ``checkpoints/`` folder of
    the clone symnav runs from (a wheel carries no weights; docs/policies.md, "Shipped weights")."""
    named = os.environ.get(CHECKPOINTS_ENV)
    return Path(named) if named else CLONE_CHECKPOINTS


def checkpoint_folder(recipe: str, domain: str, name: str, seed: int = 0, root: str | Path | None = None) -> Path:
    """``<root>/<recipe>/<domain>/<name>/seed<seed>`` (``root``: :func:`checkpoints_root`): where the weights of
    one training run are shipped."""
    return Path(root or checkpoints_root()) / recipe / domain / name / f"seed{seed}"


def default_checkpoints() -> dict[str, str]:
    """``default.json`` of :func:`checkpoints_root`: for each network, the shipped folder (relative to it) that a
    policy without ``--checkpoint`` runs."""
    path = checkpoints_root() / "default.json"
    if not path.is_file():
        where = f"${CHECKPOINTS_ENV} names '{path.parent}'" if os.environ.get(CHECKPOINTS_ENV) else \
            f"symnav is not run from a clone ('{path.parent}' does not exist)"
        raise SymnavError(f"the shipped weights are not found: {where}, and it holds no default.json; set "
                          f"{CHECKPOINTS_ENV} to the checkpoints/ folder of a clone of the symnav repository, or "
                          f"give the checkpoint folder of weights you trained.")
    return json.loads(path.read_text())


def shipped_checkpoint(name: str) -> Path:
    """The folder of the shipped weights that policy ``name`` runs by default."""
    relative = default_checkpoints().get(name)
    root = checkpoints_root()
    folder = root / relative if relative else root
    if relative is None or not (folder / "config.json").exists():
        raise SymnavError(
            f"no trained weights for '{name}' are shipped (checkpoints/default.json names none, or its folder is "
            f"missing); train them (`symnav train`) and load the run's policy/ folder as the checkpoint."
        )
    return folder


class NetworkPolicy(GlobalPolicy):
    """Goals from a :class:`~symnav.policy.networks.GlobalPolicyNet`: sampled, or the arg-max with
    ``deterministic``."""

    def __init__(self, model: GlobalPolicyNet, deterministic: bool = False):
        self.model = model.eval()
        self.name = model.name
        self.deterministic = deterministic
        self.generator = torch.Generator()

    def reset(self, rng: np.random.Generator) -> None:
        super().reset(rng)
        self.generator.manual_seed(int(rng.integers(2**63)))

    def decide(self, ctx: DecisionContext) -> Cell:
        return decide_together([self], [ctx])[0]

    def for_another_episode(self) -> NetworkPolicy:
        """A policy of the same network (shared, not copied) with its own generator, for an episode run beside
        this one's (a batched evaluation)."""
        return NetworkPolicy(self.model, self.deterministic)


@torch.no_grad()
def decide_together(policies: Sequence[NetworkPolicy], contexts: Sequence[DecisionContext]) -> list[Cell]:
    """The goals of decisions of several episodes, ``policies[k]`` deciding at ``contexts[k]``, from one forward
    pass of their shared network over the stacked states (docs/design.md, "Evaluation"): each goal is drawn from
    its own row with its own policy's generator, exactly as the policy deciding alone draws it
    (:meth:`NetworkPolicy.decide` is this function on one episode), so only the logits' last bits can differ from
    a lone decision's, as a batched forward adds up in another order."""
    model = policies[0].model
    if any(p.model is not model for p in policies):
        raise SymnavError("decisions taken together must share one network; make each episode's policy with "
                          "NetworkPolicy.for_another_episode.")
    state = torch.from_numpy(np.stack([ctx.state for ctx in contexts]))
    frontier = torch.from_numpy(np.stack([ctx.frontier for ctx in contexts])) if model.masks_frontiers else None
    logits, value = model(state, frontier)
    goals = []
    for k, (policy, ctx) in enumerate(zip(policies, contexts, strict=True)):
        step = model.step_from(logits[k : k + 1], value[k : k + 1, 0], deterministic=policy.deterministic,
                               generator=policy.generator)
        goals.append(ctx.goal_cell(int(step.action[0])))
    return goals


def load_network_policy(name: str, checkpoint: str | Path | None = None, deterministic: bool = False) -> NetworkPolicy:
    """Learned policy ``name`` from ``checkpoint`` (a folder of ``save_policy``), else from the shipped weights."""
    model, _, _ = load_policy(checkpoint or shipped_checkpoint(name), expected_name=name)
    return NetworkPolicy(model, deterministic)
