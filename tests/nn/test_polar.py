import math

import numpy as np
import pytest
import torch

from symnav.errors import SymnavError
from symnav.nn import GroupPool, P4ConvZ2, SemiGlobalPolarPool, polar_pool_matrix, rotate_planar

TOL = 1e-10


@pytest.mark.parametrize("size", [5, 8, 15, 30])
@pytest.mark.parametrize("k", [1, 2, 3])
def test_sgpp_is_invariant_to_quarter_turns(size, k):
    sgpp = SemiGlobalPolarPool(size)
    x = torch.randn(2, 3, size, size)
    out = sgpp(x)
    assert out.shape == (2, 3, size // 2)
    torch.testing.assert_close(sgpp(rotate_planar(x, k)), out, atol=TOL, rtol=0)


def test_sgpp_matrix_is_bitwise_rotation_symmetric():
    sgpp = SemiGlobalPolarPool(15, n_radii=5, n_angles=20)
    rings = sgpp.matrix.reshape(5, 15, 15)
    for k in range(1, 4):
        assert torch.equal(torch.rot90(rings, k, dims=(-2, -1)), rings)


def test_sgpp_defaults():
    sgpp = SemiGlobalPolarPool(15)
    assert (sgpp.n_radii, sgpp.n_angles) == (7, 44)  # 2 pi 7 = 44.0 cells round the outer ring


def test_sgpp_averages_each_ring():
    size = 15
    sgpp = SemiGlobalPolarPool(size, n_radii=7, n_angles=64)
    torch.testing.assert_close(sgpp(torch.full((1, 1, size, size), 2.5)), torch.full((1, 1, 7), 2.5), atol=TOL, rtol=0)
    centre = (size - 1) / 2
    i, j = torch.meshgrid(torch.arange(size), torch.arange(size), indexing="ij")
    radius = torch.hypot(i - centre, j - centre)
    rings = (torch.arange(7) + 0.5) * centre / 7
    # Bilinear interpolation of the radius overestimates it by at most about 0.1 cell.
    assert (sgpp(radius[None, None])[0, 0] - rings).abs().max() < 0.12
    odd = (j - centre)[None, None].double()  # x is odd under a half turn: its ring means vanish
    torch.testing.assert_close(sgpp(odd), torch.zeros(1, 1, 7), atol=TOL, rtol=0)


def test_sgpp_is_not_translation_invariant():
    sgpp = SemiGlobalPolarPool(16)
    x = torch.randn(1, 2, 16, 16)
    assert (sgpp(torch.roll(x, (4, 0), dims=(-2, -1))) - sgpp(x)).abs().max() > 1e-2


def test_an_angle_count_not_a_multiple_of_4_fails_and_is_refused():
    with pytest.raises(SymnavError, match="not a positive multiple of 4"):
        SemiGlobalPolarPool(15, n_angles=6)
    size = 15
    radii = (np.arange(7) + 0.5)
    uniform = polar_pool_matrix(size, radii, np.arange(6) * 2 * math.pi / 6)
    x = np.random.default_rng(0).standard_normal((size, size))
    change = np.abs(uniform @ np.rot90(x).ravel() - uniform @ x.ravel()).max()
    assert change > 1e-2


def test_sgpp_on_the_raw_4c_channels_is_not_invariant():
    lift = P4ConvZ2(2, 3)
    sgpp = SemiGlobalPolarPool(12)
    x = torch.randn(1, 2, 12, 12)
    raw = sgpp(lift(x)), sgpp(lift(rotate_planar(x, 1)))
    assert (raw[0] - raw[1]).abs().max() > 1e-2
    pooled = sgpp(GroupPool()(lift(x))), sgpp(GroupPool()(lift(rotate_planar(x, 1))))
    torch.testing.assert_close(pooled[0], pooled[1], atol=TOL, rtol=0)


def test_bad_sgpp_inputs():
    with pytest.raises(SymnavError, match="at least 2 x 2"):
        SemiGlobalPolarPool(1)
    with pytest.raises(SymnavError, match="n_radii"):
        SemiGlobalPolarPool(8, n_radii=0)
    with pytest.raises(SymnavError, match=r"\(B, C, 8, 8\)"):
        SemiGlobalPolarPool(8)(torch.randn(1, 2, 9, 9))
    with pytest.raises(SymnavError, match="leave the"):
        polar_pool_matrix(8, np.array([5.0]), np.array([0.0]))
