"""Semi-global polar pooling (SGPP, the paper's Sec. 3.5, Eqs. 3-4).

The input ``I(x, y)`` (``C x N x N``) is resampled bilinearly on a polar grid about the map centre and averaged
over the angle, giving ``Phi`` (``C x R``, one value per ring). Both steps are linear and fixed, so the layer is
one matrix ``(R, N N)`` built once and applied as a matrix product.

Exactness (docs/background.md, "Group convolution facts"): the angle samples of one quadrant are generated and the
other three quadrants are their exact 90-degree rotations, so the number of angles is a multiple of 4 and the
grid is closed under rotation; the four rotated stencils are summed in a sorted order so the matrix is
bit-for-bit rotation-symmetric. ``Phi`` is then invariant to 90-degree rotations of a *planar* map: pool a p4
map over its orientations first (``GroupPool``), the raw ``4C`` channels are permuted by a rotation.
"""

from __future__ import annotations

import math

import numpy as np
import torch
from torch import nn

from symnav.errors import SymnavError
from symnav.nn.group import ORIENTATIONS


def _check_size(size: int) -> None:
    if size < 2:
        raise SymnavError(f"SGPP needs a map of at least 2 x 2 cells, got {size}; pool less before it.")


def polar_pool_matrix(size: int, radii: np.ndarray, angles: np.ndarray) -> np.ndarray:
    """Bilinear polar resampling of a ``size x size`` map averaged over ``angles``: a ``(R, size * size)`` matrix.

    Sample ``(r, a)`` sits at row ``c + radii[r] sin(angles[a])``, column ``c + radii[r] cos(angles[a])`` with
    ``c = (size - 1) / 2`` (the map centre in cell indices); it must lie inside the cell-centre hull.
    """
    _check_size(size)
    centre = (size - 1) / 2
    rows = centre + radii[:, None] * np.sin(angles)[None, :]
    cols = centre + radii[:, None] * np.cos(angles)[None, :]
    if rows.min() < 0 or cols.min() < 0 or rows.max() > size - 1 or cols.max() > size - 1:
        raise SymnavError(f"SGPP radii up to {radii.max():.2f} leave the {size} x {size} map; use radii of at "
                          f"most {centre:.1f}.")
    weights = np.zeros((len(radii), size, size))
    ring = np.broadcast_to(np.arange(len(radii))[:, None], rows.shape)
    i0 = np.minimum(np.floor(rows).astype(int), size - 2)
    j0 = np.minimum(np.floor(cols).astype(int), size - 2)
    fi, fj = rows - i0, cols - j0
    for di, dj, wgt in ((0, 0, (1 - fi) * (1 - fj)), (0, 1, (1 - fi) * fj), (1, 0, fi * (1 - fj)), (1, 1, fi * fj)):
        np.add.at(weights, (ring, i0 + di, j0 + dj), wgt)
    return weights.reshape(len(radii), size * size) / len(angles)


class SemiGlobalPolarPool(nn.Module):
    """SGPP: planar ``(B, C, size, size)`` -> ``(B, C, n_radii)``, the mean over the angle of each ring.

    Rings at radii ``(r + 0.5) rho_max / n_radii`` with ``rho_max = (size - 1) / 2`` (the inscribed circle through
    the outer cell centres). Defaults: ``n_radii = size // 2`` (rings about one cell apart) and ``n_angles`` the
    outer ring's circumference in cells, rounded up to a multiple of 4.
    """

    def __init__(self, size: int, n_radii: int | None = None, n_angles: int | None = None):
        super().__init__()
        _check_size(size)
        rho_max = (size - 1) / 2
        n_radii = size // 2 if n_radii is None else n_radii
        n_angles = ORIENTATIONS * math.ceil(2 * math.pi * rho_max / ORIENTATIONS) if n_angles is None else n_angles
        if n_radii < 1:
            raise SymnavError(f"SGPP n_radii must be at least 1, got {n_radii}.")
        if n_angles < ORIENTATIONS or n_angles % ORIENTATIONS:
            raise SymnavError(f"SGPP n_angles = {n_angles} is not a positive multiple of 4, so the polar grid is "
                              f"not closed under 90-degree rotation; pass a multiple of 4.")
        self.size, self.n_radii, self.n_angles = size, n_radii, n_angles
        radii = (np.arange(n_radii) + 0.5) * rho_max / n_radii
        quadrant = (np.arange(n_angles // ORIENTATIONS) + 0.5) * (2 * math.pi / n_angles)
        stencil = polar_pool_matrix(size, radii, quadrant).reshape(n_radii, size, size) / ORIENTATIONS
        rotated = np.sort(np.stack([np.rot90(stencil, k, axes=(1, 2)) for k in range(ORIENTATIONS)]), axis=0)
        matrix = rotated[0] + rotated[1] + rotated[2] + rotated[3]
        self.register_buffer(
            "matrix", torch.from_numpy(matrix.reshape(n_radii, size * size)).to(torch.get_default_dtype()),
            persistent=False,
        )

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        if x.dim() != 4 or x.shape[-2:] != (self.size, self.size):
            raise SymnavError(f"SGPP was built for (B, C, {self.size}, {self.size}) maps, got {tuple(x.shape)}; "
                              f"build it with the size of its input.")
        return x.flatten(2) @ self.matrix.T

    def extra_repr(self) -> str:
        return f"size={self.size}, n_radii={self.n_radii}, n_angles={self.n_angles}"
