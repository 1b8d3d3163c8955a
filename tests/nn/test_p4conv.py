import pytest
import torch

from symnav.errors import SymnavError
from symnav.nn import GroupPool, P4ConvP4, P4ConvZ2, as_fields, rotate_p4, rotate_planar

TOL = 1e-10


@pytest.mark.parametrize("size", [7, 8, 13])
@pytest.mark.parametrize("k", [1, 2, 3])
def test_lifting_conv_output_rotates_planes_and_shifts_orientations(size, k):
    conv = P4ConvZ2(3, 5)
    x = torch.randn(2, 3, size, size)
    out = conv(x)
    assert out.shape == (2, 20, size, size)
    torch.testing.assert_close(conv(rotate_planar(x, k)), rotate_p4(out, k), atol=TOL, rtol=0)


@pytest.mark.parametrize(("size", "kernel", "stride", "padding"), [(8, 3, 1, 1), (9, 3, 2, 1), (12, 5, 1, 2),
                                                                   (11, 3, 2, 0), (10, 2, 1, 0)])
@pytest.mark.parametrize("k", [1, 2, 3])
def test_p4_conv_is_equivariant(size, kernel, stride, padding, k):
    conv = P4ConvP4(4, 3, kernel, stride, padding)
    x = torch.randn(2, 16, size, size)
    out = conv(x)
    assert out.shape[-1] == conv.out_size(size)
    torch.testing.assert_close(conv(rotate_p4(x, k)), rotate_p4(out, k), atol=TOL, rtol=0)


def test_lifting_filters_are_the_four_rotations_of_the_base_filter():
    conv = P4ConvZ2(3, 5)
    bank = conv.filter_bank().reshape(5, 4, 3, 3, 3)
    for r in range(4):
        assert torch.equal(bank[:, r], torch.rot90(conv.weight, r, dims=(-2, -1)))


def test_p4_filters_rotate_and_roll_the_orientation_axis():
    conv = P4ConvP4(2, 3)
    bank = conv.filter_bank().reshape(3, 4, 2, 4, 3, 3)
    for r in range(4):
        expected = torch.rot90(torch.roll(conv.weight, r, dims=2), r, dims=(-2, -1))
        assert torch.equal(bank[:, r], expected)


@pytest.mark.parametrize(("layer", "in_planes"), [(P4ConvZ2, 3), (P4ConvP4, 8)])
def test_the_filter_bank_is_reused_without_gradients_until_the_weights_change(layer, in_planes):
    conv = layer(in_planes // (4 if layer is P4ConvP4 else 1), 3)
    x = torch.randn(2, in_planes, 7, 7)
    with torch.no_grad():
        first = conv(x)
        assert torch.equal(conv(x), first)
    optimiser = torch.optim.Adam(conv.parameters(), lr=0.1)
    conv(x).square().sum().backward()
    assert conv.weight.grad.abs().sum() > 0, "with gradients the bank is rebuilt, inside autograd"
    optimiser.step()
    with torch.no_grad():
        stepped = conv(x)
    assert not torch.equal(stepped, first)
    fresh = layer(*conv.weight.shape[1::-1])
    fresh.load_state_dict(conv.state_dict())
    with torch.no_grad():
        assert torch.equal(fresh(x), stepped)
        conv.load_state_dict(layer(*conv.weight.shape[1::-1]).state_dict())
        loaded = conv(x)
        assert not torch.equal(loaded, stepped)
        conv.weight.data = torch.randn_like(conv.weight)
        assert not torch.equal(conv(x), loaded)


def test_one_bias_per_field():
    conv = P4ConvP4(2, 3)
    assert conv.bias.shape == (3,)
    out = conv(torch.zeros(1, 8, 5, 5))
    assert torch.equal(as_fields(out)[0, :, :, 2, 2], conv.bias[:, None].expand(3, 4))


def test_four_rotations_are_the_identity():
    x = torch.randn(2, 12, 6, 6)
    assert torch.equal(rotate_p4(rotate_p4(rotate_p4(rotate_p4(x, 1), 1), 1), 1), x)
    assert torch.equal(rotate_p4(rotate_p4(x, 1), 2), rotate_p4(x, 3))
    assert torch.equal(rotate_p4(x, 4), x)


@pytest.mark.parametrize("mode", ["max", "mean"])
@pytest.mark.parametrize("k", [1, 2, 3])
def test_group_pool_turns_p4_maps_into_planar_maps(mode, k):
    pool = GroupPool(mode)
    x = torch.randn(2, 12, 9, 9)
    torch.testing.assert_close(pool(rotate_p4(x, k)), rotate_planar(pool(x), k), atol=TOL, rtol=0)
    assert pool(x).shape == (2, 3, 9, 9)


def test_circular_conv_commutes_with_shifts():
    conv = P4ConvP4(2, 2, padding_mode="circular")
    x = torch.randn(1, 8, 10, 10)
    shifted = torch.roll(x, (3, -4), dims=(-2, -1))
    torch.testing.assert_close(conv(shifted), torch.roll(conv(x), (3, -4), dims=(-2, -1)), atol=TOL, rtol=0)


def test_a_stride_that_does_not_divide_fails_and_is_refused():
    # 8 + 2 - 3 = 7 is odd: the stride-2 windows are not symmetric about the centre.
    with pytest.raises(SymnavError, match="not a non-negative multiple of the stride"):
        P4ConvP4(2, 2, 3, stride=2, in_size=8)
    conv = P4ConvP4(2, 2, 3, stride=2)
    with pytest.raises(SymnavError, match="8 x 8"):
        conv(torch.randn(1, 8, 8, 8))
    # The same convolution done by hand really is not equivariant there.
    x = torch.randn(1, 8, 8, 8)
    raw = torch.nn.functional.conv2d(x, conv.filter_bank(), stride=2, padding=1)
    raw_rotated = torch.nn.functional.conv2d(rotate_p4(x, 1), conv.filter_bank(), stride=2, padding=1)
    assert (raw_rotated - rotate_p4(raw, 1)).abs().max() > 1e-2


def test_bad_arguments_are_refused():
    with pytest.raises(SymnavError, match="padding_mode 'reflect'"):
        P4ConvZ2(3, 4, padding_mode="reflect")
    with pytest.raises(SymnavError, match="positive"):
        P4ConvZ2(3, 0)
    with pytest.raises(SymnavError, match="square"):
        P4ConvZ2(3, 4)(torch.randn(1, 3, 6, 7))
    with pytest.raises(SymnavError, match="multiple of 4 channels"):
        GroupPool()(torch.randn(1, 6, 5, 5))
    with pytest.raises(SymnavError, match="mode 'sum'"):
        GroupPool("sum")
