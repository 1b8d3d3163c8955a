"""p4 group convolutions (Cohen & Welling 2016; the paper's Sec. 3.4 and Fig. 2).

``P4ConvZ2`` lifts a planar map to a p4 map by correlating it with the base filter in its four rotations;
``P4ConvP4`` correlates a p4 map with a filter that is rotated spatially and shifted cyclically along its
orientation axis. The filter bank is rebuilt from the base filter on every forward pass that records
gradients (so the gradient flows to the base filter); without gradients (acting, evaluation) it is built once
and reused until the base filter changes, which gives the same bits. One bias per field, shared by its four
orientations. Exact to round-off for 90-degree rotations about the map centre whenever the sizes obey
``symnav.nn.exact``; with circular padding exact for shifts by multiples of the stride.
"""

from __future__ import annotations

import math

import torch
import torch.nn.functional as F
from torch import nn

from symnav.errors import SymnavError
from symnav.nn.exact import check_padding_mode, exact_output_size
from symnav.nn.group import ORIENTATIONS


class _P4Conv(nn.Module):
    """What both p4 convolutions share: padding, stride, the exactness check, one bias per field. ``inputs`` are
    the input's planar channels (``P4ConvZ2``) or p4 fields (``P4ConvP4``); ``in_size``, when given, is checked
    for exactness at once."""

    def __init__(
        self,
        inputs: int,
        out_fields: int,
        kernel_size: int = 3,
        stride: int = 1,
        padding: int | None = None,
        padding_mode: str = "zeros",
        bias: bool = True,
        in_size: int | None = None,
    ):
        super().__init__()
        name = type(self).__name__
        weight_shape = self.base_shape(inputs, out_fields, kernel_size)
        if min(weight_shape) < 1 or stride < 1:
            raise SymnavError(f"{name}: channels, fields, kernel size and stride must be positive, got "
                              f"weight {weight_shape} and stride {stride}.")
        self.circular = check_padding_mode(padding_mode, name)
        self.kernel_size = kernel_size
        self.stride = stride
        self.padding = (kernel_size - 1) // 2 if padding is None else padding
        self.weight = nn.Parameter(torch.empty(weight_shape))
        self.bias = nn.Parameter(torch.empty(weight_shape[0])) if bias else None
        self._bank: tuple[torch.UntypedStorage, int, torch.Tensor] | None = None
        self.reset_parameters()
        if in_size is not None:
            self.out_size(in_size)

    def reset_parameters(self) -> None:
        """The initialisation of ``torch.nn.Conv2d``, with the fan-in of the base filter."""
        nn.init.kaiming_uniform_(self.weight, a=math.sqrt(5))
        if self.bias is not None:
            bound = 1.0 / math.sqrt(self.weight[0].numel())
            nn.init.uniform_(self.bias, -bound, bound)

    def out_size(self, size: int) -> int:
        """Output size for a ``size x size`` input; SymnavError if the layer cannot be exact there."""
        return exact_output_size(size, self.kernel_size, self.stride, self.padding, self.circular,
                                 type(self).__name__)

    @staticmethod
    def base_shape(inputs: int, out_fields: int, kernel_size: int) -> tuple[int, ...]:
        """The shape of the base filter."""
        raise NotImplementedError

    def filter_bank(self) -> torch.Tensor:
        """The ``(4 out_fields, in_channels, k, k)`` filters of the four output orientations."""
        raise NotImplementedError

    def _current_bank(self) -> torch.Tensor:
        """``filter_bank()``; outside autograd, reused while the base filter keeps its storage and version.

        The cache holds the storage it was built from, so a new base filter can never reuse its address.
        """
        if torch.is_grad_enabled() and self.weight.requires_grad:
            return self.filter_bank()
        storage, version = self.weight.untyped_storage(), self.weight._version
        if self._bank is None or self._bank[0].data_ptr() != storage.data_ptr() or self._bank[1] != version:
            self._bank = (storage, version, self.filter_bank())
        return self._bank[2]

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        h, w = x.shape[-2:]
        if h != w:
            raise SymnavError(f"{type(self).__name__} needs square maps for rotation, got {h} x {w}.")
        self.out_size(h)
        bias = None if self.bias is None else self.bias.repeat_interleave(ORIENTATIONS)
        padding = self.padding
        if self.circular:
            lo = (self.kernel_size - 1) // 2
            hi = self.kernel_size - 1 - lo
            x = F.pad(x, (lo, hi, lo, hi), mode="circular")
            padding = 0
        return F.conv2d(x, self._current_bank(), bias, self.stride, padding)

    def extra_repr(self) -> str:
        return (f"weight={tuple(self.weight.shape)}, stride={self.stride}, padding={self.padding}, "
                f"circular={self.circular}")


class P4ConvZ2(_P4Conv):
    """Lifting convolution: planar ``(B, inputs, H, W)`` -> p4 ``(B, 4 out_fields, H', W')``.

    Output orientation ``r`` is the correlation with the base filter rotated by ``r`` x 90 degrees.
    """

    @staticmethod
    def base_shape(inputs: int, out_fields: int, kernel_size: int) -> tuple[int, ...]:
        return out_fields, inputs, kernel_size, kernel_size

    def filter_bank(self) -> torch.Tensor:
        bank = torch.stack([torch.rot90(self.weight, r, dims=(-2, -1)) for r in range(ORIENTATIONS)], dim=1)
        return bank.reshape(-1, *self.weight.shape[1:])


class P4ConvP4(_P4Conv):
    """p4 to p4 convolution: ``(B, 4 inputs, H, W)`` (``inputs`` fields) -> ``(B, 4 out_fields, H', W')``.

    The filter of output orientation ``r`` is the base filter rotated by ``r`` x 90 degrees with its input
    orientation axis rolled by ``r``: ``W_r[o, i, s] = rot^r W[o, i, s - r]``.
    """

    @staticmethod
    def base_shape(inputs: int, out_fields: int, kernel_size: int) -> tuple[int, ...]:
        return out_fields, inputs, ORIENTATIONS, kernel_size, kernel_size

    def filter_bank(self) -> torch.Tensor:
        bank = torch.stack(
            [torch.rot90(torch.roll(self.weight, r, dims=2), r, dims=(-2, -1)) for r in range(ORIENTATIONS)],
            dim=1,
        )
        out_fields, in_fields, _, k, _ = self.weight.shape
        return bank.reshape(out_fields * ORIENTATIONS, in_fields * ORIENTATIONS, k, k)
