import functools

import pytest
import torch

from symnav.errors import SymnavError
from symnav.experiments.symmetry import TRANSFORMS, symmetry_changes, symmetry_table, transform_maps
from symnav.policy.networks import POLICY_NAMES, build_global_policy, net_config

SIZE = 64  # the tiny preset's input: one goal cell is 4 pixels


@pytest.fixture(autouse=True, scope="module")
def one_thread():
    """The tiny networks run several times faster on one thread, the more so on a busy machine."""
    previous = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(previous)


def states(n: int = 4, seed: int = 0) -> torch.Tensor:
    """Smooth random maps in [0, 1] with no symmetry (coarse noise upsampled), plus fine noise."""
    generator = torch.Generator().manual_seed(seed)
    coarse = torch.rand(n, 8, 6, 6, generator=generator)
    smooth = torch.nn.functional.interpolate(coarse, size=(SIZE, SIZE), mode="bilinear", align_corners=False)
    return 0.8 * smooth + 0.2 * torch.rand(n, 8, SIZE, SIZE, generator=generator)


def frontiers(n: int = 4, seed: int = 0) -> torch.Tensor:
    generator = torch.Generator().manual_seed(seed)
    return (torch.rand(n, SIZE, SIZE, generator=generator) < 0.01).to(torch.uint8)


@functools.cache
def networks() -> dict:
    torch.manual_seed(1)
    return {name: build_global_policy(name, net_config(name, "tiny")) for name in POLICY_NAMES}


@functools.cache
def table(degrees: float, transforms: tuple[str, ...] = TRANSFORMS) -> dict:
    return symmetry_table(networks(), states(), frontiers(), transforms, degrees, float64=True)


def test_table_has_every_network_transform_and_figure():
    result = table(90.0)
    for name, row in result.items():
        print(f"{name:9s}", "  ".join(f"{t}: actor {v['actor_change']:.3g} critic {v['critic_change']:.3g}"
                                      for t, v in row.items()))
    assert list(result) == list(POLICY_NAMES)
    for row in result.values():
        assert list(row) == list(TRANSFORMS)
        for figures in row.values():
            assert list(figures) == ["actor_change", "critic_change"]
            assert all(isinstance(v, float) for v in figures.values())
            assert 0 <= figures["actor_change"] <= 1 and figures["critic_change"] >= 0


@pytest.mark.parametrize("name", ["s-ans", "g-ans", "s-ans-fc"])
def test_invariant_critics_do_not_change_under_quarter_turns(name):
    assert table(90.0)[name]["rot90"]["critic_change"] < 1e-9


@pytest.mark.parametrize("name", ["ans", "e-ans"])
def test_other_critics_change_under_quarter_turns(name):
    assert table(90.0)[name]["rot90"]["critic_change"] > 1e-6


def test_only_the_fully_convolutional_actor_is_equivariant_to_quarter_turns():
    assert table(90.0)["s-ans-fc"]["rot90"]["actor_change"] < 1e-9
    assert table(90.0)["s-ans"]["rot90"]["actor_change"] > 1e-3  # its fully connected actor leaves it to training


@pytest.mark.parametrize("name", POLICY_NAMES)
def test_rotation_by_90_degrees_gives_the_quarter_turn_figures(name):
    row = table(90.0)[name]
    for figure in ("actor_change", "critic_change"):
        assert row["rotate"][figure] == pytest.approx(row["rot90"][figure], abs=1e-6)


@pytest.mark.parametrize("name", POLICY_NAMES)
def test_rotation_by_0_degrees_changes_nothing(name):
    figures = table(0.0, ("rotate",))[name]["rotate"]
    assert figures["actor_change"] < 1e-9 and figures["critic_change"] < 1e-9


def test_shift_figures_follow_the_definition_across_batches():
    model, x = networks()["ans"], states(5, seed=3).double()
    result = symmetry_changes(model, x, transforms=("shift",), float64=True, batch_size=2)["shift"]
    net = build_global_policy("ans", net_config("ans", "tiny")).double()
    net.load_state_dict(model.state_dict())
    shifted = torch.zeros_like(x)
    shifted[..., 4:] = x[..., :-4]  # +x by one goal cell, zeros in
    with torch.no_grad():
        (logits, value), (shifted_logits, shifted_value) = net(x), net(shifted)
    goals = torch.softmax(logits, 1).reshape(5, 16, 16)
    expected_goals = torch.zeros_like(goals)
    expected_goals[..., 1:] = goals[..., :-1]
    expected_goals = expected_goals.flatten(1) / expected_goals.sum(dim=(1, 2))[:, None]
    tv = 0.5 * (torch.softmax(shifted_logits, 1) - expected_goals).abs().sum(1)
    assert result["actor_change"] == pytest.approx(tv.mean().item(), rel=1e-12)
    critic = (shifted_value - value).abs().mean() / value.abs().mean()
    assert result["critic_change"] == pytest.approx(critic.item(), rel=1e-12)


def test_fbe_rl_frontiers_move_with_the_state():
    # one frontier pixel per state: the masked actor puts all its mass on that goal cell, before and after
    frontier = torch.zeros(2, SIZE, SIZE, dtype=torch.uint8)
    frontier[0, 10, 21] = 1  # goal cell (2, 5)
    frontier[1, 50, 3] = 1  # goal cell (12, 0)
    result = symmetry_changes(networks()["fbe-rl"], states(2), frontier, ("rot90", "shift"))
    assert result["rot90"]["actor_change"] < 1e-12 and result["shift"]["actor_change"] < 1e-12
    with pytest.raises(SymnavError, match="frontier"):
        symmetry_changes(networks()["fbe-rl"], states(2))


def test_transform_maps_and_bad_input():
    x = torch.rand(1, 2, 32, 32)
    shifted = transform_maps(x, "shift")
    assert torch.equal(shifted[..., 2:], x[..., :-2]) and not shifted[..., :2].any()
    with pytest.raises(SymnavError, match="transform 'flip'"):
        transform_maps(x, "flip")
    with pytest.raises(SymnavError, match="frontiers"):
        symmetry_changes(networks()["ans"], states(2), frontiers(3))
