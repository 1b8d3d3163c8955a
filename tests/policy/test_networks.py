import dataclasses
import functools

import pytest
import torch

from symnav.errors import SymnavError
from symnav.nn import exact_output_size, rotate_p4, rotate_planar
from symnav.policy.networks import (
    POLICY_NAMES,
    NetConfig,
    build_global_policy,
    frontier_cells,
    goal_head_geometry,
    net_config,
    parameter_count,
)

G = 240


@pytest.fixture(autouse=True)
def float64():
    previous = torch.get_default_dtype()
    torch.set_default_dtype(torch.float64)
    yield
    torch.set_default_dtype(previous)


@functools.cache
def network(name: str, preset: str = "default", padding_mode: str = "zeros"):
    torch.manual_seed(1)
    cfg = dataclasses.replace(net_config(name, preset), padding_mode=padding_mode)
    return build_global_policy(name, cfg).double().eval()


def state(batch: int = 1, size: int = G, seed: int = 0) -> torch.Tensor:
    """Smooth random maps in [0, 1] with no symmetry (coarse noise upsampled), plus fine noise."""
    generator = torch.Generator().manual_seed(seed)
    coarse = torch.rand(batch, 8, 6, 6, generator=generator, dtype=torch.float64)
    smooth = torch.nn.functional.interpolate(coarse, size=(size, size), mode="bilinear", align_corners=False)
    return 0.8 * smooth + 0.2 * torch.rand(batch, 8, size, size, generator=generator, dtype=torch.float64)


def with_rotations(x: torch.Tensor) -> torch.Tensor:
    """``x`` (1, 8, G, G) and its rotations by 90, 180 and 270 degrees, as one batch."""
    return torch.cat([rotate_planar(x, k) for k in range(4)])


@functools.cache
def rotated_outputs(name: str) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """Logits, values and critic features of the default network ``name`` on one state and its rotations."""
    net, x = network(name), with_rotations(state())
    with torch.no_grad():
        return (*net(x), net.critic_features(x))


@pytest.mark.parametrize("preset", ["tiny", "default"])
@pytest.mark.parametrize("name", POLICY_NAMES)
def test_every_network_has_the_same_call(name, preset):
    net = build_global_policy(name, net_config(name, preset)).float()  # the trainer's precision
    size = net.cfg.input_size
    frontier = torch.zeros(2, size, size, dtype=torch.bool)
    frontier[:, 5, 7] = True
    x = state(2, size).float()
    with torch.no_grad():
        logits, value = net(x, frontier)
        features = net.critic_features(x)
    assert logits.shape == (2, 256) and value.shape == (2, 1)
    assert features.dim() == 2 and features.shape[0] == 2
    assert logits.dtype == value.dtype == torch.float32
    assert torch.isfinite(value).all()


@pytest.mark.parametrize("name", POLICY_NAMES)
def test_default_weights_fit_in_10_mb(name):
    params = parameter_count(build_global_policy(name))
    print(f"{name}: {params:,} parameters, {params * 4 / 1e6:.1f} MB")
    assert params * 4 < 10e6


def test_paper_preset_has_the_widths_of_the_papers_code():
    with torch.device("meta"):
        sans = build_global_policy("s-ans", net_config("s-ans", "paper"))
        ans = build_global_policy("ans", net_config("ans", "paper"))
    assert (sans.trunk.out_size, sans.trunk.out_channels) == (30, 128)
    first = sans.actor[1][0]
    assert (first.in_features, first.out_features) == (115_200, 512)
    assert [m.out_features for m in sans.critic_head if isinstance(m, torch.nn.Linear)] == [512, 256, 1]
    assert sans.critic_head[0].in_features == 32 * 30  # group-pooled fields x rings (the paper: 128 raw x 30)
    first = ans.actor[1][0]
    assert (first.in_features, first.out_features) == (28_800, 512)


@pytest.mark.parametrize("name", ["s-ans", "g-ans", "s-ans-fc"])
def test_invariant_critics_do_not_see_quarter_turns(name):
    _, value, _ = rotated_outputs(name)
    print(f"{name}: values {value.flatten().tolist()}")
    torch.testing.assert_close(value, value[:1].expand(4, 1), atol=1e-8, rtol=0)


