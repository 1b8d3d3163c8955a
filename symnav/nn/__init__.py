"""Layers that are exactly equivariant (or invariant) to 90-degree rotations: the building blocks of S-ANS.

Conventions (``symnav.nn.group``): a p4 map with ``C`` fields is ``(B, 4C, H, W)``, channel ``4 c + r``;
rotation is ``torch.rot90`` on the last two dims about the map centre.
"""

from symnav.nn.blurpool import BlurPool, binomial_taps
from symnav.nn.exact import exact_output_size
from symnav.nn.group import ORIENTATIONS, GroupPool, as_fields, rotate_p4, rotate_planar
from symnav.nn.p4conv import P4ConvP4, P4ConvZ2
from symnav.nn.polar import SemiGlobalPolarPool, polar_pool_matrix

__all__ = [
    "ORIENTATIONS",
    "BlurPool",
    "GroupPool",
    "P4ConvP4",
    "P4ConvZ2",
    "SemiGlobalPolarPool",
    "as_fields",
    "binomial_taps",
    "exact_output_size",
    "polar_pool_matrix",
    "rotate_p4",
    "rotate_planar",
]
