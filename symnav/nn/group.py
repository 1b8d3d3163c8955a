"""The p4 group acting on feature maps, and pooling over its four orientations (Cohen & Welling 2016; Sec. 3.4).

A p4 map with ``C`` fields is stored as ``(B, 4 C, H, W)``: channel ``4 c + r`` is field ``c`` at orientation
``r`` (the layout of GrouPy and of the paper's code); ``as_fields`` makes the orientation axis explicit,
``(B, C, 4, H, W)``. Rotating the input by 90 degrees (``torch.rot90`` on the last two dims, ``k = 1``) rotates
every plane and moves orientation ``r`` to ``r + 1``.
"""

from __future__ import annotations

import torch
from torch import nn

from symnav.errors import SymnavError

ORIENTATIONS = 4


def as_fields(x: torch.Tensor) -> torch.Tensor:
    """View a ``(B, 4 C, H, W)`` p4 map as ``(B, C, 4, H, W)``."""
    b, channels, h, w = x.shape
    if channels % ORIENTATIONS:
        raise SymnavError(f"a p4 map needs a multiple of 4 channels, got {channels}; pass a p4 layer's output.")
    return x.reshape(b, channels // ORIENTATIONS, ORIENTATIONS, h, w)


def rotate_planar(x: torch.Tensor, k: int) -> torch.Tensor:
    """Rotate planar maps ``(..., H, W)`` by ``k`` x 90 degrees about their centre."""
    return torch.rot90(x, k, dims=(-2, -1))


def rotate_p4(x: torch.Tensor, k: int) -> torch.Tensor:
    """The action of rotation ``k`` x 90 degrees on a p4 map ``(B, 4 C, H, W)``: rotate planes, shift orientations."""
    fields = torch.roll(as_fields(x), shifts=k, dims=2)
    return rotate_planar(fields, k).reshape(x.shape)


class GroupPool(nn.Module):
    """Max or mean over the four orientations of each field: p4 map ``(B, 4C, H, W)`` -> planar ``(B, C, H, W)``.

    The result rotates as a planar map, so it must come before SGPP and before global average pooling.
    """

    def __init__(self, mode: str = "max"):
        super().__init__()
        if mode not in ("max", "mean"):
            raise SymnavError(f"GroupPool mode '{mode}' is unknown; use 'max' or 'mean'.")
        self.mode = mode

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        fields = as_fields(x)
        return fields.amax(dim=2) if self.mode == "max" else fields.mean(dim=2)

    def extra_repr(self) -> str:
        return f"mode={self.mode!r}"