def test_s_ans_trunk_is_equivariant():
    net = network("s-ans")
    x = state()
    with torch.no_grad():
        features = net.trunk(with_rotations(x))
    assert features.shape == (4, 32, 15, 15)
    for k in range(1, 4):
        torch.testing.assert_close(features[k:k + 1], rotate_p4(features[:1], k), atol=1e-10, rtol=0)


@pytest.mark.parametrize("name", ["ans", "e-ans"])
def test_non_invariant_critics_change_under_quarter_turns(name):
    _, value, features = rotated_outputs(name)
    change = (value[1:] - value[0]).abs().max().item()
    feature_change = ((features[1:] - features[0]).norm(dim=1) / features[0].norm()).min().item()
    print(f"{name}: values {value.flatten().tolist()}, largest change {change:.3g}, "
          f"critic features change by {feature_change:.0%} at least")
    assert change > 100 * 1e-8  # a hundred times the tolerance the invariant critics meet
    assert feature_change > 0.1


def test_s_ans_fc_logit_map_rotates_with_the_input():
    logits, _, _ = rotated_outputs("s-ans-fc")
    grid = logits.reshape(4, 16, 16)
    for k in range(1, 4):
        torch.testing.assert_close(grid[k], rotate_planar(grid[0], k), atol=1e-10, rtol=0)
    assert (grid[1] - grid[0]).abs().max() > 1e-4  # the map is not trivially constant


def test_s_ans_actor_logits_are_not_equivariant():
    logits, _, _ = rotated_outputs("s-ans")
    grid = logits.reshape(4, 16, 16)
    assert (grid[1] - rotate_planar(grid[0], 1)).abs().max() > 1e-4


def test_circular_padding_g_ans_is_shift_invariant_and_s_ans_is_not():
    x = state()
    stride = 16  # leading pooling x three blur poolings
    shifted = torch.cat([x, torch.roll(x, (stride, -2 * stride), dims=(-2, -1))])
    with torch.no_grad():
        g_ans, s_ans = network("g-ans", padding_mode="circular"), network("s-ans", padding_mode="circular")
        (_, g_value), g_features = g_ans(shifted), g_ans.critic_features(shifted)
        (_, s_value), s_features = s_ans(shifted), s_ans.critic_features(shifted)
    s_change = ((s_features[1] - s_features[0]).norm() / s_features[0].norm()).item()
    print(f"g-ans values {g_value.flatten().tolist()}, s-ans values {s_value.flatten().tolist()}, "
          f"s-ans SGPP features change by {s_change:.1%}")
    torch.testing.assert_close(g_value[1], g_value[0], atol=1e-8, rtol=0)
    torch.testing.assert_close(g_features[1], g_features[0], atol=1e-10, rtol=0)
    assert (s_value[1] - s_value[0]).abs().item() > 100 * 1e-8
    assert s_change > 0.01


def test_fbe_rl_masks_non_frontier_cells():
    fbe, ans = network("fbe-rl"), network("ans")
    ans.load_state_dict(fbe.state_dict())
    x = state(2)
    frontier = torch.zeros(2, G, G)
    frontier[0, 37, 200] = 1.0  # goal cell (2, 13)
    frontier[0, 239, 0] = 1.0  # goal cell (15, 0)
    with torch.no_grad():
        logits, value = fbe(x, frontier)
        plain_logits, plain_value = ans(x)
    allowed = torch.zeros(256, dtype=torch.bool)
    allowed[[2 * 16 + 13, 15 * 16]] = True
    assert torch.equal(logits[0, allowed], plain_logits[0, allowed])
    assert torch.isneginf(logits[0, ~allowed]).all()
    assert torch.equal(logits[1], plain_logits[1])  # no frontier: unmasked
    assert torch.equal(value, plain_value)
    probs = torch.softmax(logits[0], 0)
    assert probs[allowed].sum() == pytest.approx(1.0)
    with pytest.raises(SymnavError, match="frontier"):
        fbe(x)
    with pytest.raises(SymnavError, match=r"\(B, 240, 240\)"):
        fbe(x, frontier[:, :100])


