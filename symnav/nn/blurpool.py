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

import math

import numpy as np
import torch
import torch.nn.functional as F
from numba import njit
from torch import nn
from torch.autograd.function import once_differentiable

from symnav.errors import SymnavError
from symnav.nn.exact import check_padding_mode, exact_output_size


def binomial_taps(size: int) -> torch.Tensor:
    """The 1-D binomial filter ``C(size-1, i) / 2^(size-1)`` (exact in binary floating point)."""
    if size < 1:
        raise SymnavError(f"BlurPool filter_size must be at least 1, got {size}.")
    taps = [math.comb(size - 1, i) for i in range(size)]
    return torch.tensor(taps, dtype=torch.get_default_dtype()) / 2 ** (size - 1)


def max_2x2(x: torch.Tensor) -> torch.Tensor:
    """The max over 2 x 2 windows at stride 1: ``F.max_pool2d(x, 2, stride=1)``, its values, memory format and,
    with gradients, its gradients, bit for bit.

    Without gradients it is the max of four shifted views (vectorised; the fastest at a decision's batch of
    one). With gradients on CPU one compiled pass (:func:`_max_2x2_kernel`) takes the window's first largest cell
    in ``max_pool2d``'s scan order (NaN counting as largest), and the backward adds each output's gradient into
    that cell in ``max_pool2d``'s order (:func:`_max_2x2_backward_kernel`), so even tied windows route as
    it does; ``max_pool2d``'s own CPU forward is the slow part of a p4 trunk's training step (docs/design.md,
    "Performance"). Other devices and dtypes use ``max_pool2d``.
    """
    if not (torch.is_grad_enabled() and x.requires_grad):
        top = torch.maximum(x[..., :-1, :-1], x[..., :-1, 1:])
        return torch.maximum(top, torch.maximum(x[..., 1:, :-1], x[..., 1:, 1:]))
    if x.device.type != "cpu" or x.dtype not in (torch.float32, torch.float64):
        return F.max_pool2d(x, 2, stride=1)
    return _Max2x2.apply(x)


def _channels_last(x: torch.Tensor) -> bool:
    return x.dim() == 4 and not x.is_contiguous() and x.is_contiguous(memory_format=torch.channels_last)


def _cells(x: torch.Tensor) -> np.ndarray:
    """A (planes, H, W, channels) NumPy view of ``x`` (..., H, W), contiguous in memory: (N, H, W, C) for a
    channels-last ``x``, else (all leading dimensions, H, W, 1)."""
    if _channels_last(x):
        return x.permute(0, 2, 3, 1).numpy()
    return x.reshape(-1, *x.shape[-2:], 1).numpy()


class _Max2x2(torch.autograd.Function):
    """:func:`max_2x2` where gradients flow: the compiled forward keeps each window's argmax for the backward."""

    @staticmethod
    def forward(ctx, x: torch.Tensor) -> torch.Tensor:
        x = x.detach()
        fmt = torch.channels_last if _channels_last(x) else torch.contiguous_format
        x = x.contiguous(memory_format=fmt)
        shape = (*x.shape[:-2], x.shape[-2] - 1, x.shape[-1] - 1)
        out = torch.empty(shape, dtype=x.dtype, memory_format=fmt)
        arg = torch.empty(shape, dtype=torch.uint8, memory_format=fmt)
        _max_2x2_kernel(_cells(x), _cells(out), _cells(arg))
        ctx.save_for_backward(arg)
        ctx.in_shape, ctx.fmt = x.shape, fmt
        return out

    @staticmethod
    @once_differentiable
    def backward(ctx, grad: torch.Tensor) -> torch.Tensor:
        (arg,) = ctx.saved_tensors
        grad = grad.contiguous(memory_format=ctx.fmt)
        out = torch.empty(ctx.in_shape, dtype=grad.dtype, memory_format=ctx.fmt)
        _max_2x2_backward_kernel(_cells(grad), _cells(arg), _cells(out))
        return out


@njit(cache=True, nogil=True)
def _max_2x2_kernel(x, out, arg):
    """``out[p, a, b, c]`` = the max of ``x[p, a:a+2, b:b+2, c]``; ``arg`` = which cell (0-3, row-major) held it
    first."""
    planes, h, w, channels = out.shape
    for p in range(planes):
        for a in range(h):
            for b in range(w):
                for c in range(channels):
                    best, k = x[p, a, b, c], 0
                    for cell in range(1, 4):
                        v = x[p, a + (cell >> 1), b + (cell & 1), c]
                        if v > best or math.isnan(v):
                            best, k = v, cell
                    out[p, a, b, c] = best
                    arg[p, a, b, c] = k


@njit(cache=True, nogil=True)
def _max_2x2_backward_kernel(grad, arg, out):
    """``out[p, i, j, c]`` = the sum of the gradients ``grad`` of the windows whose max cell (``arg``) it is, added
    in ``max_pool2d``'s order: the windows at (i-1, j-1), (i-1, j), (i, j-1), (i, j), from 0 in ``out``'s dtype."""
    planes, h, w, channels = grad.shape
    for p in range(planes):
        for i in range(h + 1):
            for j in range(w + 1):
                for c in range(channels):
                    total = out.dtype.type(0.0)
                    if i > 0 and j > 0 and arg[p, i - 1, j - 1, c] == 3:
                        total += grad[p, i - 1, j - 1, c]
                    if i > 0 and j < w and arg[p, i - 1, j, c] == 2:
                        total += grad[p, i - 1, j, c]
                    if i < h and j > 0 and arg[p, i, j - 1, c] == 1:
                        total += grad[p, i, j - 1, c]
                    if i < h and j < w and arg[p, i, j, c] == 0:
                        total += grad[p, i, j, c]
                    out[p, i, j, c] = total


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
