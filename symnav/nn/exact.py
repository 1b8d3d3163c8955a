"""The exactness rule for window operations on square maps (docs/background.md, "Group convolution facts").

A window operation (kernel ``k``, symmetric zero padding ``p``, stride ``s``) on an ``N x N`` map commutes
exactly with a 90-degree rotation about the map centre only when ``N + 2p - k`` is a non-negative multiple of
``s``: then the first and the last window sit symmetrically about the centre. With circular padding the map is a
torus and the operation commutes exactly with shifts by multiples of ``s`` when ``s`` divides ``N``.
"""

from __future__ import annotations

from symnav.errors import SymnavError

PADDING_MODES = ("zeros", "circular")


def check_padding_mode(padding_mode: str, layer: str) -> bool:
    """Validate ``padding_mode``; return True for circular padding."""
    if padding_mode not in PADDING_MODES:
        raise SymnavError(f"{layer}: padding_mode '{padding_mode}' is unknown; use one of {PADDING_MODES}.")
    return padding_mode == "circular"


def exact_output_size(size: int, kernel: int, stride: int, padding: int, circular: bool, layer: str) -> int:
    """Output size of a window operation on a ``size x size`` map, or SymnavError if it cannot be exact.

    ``circular``: ``padding`` is ignored; the map wraps and the output has ``size / stride`` cells.
    """
    if circular:
        if size % stride:
            raise SymnavError(
                f"{layer}: a {size} x {size} map with circular padding is not shift-equivariant at stride {stride}; "
                f"use a map size divisible by {stride}."
            )
        return size // stride
    span = size + 2 * padding - kernel
    if span < 0 or span % stride:
        raise SymnavError(
            f"{layer}: a {size} x {size} map with kernel {kernel}, padding {padding} and stride {stride} is not "
            f"exactly rotation-equivariant (size + 2 padding - kernel = {span} is not a non-negative multiple of "
            f"the stride); change the map size by one cell or the padding."
        )
    return span // stride + 1
