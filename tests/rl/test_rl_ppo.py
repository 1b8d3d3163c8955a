"""PPO pieces: GAE against hand values, advantage normalisation, minibatch plans, one update's effect."""

import numpy as np
import pytest
import torch
from rl_standins import CELL, G, tiny_net

from symnav.errors import SymnavError
from symnav.rl.distributed import Ranks
from symnav.rl.ppo import Batch, PPOConfig, minibatch_plan, normalise_advantages, ppo_update
from symnav.rl.rollout import Rollout, compute_gae

REWARDS = torch.tensor([[1.0], [2.0], [3.0]])
VALUES = torch.tensor([[0.5], [1.0], [1.5]])


def test_gae_with_lambda_one_is_the_discounted_return_minus_the_value():
    adv, ret = compute_gae(REWARDS, VALUES, torch.zeros(3, 1, dtype=torch.bool), torch.tensor([4.0]), 0.5, 1.0)
    # returns: 3 + 0.5 * 4 = 5; 2 + 0.5 * 5 = 4.5; 1 + 0.5 * 4.5 = 3.25
    assert ret[:, 0].tolist() == [3.25, 4.5, 5.0]
    assert adv[:, 0].tolist() == [2.75, 3.5, 3.5]


def test_gae_with_lambda_zero_is_the_td_error_and_an_episode_end_stops_the_bootstrap():
    dones = torch.tensor([[False], [True], [False]])
    adv, _ = compute_gae(REWARDS, VALUES, dones, torch.tensor([4.0]), 0.5, 0.0)
    # t=0: 1 + 0.5 * 1.0 - 0.5; t=1 ends the episode: 2 - 1.0; t=2: 3 + 0.5 * 4 - 1.5
    assert adv[:, 0].tolist() == [1.0, 1.0, 3.5]
    adv, _ = compute_gae(REWARDS, VALUES, dones, torch.tensor([4.0]), 0.5, 1.0)
    assert adv[0, 0].item() == 1 + 0.5 * 2 - 0.5  # the return of t=0 is cut at t=1


def test_advantages_are_normalised_to_zero_mean_and_unit_population_std():
    adv = normalise_advantages(torch.tensor([1.0, 2.0, 3.0, 6.0]), Ranks())
    assert adv.mean().item() == pytest.approx(0.0, abs=1e-7)
    assert adv.std(correction=0).item() == pytest.approx(1.0, abs=1e-6)


def test_a_minibatch_plan_partitions_the_samples_once_per_epoch():
    cfg = PPOConfig(epochs=3, minibatches=4)
    plan = minibatch_plan(40, cfg, np.random.default_rng(0))
    assert len(plan) == 12 and {len(p) for p in plan} == {10}
    for epoch in range(3):
        assert sorted(torch.cat(plan[4 * epoch : 4 * epoch + 4]).tolist()) == list(range(40))
    assert not torch.equal(plan[0], plan[4])


def fixed_batch(n=32, seed=0):
    """Even samples took action 5, marked in channel 0, with advantage +1; odd ones action 9, marked in
    channel 1, with advantage -1."""
    g = torch.Generator().manual_seed(seed)
    states = (torch.rand(n, 8, G, G, generator=g) < 0.2).float()
    states[0::2, 0, :CELL, 5 * CELL : 6 * CELL] = 1.0
    states[1::2, 1, :CELL, 9 * CELL : 10 * CELL] = 1.0
    actions = torch.tensor([5, 9] * (n // 2))
    model = tiny_net()
    with torch.no_grad():
        logits, _ = model(states)
    log_probs = torch.distributions.Categorical(logits=logits).log_prob(actions)
    advantages = torch.tensor([1.0, -1.0] * (n // 2))
    return model, Batch(states, None, actions, log_probs, advantages, torch.zeros(n))


def test_an_update_raises_the_probability_of_advantaged_actions_and_reports_its_statistics():
    torch.manual_seed(0)
    model, batch = fixed_batch()
    cfg = PPOConfig(lr=1e-2, epochs=4, minibatches=2)
    opt = torch.optim.Adam(model.parameters(), lr=cfg.lr)
    stats = ppo_update(model, opt, batch, minibatch_plan(len(batch), cfg, np.random.default_rng(0)), cfg, Ranks())
    with torch.no_grad():
        logits, _ = model(batch.states)
    new = torch.distributions.Categorical(logits=logits).log_prob(batch.actions)
    assert (new - batch.log_probs)[0::2].min() > 0  # action 5 more likely everywhere
    assert (new - batch.log_probs)[1::2].max() < 0  # action 9 less likely
    assert set(stats) == {"policy_loss", "value_loss", "entropy", "approx_kl", "clip_fraction", "grad_norm"}
    assert 4.0 < stats["entropy"] < np.log(256)  # near uniform over the 256 cells at initialisation
    assert stats["approx_kl"] >= 0 and 0 <= stats["clip_fraction"] <= 1


def test_the_gradient_norm_is_clipped():
    torch.manual_seed(0)
    model, batch = fixed_batch()
    cfg = PPOConfig(lr=1.0, epochs=1, minibatches=1, max_grad_norm=1e-3)
    before = torch.nn.utils.parameters_to_vector(model.parameters()).clone()
    opt = torch.optim.SGD(model.parameters(), lr=cfg.lr)
    ppo_update(model, opt, batch, [torch.arange(len(batch))], cfg, Ranks())
    step = torch.nn.utils.parameters_to_vector(model.parameters()) - before
    assert step.norm().item() == pytest.approx(1e-3, rel=1e-4)


@pytest.mark.parametrize(
    ("field", "value", "message"),
    [("epochs", 0, "ppo.epochs is 0"), ("lr", 0.0, "ppo.lr is 0.0"), ("clip", 1.5, "ppo.clip is 1.5")],
)
def test_bad_ppo_settings_are_one_sentence(field, value, message):
    with pytest.raises(SymnavError, match=message):
        PPOConfig(**{field: value})


def test_a_rollout_stores_binary_states_exactly_and_refuses_others():
    rollout = Rollout.empty(2, 3, (8, G, G), with_frontier=False, device=torch.device("cpu"))
    states = (torch.rand(3, 8, G, G) < 0.3).float()
    rollout.put_states(1, states)
    assert rollout.states.dtype == torch.uint8 and torch.equal(rollout.states[1].float(), states)
    with pytest.raises(SymnavError, match="cannot keep exactly"):
        rollout.put_states(0, states * 0.5)
