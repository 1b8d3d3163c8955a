"""Imitation by DAgger (symnav.rl.imitation) in the one loop, and PPO's start from an exported policy (--init)."""

from dataclasses import replace

import numpy as np
import pytest
import torch
from rl_standins import G, make_standin_envs, standin_run, tiny_net

from symnav.errors import SymnavError
from symnav.policy.checkpoint import load_policy
from symnav.rl.imitation import DAgger, ImitationConfig, LabelledStates, beta, imitation_loss
from symnav.rl.loop import run_training
from symnav.rl.ppo import PPO, PPOConfig

ROUND = 2 * 100  # envs x episode_steps of standin_run()


def train(out, run, steps):
    return run_training(out, run, steps, lambda n: make_standin_envs(run.env, n), progress=False)


def test_beta_falls_linearly_from_one_in_the_first_round_to_zero_in_the_last():
    assert [beta(e, 5) for e in range(5)] == [1.0, 0.75, 0.5, 0.25, 0.0]
    assert beta(0, 1) == 1.0 and beta(7, 5) == 0.0


def binary_states(n: int, seed: int = 0) -> torch.Tensor:
    g = torch.Generator().manual_seed(seed)
    return (torch.rand(n, 8, G, G, generator=g) < 0.3).to(torch.uint8)


@pytest.mark.parametrize("name", ["ans", "fbe-rl"])
def test_the_aggregate_keeps_states_so_that_the_network_computes_exactly_the_same(name):
    model = tiny_net(name)
    n = 6
    states = binary_states(n)
    frontier = (torch.rand(n, G, G, generator=torch.Generator().manual_seed(1)) < 0.01).to(torch.uint8)
    frontier[0] = 0  # no frontier at all: the network falls back to every cell
    logits = torch.randn(n, 256, generator=torch.Generator().manual_seed(2))
    labels = logits.argmax(dim=1)
    data = LabelledStates(n, 8, G, model.cfg.leading_pool, model.masks_frontiers)
    data.add(states, logits, labels, torch.arange(n, dtype=torch.float32), frontier)
    assert data.arrays["states"].shape[1] == LabelledStates.state_bytes(8, G, model.cfg.leading_pool)
    back, back_frontier, target, back_labels, returns = data.batch(np.arange(n))
    with torch.no_grad():
        expected = model(states.float(), frontier if model.masks_frontiers else None)
        got = model(back, back_frontier)
    assert torch.equal(expected[0], got[0]) and torch.equal(expected[1], got[1])
    assert torch.equal(returns, torch.arange(n, dtype=torch.float32))
    if model.masks_frontiers:  # targets and labels lie inside the network's own mask
        allowed = torch.isfinite(expected[0])
        assert bool(allowed[torch.arange(n), back_labels].all())
        assert not bool((torch.isfinite(target) & ~allowed).any())
    else:
        assert torch.equal(back_labels, labels)
        torch.testing.assert_close(target, logits, atol=2e-3, rtol=1e-3)  # float16


def test_the_soft_label_loss_is_the_cross_entropy_to_the_teacher_and_the_hard_one_to_its_label():
    model = tiny_net()
    data = LabelledStates(4, 8, G, model.cfg.leading_pool, False)
    logits = torch.full((4, 256), float("-inf"))
    logits[:, 7] = 0.0  # a one-hot soft label: the same as the hard label 7
    data.add(binary_states(4), logits, torch.full((4,), 7), torch.zeros(4), None)
    soft = imitation_loss(model, data, np.arange(4), ImitationConfig(value_coef=0.0))
    hard = imitation_loss(model, data, np.arange(4), ImitationConfig(value_coef=0.0, soft_labels=False))
    torch.testing.assert_close(soft[1], hard[1])
    assert soft[1].item() == pytest.approx(np.log(256), rel=0.05)  # a fresh network is near uniform


