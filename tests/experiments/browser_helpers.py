"""Checks of what a browser rendered."""

from __future__ import annotations

import imageio.v3 as iio
import numpy as np


def not_blank(png: bytes, min_colours: int, min_ink: float) -> tuple[int, float]:
    """Assert a screenshot has at least ``min_colours`` colours and a fraction ``min_ink`` of non-white pixels."""
    rgb = iio.imread(png)[..., :3].reshape(-1, 3)
    colours = len(np.unique(rgb, axis=0))
    ink = float(np.mean(np.any(rgb < 240, axis=1)))  # fraction of pixels that are not (near) white
    assert colours >= min_colours and ink >= min_ink, (colours, ink)
    return colours, ink
