"""Frontier cells and frontier curves on hand-made maps (symnav.mapping.frontier)."""

import numpy as np
import pytest

from symnav.errors import SymnavError
from symnav.mapping.frontier import frontier_components, frontier_mask


def test_frontier_is_the_explored_free_rim_next_to_unexplored_cells():
    explored = np.zeros((8, 10), bool)
    explored[2:6, 3:8] = True
    obstacle = np.zeros_like(explored)
    obstacle[2, 3:8] = True  # a wall along the top row of the explored block
    expected = np.zeros_like(explored)
    expected[3:6, 3] = expected[3:6, 7] = True  # left and right rims (the top rim is wall)
    expected[5, 3:8] = True  # bottom rim
    np.testing.assert_array_equal(frontier_mask(obstacle, explored), expected)


def test_float_channels_give_the_same_mask_as_bool_grids():
    rng = np.random.default_rng(0)
    explored = rng.random((30, 30)) < 0.6
    obstacle = rng.random((30, 30)) < 0.2
    np.testing.assert_array_equal(
        frontier_mask(obstacle.astype(np.float32), explored.astype(np.float32)), frontier_mask(obstacle, explored)
    )


def test_the_grid_border_is_not_a_frontier():
    explored = np.ones((5, 6), bool)
    assert not frontier_mask(np.zeros_like(explored), explored).any()
    explored[0, 0] = False
    assert set(map(tuple, np.argwhere(frontier_mask(np.zeros_like(explored), explored)))) == {(0, 1), (1, 0)}


def test_diagonal_unexplored_cells_do_not_make_a_frontier():
    explored = np.ones((5, 5), bool)
    explored[0, 0] = False
    mask = frontier_mask(np.zeros_like(explored), explored)
    assert not mask[1, 1] and mask[0, 1] and mask[1, 0]


def test_small_unexplored_pockets_can_count_as_explored():
    explored = np.zeros((20, 20), bool)
    explored[2:18, 2:18] = True
    explored[9, 9] = False  # a one-cell hole
    free = np.zeros_like(explored)
    assert frontier_mask(free, explored)[[8, 10, 9, 9], [9, 9, 8, 10]].all()
    whole = explored.copy()
    whole[9, 9] = True
    np.testing.assert_array_equal(frontier_mask(free, explored, min_unknown_cells=2), frontier_mask(free, whole))


def test_empty_and_mismatched_inputs():
    assert not frontier_mask(np.zeros((4, 4)), np.zeros((4, 4))).any()
    with pytest.raises(SymnavError, match="same shape"):
        frontier_mask(np.zeros((4, 4)), np.zeros((4, 5)))


def test_components_are_8_connected_curves_with_sizes():
    mask = np.zeros((12, 12), bool)
    mask[1, 1:6] = True  # 5 cells
    mask[4, 4], mask[5, 5], mask[6, 6] = True, True, True  # a diagonal curve: one component of 3
    mask[9, 2:11] = True  # 9 cells
    mask[11, 0] = True  # 1 cell
    curves = frontier_components(mask)
    assert curves.count == 4
    assert sorted(curves.sizes.tolist()) == [1, 3, 5, 9]
    longest = curves.largest(3)
    assert [int(curves.sizes[k - 1]) for k in longest] == [9, 5, 3]
    assert curves.cells(int(longest[0])).tolist() == [[9, j] for j in range(2, 11)]
    labels = curves.labels
    assert labels.shape == mask.shape and np.array_equal(labels > 0, mask)
    assert set(labels[9, 2:11].tolist()) == {int(longest[0])} and labels[11, 0] not in labels[1, 1:6]
    assert frontier_components(np.zeros((3, 3), bool)).count == 0


def _reference_mask(obstacle, explored):
    """The definition on the whole grid with NumPy: explored, free, an unexplored 4-neighbour inside the grid."""
    unknown = ~(np.asarray(explored) > 0.5)
    near = np.zeros_like(unknown)
    near[1:] |= unknown[:-1]
    near[:-1] |= unknown[1:]
    near[:, 1:] |= unknown[:, :-1]
    near[:, :-1] |= unknown[:, 1:]
    return near & ~unknown & ~(np.asarray(obstacle) > 0.5)


@pytest.mark.parametrize("seed", range(8))
def test_the_numba_mask_and_curves_match_numpy_and_scipy_on_random_maps(seed):
    from scipy import ndimage

    rng = np.random.default_rng(seed)
    shape = tuple(int(v) for v in rng.integers(1, 70, size=2))
    explored = np.zeros((shape[0] + 4, shape[1] + 6), np.float32)
    i, j, h, w = rng.integers(0, 20, size=4)
    explored[i : i + h + 1, j : j + w + 1] = 1.0
    explored[rng.random(explored.shape) < 0.1] = 0.0
    obstacle = (rng.random(explored.shape) < 0.2).astype(np.float32)
    views = (obstacle[2:-2, 1:-5:2], explored[2:-2, 1:-5:2])  # strided, as the frontier policy's windows
    for ob, ex in ((obstacle, explored), views, (obstacle > 0, explored > 0)):
        mask = frontier_mask(ob, ex)
        np.testing.assert_array_equal(mask, _reference_mask(ob, ex))
        curves = frontier_components(mask)
        expected, count = ndimage.label(mask, ndimage.generate_binary_structure(2, 2))
        np.testing.assert_array_equal(curves.labels, expected)  # numbered in raster order, as scipy numbers them
        np.testing.assert_array_equal(curves.sizes, np.bincount(expected.ravel(), minlength=count + 1)[1:])
