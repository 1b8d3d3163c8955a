"""The table of global-policy network architectures, without torch: which trunk, actor and critic each network
name has (docs/design.md, "Global policy"; the networks themselves are :mod:`symnav.policy.networks`).

It is kept apart from the networks so that the policy registry (:mod:`symnav.policy`) can list the learned
policies without importing torch.
"""

from __future__ import annotations

import types
from dataclasses import dataclass


@dataclass(frozen=True)
class Architecture:
    """The parts of one network: ``trunk`` "plain" | "p4", ``actor`` "fc" | "p4conv", ``critic`` "flatten" |
    "sgpp" | "gap", and whether the actor is masked to frontier cells (FBE-RL)."""

    trunk: str
    actor: str
    critic: str
    masks_frontiers: bool = False


ARCHITECTURES = types.MappingProxyType({
    "ans": Architecture("plain", "fc", "flatten"),
    "s-ans": Architecture("p4", "fc", "sgpp"),
    "e-ans": Architecture("p4", "fc", "flatten"),
    "g-ans": Architecture("p4", "fc", "gap"),
    "fbe-rl": Architecture("plain", "fc", "flatten", masks_frontiers=True),
    "s-ans-fc": Architecture("p4", "p4conv", "sgpp"),
})
POLICY_NAMES = tuple(ARCHITECTURES)
