"""Planar rigid motions: poses ``(x, y, theta)`` and body-frame displacements ``(fwd, left, dtheta)``.

Conventions of docs/architecture.md ("Frames and units"): theta in radians from +x toward +y, a displacement
is expressed in the frame of the pose it starts from, angles are wrapped to [-pi, pi).
"""

from __future__ import annotations

import math

import numpy as np


def wrap_angle(theta: float) -> float:
    """``theta`` wrapped to [-pi, pi)."""
    return (theta + math.pi) % (2.0 * math.pi) - math.pi


def _floats(values) -> list[float]:
    """A pose or displacement as Python numbers (``tolist`` for an array, several times faster than ``float`` each)."""
    return values.tolist() if isinstance(values, np.ndarray) else [float(v) for v in values]


def compose(pose: np.ndarray, delta: np.ndarray) -> np.ndarray:
    """The pose reached by applying body-frame displacement ``delta`` = (fwd, left, dtheta) at ``pose``."""
    x, y, th = _floats(pose)
    fwd, left, dth = _floats(delta)
    c, s = math.cos(th), math.sin(th)
    return np.array([x + fwd * c - left * s, y + fwd * s + left * c, wrap_angle(th + dth)])


def relative(pose_a: np.ndarray, pose_b: np.ndarray) -> np.ndarray:
    """The body-frame displacement from ``pose_a`` to ``pose_b``: ``compose(pose_a, relative(a, b)) == b``."""
    xa, ya, tha = _floats(pose_a)
    xb, yb, thb = _floats(pose_b)
    dx, dy = xb - xa, yb - ya
    c, s = math.cos(tha), math.sin(tha)
    return np.array([dx * c + dy * s, -dx * s + dy * c, wrap_angle(thb - tha)])
