"""Goal statistics of an actor (``symnav.experiments.goals``) on states with known answers."""

from __future__ import annotations

import math

import pytest
import torch

from symnav.errors import SymnavError
from symnav.experiments.goals import cell_fraction, goal_statistics, goal_table
from symnav.policy.networks import build_global_policy


class ExploredAvoider(torch.nn.Module):
    """An actor with uniform goals over the cells that are at most half explored, none on the others."""

    masks_frontiers = False

    def forward(self, state, frontier=None):
        explored = cell_fraction(state[:, 1]) > 0.5
        return torch.where(explored, -1e4, 0.0), torch.zeros(len(state), 1)


def states_with_explored_halves(n: int = 4, size: int = 32) -> torch.Tensor:
    states = torch.zeros(n, 8, size, size)
    for k in range(n):  # state k has its first k + 1 quarters of rows explored
        states[k, 1, : (k + 1) * size // 4] = 1.0
    states[-1, 1, :, : size // 2] = 0.0  # the last one only its right half, so every state differs
    return states


def test_uniform_goals_give_the_uniform_figures():
    model = build_global_policy("ans")
    for p in model.actor.parameters():
        torch.nn.init.zeros_(p)
    states = torch.rand(3, 8, model.cfg.input_size, model.cfg.input_size)
    stats = goal_statistics(model, states)
    assert stats["entropy"] == pytest.approx(math.log(256), abs=1e-9)
    assert stats["mass_explored"] == pytest.approx(stats["share_explored"], abs=1e-12)
    assert stats["state_tv"] == pytest.approx(0.0, abs=1e-12)
    assert stats["favourite"] == pytest.approx(1 / 256, abs=1e-12)


def test_an_actor_that_avoids_explored_cells_puts_no_mass_there_and_depends_on_the_state():
    states = states_with_explored_halves()
    (stats,) = goal_table({"avoider": ExploredAvoider()}, states).values()
    assert stats["mass_explored"] < 1e-12 and stats["share_explored"] == pytest.approx((1 + 2 + 3 + 2) / 4 / 4)
    assert stats["entropy"] == pytest.approx(sum(math.log(256 * (1 - f)) for f in (1 / 4, 2 / 4, 3 / 4, 2 / 4)) / 4)
    assert 0.3 < stats["state_tv"] < 1.0


def test_needs_two_states():
    with pytest.raises(SymnavError, match="at least 2 states"):
        goal_statistics(ExploredAvoider(), torch.zeros(1, 8, 32, 32))
