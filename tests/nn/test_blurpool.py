import pytest
import torch
import torch.nn.functional as F

from symnav.errors import SymnavError
from symnav.nn import BlurPool, P4ConvP4, P4ConvZ2, binomial_taps, rotate_p4, rotate_planar
from symnav.nn.blurpool import max_2x2

TOL = 1e-10


def test_binomial_taps():
    assert torch.equal(binomial_taps(3), torch.tensor([0.25, 0.5, 0.25]))
    assert torch.equal(binomial_taps(4), torch.tensor([1.0, 3.0, 3.0, 1.0]) / 8)
    assert binomial_taps(5).sum() == 1


@pytest.mark.parametrize("size", [8, 12, 30])
@pytest.mark.parametrize("k", [1, 2, 3])
def test_blur_pool_commutes_with_rotation_on_planar_and_p4_maps(size, k):
    pool = BlurPool()
    planar = torch.randn(2, 3, size, size)
    assert pool(planar).shape == (2, 3, size // 2, size // 2)
    torch.testing.assert_close(pool(rotate_planar(planar, k)), rotate_planar(pool(planar), k), atol=TOL, rtol=0)
    p4 = torch.randn(2, 8, size, size)
    torch.testing.assert_close(pool(rotate_p4(p4, k)), rotate_p4(pool(p4), k), atol=TOL, rtol=0)
    explicit = p4.reshape(2, 2, 4, size, size)
    assert torch.equal(pool(explicit), pool(p4).reshape(2, 2, 4, size // 2, size // 2))


@pytest.mark.parametrize(("filter_size", "max_first", "size"), [(5, True, 10), (4, False, 12), (1, False, 9)])
def test_other_exact_filters(filter_size, max_first, size):
    pool = BlurPool(2 if size % 2 == 0 else 1, filter_size, max_first)
    x = torch.randn(1, 2, size, size)
    torch.testing.assert_close(pool(rotate_planar(x, 1)), rotate_planar(pool(x), 1), atol=TOL, rtol=0)


def test_blur_is_the_binomial_filter():
    pool = BlurPool(stride=1, max_first=False)
    x = torch.zeros(1, 1, 8, 8)
    x[0, 0, 4, 4] = 16.0
    out = pool(x)[0, 0]
    assert torch.equal(out[3:6, 3:6], torch.tensor([[1.0, 2.0, 1.0], [2.0, 4.0, 2.0], [1.0, 2.0, 1.0]]))
    assert out.sum() == 16.0


def test_a_size_that_breaks_the_stride_fails_and_is_refused():
    # max 2x2 stride 1 then 3-tap blur stride 2 on an odd map: 9 - 1 + 2 - 3 = 7 is odd.
    with pytest.raises(SymnavError, match="a 9 x 9 input is 8 x 8 after the 2 x 2 max"):
        BlurPool(in_size=9)
    with pytest.raises(SymnavError, match="9 x 9"):
        BlurPool()(torch.randn(1, 1, 9, 9))
    # The paper's 4-tap blur after the stride-1 max is refused on even maps too.
    with pytest.raises(SymnavError):
        BlurPool(filter_size=4, in_size=240)

    def unchecked(x):
        blur = torch.outer(binomial_taps(3), binomial_taps(3))[None, None]
        return F.conv2d(F.max_pool2d(x, 2, stride=1), blur, stride=2, padding=1)

    x = torch.randn(1, 1, 9, 9)
    assert (unchecked(rotate_planar(x, 1)) - rotate_planar(unchecked(x), 1)).abs().max() > 1e-2


def circular_trunk():
    """Lifting conv, blur pool, p4 conv, blur pool: total stride 4."""
    return torch.nn.Sequential(
        P4ConvZ2(2, 3, padding_mode="circular"), torch.nn.ReLU(), BlurPool(padding_mode="circular"),
        P4ConvP4(3, 2, padding_mode="circular"), torch.nn.ReLU(), BlurPool(padding_mode="circular"),
    )


@pytest.mark.parametrize("shift", [(4, 0), (0, -8), (12, 4)])
def test_circular_trunk_shifts_exactly_by_multiples_of_the_total_stride(shift):
    trunk = circular_trunk()
    x = torch.randn(2, 2, 16, 16)
    out = trunk(x)
    assert out.shape == (2, 8, 4, 4)
    expected = torch.roll(out, (shift[0] // 4, shift[1] // 4), dims=(-2, -1))
    torch.testing.assert_close(trunk(torch.roll(x, shift, dims=(-2, -1))), expected, atol=TOL, rtol=0)


def test_circular_trunk_is_not_exact_for_other_shifts():
    trunk = circular_trunk()
    x = torch.randn(2, 2, 16, 16)
    out = trunk(x)
    shifted = trunk(torch.roll(x, (2, 0), dims=(-2, -1)))
    candidates = [torch.roll(out, (s, 0), dims=(-2, -1)) for s in range(4)]
    assert min((shifted - c).abs().max() for c in candidates) > 1e-3


def test_circular_padding_needs_a_size_divisible_by_the_stride():
    with pytest.raises(SymnavError, match="divisible by 2"):
        BlurPool(padding_mode="circular", in_size=15)


@pytest.mark.parametrize("dtype", [torch.float32, torch.float64])
@pytest.mark.parametrize("grad", [False, True])
def test_max_2x2_is_max_pool2d(grad, dtype):
    """Values and gradients bit for bit, ties (rounding and ReLU zeros make many) and NaN included, on a
    channels-last and on a 5-D p4 input."""
    x = torch.relu(torch.randn(2, 12, 9, 9, dtype=dtype)).round(decimals=1)
    x[0, 0, 3, 3] = float("nan")
    x = x.contiguous(memory_format=torch.channels_last)
    for shape in (x.shape, (2, 3, 4, 9, 9)):
        mine, ref = (x.detach().reshape(shape).clone().requires_grad_(grad) for _ in range(2))
        out = max_2x2(mine)
        expected = F.max_pool2d(ref.reshape(-1, *shape[-3:]), 2, stride=1).reshape(*shape[:-2], 8, 8)
        assert torch.equal(out.nan_to_num(-1.0), expected.nan_to_num(-1.0))
        if grad:
            assert out.stride() == expected.stride()  # the same memory format, so later layers add up alike
            upstream = torch.randn(out.shape, dtype=dtype)
            out.backward(upstream)
            expected.backward(upstream)
            assert torch.equal(mine.grad, ref.grad)
