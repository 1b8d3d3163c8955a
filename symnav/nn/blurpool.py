"""Anti-aliased downsampling by a binomial blur (Zhang 2019, "Making convolutional networks shift-invariant
again"), which the paper uses instead of max pooling (Sec. 3.4).

``BlurPool`` = optional max over 2 x 2 windows at stride 1, then a separable binomial filter at the stride. It
acts on every channel alike, so it serves planar maps ``(B, C, H, W)`` and p4 maps ``(B, 4C, H, W)`` (or
``(B, C, 4, H, W)``) unchanged. The binomial filter is exactly symmetric under 90-degree rotation, so with zero
padding the layer commutes with rotation whenever the sizes obey ``symnav.nn.exact`` (with a 3-tap filter:
even map sizes). With circular padding it commutes exactly with shifts by multiples of the stride (the
max wraps, so rotation is then exact only up to a one-cell shift). The paper's code uses a 4-tap filter on odd
maps, which is not exact; this layer refuses such sizes.
"""

from __future__ import annotations

from math import comb

import torch
import torch.nn.functional as F
from torch import nn

from symnav.errors import SymnavError
from symnav.nn.exact import check_padding_mode, exact_output_size


def binomial_taps(size: int) -> torch.Tensor:
    """The 1-D binomial filter ``C(size-1, i) / 2^(size-1)`` (exact in binary floating point)."""
    if size < 1:
        raise SymnavError(f"BlurPool filter_size must be at least 1, got {size}.")
    return torch.tensor([comb(size - 1, i) for i in range(size)], dtype=torch.get_default_dtype()) / 2 ** (size - 1)


def max_2x2(x: torch.Tensor) -> torch.Tensor:
    """The max over 2 x 2 windows at stride 1 (``F.max_pool2d(x, 2, stride=1)``, the same values).

    Outside autograd it is the max of four shifted views, several times faster than ``max_pool2d`` on CPU;
    with gradients ``max_pool2d``, whose backward is the faster one.
    """
    if torch.is_grad_enabled() and x.requires_grad:
        return F.max_pool2d(x, 2, stride=1)
    top = torch.maximum(x[..., :-1, :-1], x[..., :-1, 1:])
    return torch.maximum(top, torch.maximum(x[..., 1:, :-1], x[..., 1:, 1:]))


class BlurPool(nn.Module):
    """Max (2 x 2, stride 1; optional) then binomial blur with stride ``stride``, per channel."""

    def __init__(
        self,
        stride: int = 2,
        filter_size: int = 3,
        max_first: bool = True,
        padding_mode: str = "zeros",
        in_size: int | None = None,
    ):
        super().__init__()
        if stride < 1:
            raise SymnavError(f"BlurPool stride must be at least 1, got {stride}.")
        self.circular = check_padding_mode(padding_mode, "BlurPool")
        self.stride = stride
        self.filter_size = filter_size
        self.max_first = max_first
        self.register_buffer("taps", binomial_taps(filter_size), persistent=False)
        if in_size is not None:
            self.out_size(in_size)

    def out_size(self, size: int) -> int:
        """Output size for a ``size x size`` input; SymnavError if the layer cannot be exact there."""
        shrink = self.max_first and not self.circular  # the 2 x 2 max at stride 1 without padding
        pad = (self.filter_size - 1) // 2
        try:
            return exact_output_size(size - shrink, self.filter_size, self.stride, pad, self.circular, "BlurPool")
        except SymnavError:
            if not shrink:
                raise
            raise SymnavError(
                f"BlurPool: a {size} x {size} input is {size - 1} x {size - 1} after the 2 x 2 max, and "
                f"{size - 1} + 2 x {pad} - {self.filter_size} is not a multiple of the stride {self.stride}, so "
                f"it cannot be exactly rotation-equivariant; change the map size by one cell."
            ) from None

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        shape = x.shape
        h, w = shape[-2:]
        if h != w:
            raise SymnavError(f"BlurPool needs square maps for rotation, got {h} x {w}.")
        self.out_size(h)
        x = x.reshape(shape[0], -1, h, w)
        if self.max_first:
            if self.circular:
                x = F.pad(x, (0, 1, 0, 1), mode="circular")
            x = max_2x2(x)
        k = self.filter_size
        lo = (k - 1) // 2
        if self.circular:
            x = F.pad(x, (lo, k - 1 - lo, lo, k - 1 - lo), mode="circular")
            lo = 0
        channels = x.shape[1]
        kernel = torch.outer(self.taps, self.taps).expand(channels, 1, k, k)
        x = F.conv2d(x, kernel, stride=self.stride, padding=lo, groups=channels)
        return x.reshape(*shape[:-2], *x.shape[-2:])

    def extra_repr(self) -> str:
        return (f"stride={self.stride}, filter_size={self.filter_size}, max_first={self.max_first}, "
                f"circular={self.circular}")