def test_frontier_cells_is_a_max_over_each_15_by_15_cell():
    frontier = torch.zeros(1, G, G, dtype=torch.bool)
    frontier[0, 15 * 4 + 14, 15 * 9] = True
    cells = frontier_cells(frontier, G)
    assert cells.shape == (1, 256)
    assert cells.nonzero().tolist() == [[0, 16 * 4 + 9]]


@pytest.mark.parametrize(("size", "geometry"), [(15, (2, 1, 1)), (30, (2, 2, 1)), (16, (1, 1, 0)), (60, (4, 4, 2)),
                                                  (240, (15, 15, 0)), (12, (1, 1, 2))])
def test_goal_head_maps_the_trunk_grid_onto_16_cells_exactly(size, geometry):
    assert goal_head_geometry(size) == geometry
    kernel, stride, padding = geometry
    assert exact_output_size(size, kernel, stride, padding, False, "head") == 16


def test_config_round_trip_and_errors():
    cfg = net_config("s-ans")
    assert NetConfig.from_dict(cfg.to_dict()) == cfg
    assert NetConfig.from_dict({"widths": [4, 8], "pools": [True, False], "sgpp_radii": 3}).widths == (4, 8)
    with pytest.raises(SymnavError, match="config key 'net.depth' does not exist"):
        NetConfig.from_dict({"depth": 3})
    with pytest.raises(SymnavError, match="'net.widths' must be a list"):
        NetConfig.from_dict({"widths": "wide"})
    with pytest.raises(SymnavError, match="'net.actor_hidden' must be an integer"):
        NetConfig.from_dict({"actor_hidden": 1.5})
    with pytest.raises(SymnavError, match="multiple of 16"):
        NetConfig(input_size=250)
    with pytest.raises(SymnavError, match="pools has 1 entries"):
        NetConfig(widths=(4, 8), pools=(True,))
    with pytest.raises(SymnavError, match="padding_mode 'reflect'"):
        NetConfig(padding_mode="reflect")
    with pytest.raises(SymnavError, match="not exactly rotation-equivariant"):  # 240 -> 120 -> ... -> 15 -> odd
        build_global_policy("ans", NetConfig(widths=(4,) * 5, pools=(True,) * 5))


def test_bad_names_and_states():
    with pytest.raises(SymnavError, match="policy network 'sans' is unknown"):
        build_global_policy("sans")
    with pytest.raises(SymnavError, match="preset 'huge'"):
        net_config("ans", "huge")
    with pytest.raises(SymnavError, match=r"states of shape \(B, 8, 64, 64\)"):
        network("ans", "tiny")(state(1, 48))


@pytest.mark.parametrize("preset", ["tiny", "default"])
@pytest.mark.parametrize("name", POLICY_NAMES)
def test_a_state_pooled_beforehand_gives_the_same_outputs_bit_for_bit(name, preset):
    net = build_global_policy(name, net_config(name, preset)).float()
    size = net.cfg.input_size
    x = (state(3, size) > 0.5).float()
    frontier = torch.zeros(3, size, size, dtype=torch.bool)
    frontier[:, 5, 7] = True
    pooled = net.pool_states(x.to(torch.uint8))
    assert pooled.dtype == torch.uint8 and pooled.shape[-1] == size // net.cfg.leading_pool
    with torch.no_grad():
        full, once = net(x, frontier), net(pooled.float(), frontier)
    assert all(torch.equal(a, b) for a, b in zip(full, once, strict=True))


def test_bench_reports_every_network_and_the_p4_cost():
    from symnav.policy.bench import bench_nets, format_nets

    result = bench_nets(presets=("tiny",), names=("ans", "s-ans"), batch=1, repeats=1, threads=1, layer_size=16)
    rows = {row["policy"]: row for row in result["networks"]}
    assert rows["ans"]["parameters"] == parameter_count(build_global_policy("ans", net_config("ans", "tiny")))
    assert all(row["forward_backward_ms_per_state"] > 0 and row["decision_ms"] > 0 for row in rows.values())
    assert [row["layer"][:8] for row in result["p4_vs_plain"]] == ["P4ConvZ2", "P4ConvP4", "P4ConvP4"]
    assert all(row["ratio_forward_backward"] > 0 for row in result["p4_vs_plain"])
    assert "e2cnn" in result and result["threads"] == 1
    print(format_nets(result))