def test_imitation_learns_the_stand_in_teacher(tmp_path):
    # the stand-in's target is not carried by turns of the state as a building's is: no augmentation
    cfg = ImitationConfig(batch=16, updates=20, lr=3e-3, augment=False)
    run = replace(standin_run(imitation=True), algorithm=DAgger("stand-in", cfg))
    result = train(tmp_path / "out", run, 12 * ROUND)
    curve = [row[1] for row in result.state.curve]
    # The stand-in rewards goals near its target (the teacher's label), at most 1 a decision: 4 in the first round,
    # where the teacher drives (beta 1); about 0.2 a decision for uniform goals. The last round is the student's.
    assert curve[0] == 4.0 and curve[-1] > 1.3
    assert sorted(p.name for p in (tmp_path / "out" / "dataset").iterdir())[-1] == "round-000011.safetensors"


def test_a_run_over_the_dataset_bound_is_refused_before_anything_is_written(tmp_path):
    run = replace(standin_run(imitation=True), algorithm=DAgger("stand-in", ImitationConfig(max_dataset_mb=0.01)))
    with pytest.raises(SymnavError, match="would take .* MB, over imitation.max_dataset_mb=0.01"):
        train(tmp_path / "out", run, 10 * ROUND)
    assert not (tmp_path / "out").exists()


def test_fine_tuning_starts_from_the_exported_weights_bit_for_bit(tmp_path):
    first = train(tmp_path / "im", standin_run(imitation=True), ROUND)
    exported = load_policy(tmp_path / "im" / "policy")[0].state_dict()
    assert all(torch.equal(exported[k], v) for k, v in first.model.state_dict().items())
    # a critic warm-up as long as the run moves the critic's head alone: everything else is the export, bit for bit
    run = replace(standin_run(), init=str(tmp_path / "im" / "policy"),
                  algorithm=PPO(PPOConfig(rollout=2, epochs=2, minibatches=2, critic_warmup=10)))
    tuned = train(tmp_path / "ft", run, ROUND).model.state_dict()
    head = [k for k in tuned if k.startswith("critic_head.")]
    assert head and all(torch.equal(tuned[k], exported[k]) for k in tuned if k not in head)
    assert not all(torch.equal(tuned[k], exported[k]) for k in head)


def test_an_init_of_another_architecture_or_a_truncated_file_is_one_sentence(tmp_path):
    train(tmp_path / "im", standin_run(imitation=True), ROUND)
    with pytest.raises(SymnavError, match="'s-ans'"):
        train(tmp_path / "a", replace(standin_run("s-ans"), init=str(tmp_path / "im" / "policy")), ROUND)
    weights = tmp_path / "im" / "policy" / "model.safetensors"
    weights.write_bytes(weights.read_bytes()[:100])
    with pytest.raises(SymnavError):
        train(tmp_path / "b", replace(standin_run(), init=str(tmp_path / "im" / "policy")), ROUND)
    assert not (tmp_path / "a").exists() and not (tmp_path / "b").exists()


def test_augmentation_turns_state_and_goal_grid_together_as_the_equivariant_actor_does():
    """s-ans-fc's logits turn exactly with its input (a quarter turn of the state turns its 16 x 16 logit map):
    so the augmented soft label of a sample must be the network's own logits on the augmented state."""
    from symnav.policy.networks import build_global_policy, net_config
    from symnav.rl.imitation import augment

    model = build_global_policy("s-ans-fc", net_config("s-ans-fc", "tiny")).eval()
    states = binary_states(3).float()
    with torch.no_grad():
        logits = model(states)[0]
        labels = logits.argmax(dim=1)
        for g in (1, 2, 3):
            symmetry = np.full(3, g)
            turned, _, carried, carried_labels = augment(symmetry, states, None, logits, labels)
            torch.testing.assert_close(model(turned)[0], carried, atol=1e-5, rtol=1e-5)
            assert torch.equal(carried.argmax(dim=1), carried_labels)
    # a mirror and the identity: labels follow their soft labels, and g = 0 changes nothing
    symmetry = np.array([0, 4, 7])
    same, _, mirrored, mirrored_labels = augment(symmetry, states, None, logits, labels)
    assert torch.equal(same[0], states[0]) and torch.equal(mirrored[0], logits[0])
    assert torch.equal(mirrored.argmax(dim=1), mirrored_labels)
