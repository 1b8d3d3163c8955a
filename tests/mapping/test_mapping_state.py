"""The 8 x G x G policy state: window placement, zero padding, agent marker, symmetric global pooling."""

import numpy as np
import pytest
import torch

from symnav.errors import SymnavError
from symnav.mapping import policy_state, window_origin

M, G = 961, 240


def random_maps(seed: int = 0, size: int = M) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return (rng.random((4, size, size)) < 0.02).astype(np.float32)


def test_window_origin_matches_the_contract():
    assert window_origin((480, 480), G) == (361, 361)
    assert window_origin((10, 900), G) == (10 - 119, 900 - 119)


def test_local_window_is_the_map_crop_around_the_agent():
    maps = random_maps()
    state = policy_state(maps, (480, 500), G)
    assert state.shape == (8, G, G) and state.dtype == np.float32
    i0, j0 = window_origin((480, 500), G)
    for channel in (0, 1, 3):
        np.testing.assert_array_equal(state[channel], maps[channel, i0 : i0 + G, j0 : j0 + G])
    marker = np.zeros((G, G), np.float32)
    marker[119:121, 119:121] = 1
    np.testing.assert_array_equal(state[2], marker)


def test_window_is_zero_outside_the_map():
    maps = np.ones((4, M, M), np.float32)
    state = policy_state(maps, (5, M - 3), G)
    i0, j0 = window_origin((5, M - 3), G)
    inside = np.zeros((G, G), bool)
    inside[-i0:, : M - j0] = True
    for channel in (0, 1, 3):
        np.testing.assert_array_equal(state[channel], inside.astype(np.float32))


def test_global_channels_equal_adaptive_max_pooling():
    maps = random_maps(1)
    state = policy_state(maps, (480, 480), G)
    expected = torch.nn.functional.adaptive_max_pool2d(torch.from_numpy(maps)[None], G)[0].numpy()
    np.testing.assert_array_equal(state[4:], expected)


@pytest.mark.parametrize("size", [M, 960, 487])
def test_global_pooling_commutes_with_90_degree_rotation(size):
    maps = random_maps(2, size)
    centre = (size // 2, size // 2)
    pooled = policy_state(maps, centre, G)[4:]
    rotated = policy_state(np.ascontiguousarray(np.rot90(maps, 1, axes=(1, 2))), centre, G)[4:]
    np.testing.assert_array_equal(rotated, np.rot90(pooled, 1, axes=(1, 2)))


def test_local_channels_rotate_about_the_window_centre():
    """The window centre is the corner between window pixels 119 and 120: on a 962-cell map with the agent at
    cell 480 it is the map centre, so rotating the map rotates the local channels (agent marker included)."""
    even = np.zeros((4, 962, 962), np.float32)
    even[:, :M, :M] = random_maps(3)
    state = policy_state(even, (480, 480), G)[:4]
    rotated = policy_state(np.ascontiguousarray(np.rot90(even, 1, axes=(1, 2))), (480, 480), G)[:4]
    np.testing.assert_array_equal(rotated, np.rot90(state, 1, axes=(1, 2)))


def test_bad_inputs_are_clear_errors():
    with pytest.raises(SymnavError, match="must be even"):
        policy_state(random_maps(size=300), (150, 150), 239)
    with pytest.raises(SymnavError, match=r"\(4, M, M\)"):
        policy_state(np.zeros((3, M, M), np.float32), (480, 480), G)
