"""Mapping: depth frames and odometry -> 4 x M x M global map and pose estimate; the 8 x G x G policy state.

docs/design.md, "Mapping"; paper Sec. 3.1 (the ANS global map ``h_t``). The frontier mask lives in
:mod:`symnav.mapping.frontier`.
"""

from symnav.mapping.global_map import Mapper, MapperConfig
from symnav.mapping.pose import ScanMatchConfig
from symnav.mapping.state import policy_state, window_origin

__all__ = ["Mapper", "MapperConfig", "ScanMatchConfig", "policy_state", "window_origin"]
