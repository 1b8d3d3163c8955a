"""LoCoBot actuation and odometry noise: the Gaussian mixtures measured on the real robot (ANS, Chaplot et al.
2020, noise_models; docs/design.md, "Simulator"), shipped as ``symnav/data/locobot_noise.json``.

Each mixture draws ``(dx, dy, dtheta)`` in metres, metres and degrees, in the frame the JSON names:

- ``actuation`` (what the robot really does when commanded): x forward, y to the RIGHT, dtheta CLOCKWISE;
- ``sensor`` (the error odometry adds to the true motion): x forward, y to the LEFT, dtheta counter-clockwise.

:class:`MotionNoise` returns both in OUR body frame ``(fwd, left, dtheta_rad)`` (docs/architecture.md): the
actuation sample has y and theta negated, both have degrees turned into radians.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import numpy as np

from symnav.errors import SymnavError
from symnav.sim.actions import Action

#: The motion the mixtures were measured for (the JSON's "about"): forward 0.25 m, turns 10 degrees.
MEASURED_FORWARD_M = 0.25
MEASURED_TURN_DEG = 10.0

_JSON_ACTION_KEYS = {Action.FORWARD: "forward", Action.TURN_LEFT: "turn_left", Action.TURN_RIGHT: "turn_right"}


@dataclass(frozen=True, eq=False)
class GaussianMixture:
    """A 3-D Gaussian mixture: ``weights`` (K,), ``means`` (K, 3), ``covariances`` (K, 3, 3)."""

    weights: np.ndarray
    means: np.ndarray
    covariances: np.ndarray
    _cum_weights: np.ndarray = field(init=False, repr=False)
    _chol: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        weights = np.asarray(self.weights, dtype=np.float64)
        object.__setattr__(self, "weights", weights / weights.sum())
        object.__setattr__(self, "means", np.asarray(self.means, dtype=np.float64).reshape(-1, 3))
        object.__setattr__(self, "covariances", np.asarray(self.covariances, dtype=np.float64).reshape(-1, 3, 3))
        object.__setattr__(self, "_cum_weights", np.cumsum(self.weights))
        object.__setattr__(self, "_chol", np.linalg.cholesky(self.covariances))

    def mean(self) -> np.ndarray:
        """The mixture's mean, per coordinate."""
        return self.weights @ self.means

    def std(self) -> np.ndarray:
        """The mixture's standard deviation, per coordinate (law of total variance)."""
        second = self.weights @ (np.diagonal(self.covariances, axis1=1, axis2=2) + self.means**2)
        return np.sqrt(second - self.mean() ** 2)

    def sample(self, rng: np.random.Generator, n: int) -> np.ndarray:
        """``n`` samples (n, 3) in the mixture's own frame."""
        comp = np.minimum(np.searchsorted(self._cum_weights, rng.random(n), side="right"), len(self.weights) - 1)
        z = rng.standard_normal((n, 3))
        return self.means[comp] + np.einsum("nij,nj->ni", self._chol[comp], z)


def _to_body(raw: np.ndarray, lateral_sign: float) -> np.ndarray:
    """(dx, dy, dtheta_deg) -> (fwd, left, dtheta_rad); ``lateral_sign`` -1 for a y-right, clockwise frame."""
    out = np.array(raw, dtype=np.float64)
    out[..., 1] *= lateral_sign
    out[..., 2] *= lateral_sign * (math.pi / 180.0)
    return out


@dataclass(frozen=True)
class MotionNoise:
    """The actuation and sensor mixtures of each action, sampled in the body frame."""

    actuation: dict[Action, GaussianMixture]
    sensor: dict[Action, GaussianMixture]

    @staticmethod
    def load(path: str | Path | None = None) -> MotionNoise:
        """Read the noise models from ``path`` (default: the packaged ``locobot_noise.json``)."""
        try:
            if path is None:
                text = resources.files("symnav").joinpath("data", "locobot_noise.json").read_text()
            else:
                text = Path(path).read_text()
            data = json.loads(text)
            return MotionNoise(
                actuation={a: _mixture(data["actuation"][key]) for a, key in _JSON_ACTION_KEYS.items()},
                sensor={a: _mixture(data["sensor"][key]) for a, key in _JSON_ACTION_KEYS.items()},
            )
        except (OSError, ValueError, KeyError, TypeError, np.linalg.LinAlgError) as exc:
            raise SymnavError(
                f"noise model file '{path or 'locobot_noise.json'}' cannot be read ({type(exc).__name__}: {exc}); "
                "pass a JSON with 'actuation' and 'sensor' mixtures per action like symnav/data/locobot_noise.json."
            ) from None

    def sample_actuation(self, action: Action, rng: np.random.Generator, n: int = 1) -> np.ndarray:
        """``n`` real motions (n, 3) for commanded ``action``, body frame (fwd, left, dtheta_rad)."""
        return _to_body(self.actuation[action].sample(rng, n), -1.0)

    def sample_sensor(self, action: Action, rng: np.random.Generator, n: int = 1) -> np.ndarray:
        """``n`` odometry errors (n, 3) after ``action``, body frame (fwd, left, dtheta_rad)."""
        return _to_body(self.sensor[action].sample(rng, n), 1.0)


_MEASURED_COMMANDS = {
    Action.FORWARD: (MEASURED_FORWARD_M, 0.0, 0.0),
    Action.TURN_LEFT: (0.0, 0.0, math.radians(MEASURED_TURN_DEG)),
    Action.TURN_RIGHT: (0.0, 0.0, -math.radians(MEASURED_TURN_DEG)),
}


def measured_command(action: Action) -> tuple[float, float, float]:
    """The body-frame motion the mixtures of ``action`` were measured for (fwd, left, dtheta_rad)."""
    return _MEASURED_COMMANDS[action]


class NoiseStream:
    """Body-frame samples of ``noise`` drawn ``block`` at a time from ``rng``, handed out one by one.

    A single numpy draw costs tens of microseconds of call overhead, a block of hundreds about the same, and the
    simulator needs two samples a step; the stream is as deterministic per seed as single draws.
    """

    def __init__(self, noise: MotionNoise, rng: np.random.Generator, block: int = 512):
        self.noise = noise
        self.rng = rng
        self.block = block
        self._buffers: dict[tuple[bool, Action], list[list[float]]] = {}

    def actuation(self, action: Action) -> list[float]:
        """The next real motion (fwd, left, dtheta_rad) for commanded ``action``."""
        return self._next(True, action)

    def sensor(self, action: Action) -> list[float]:
        """The next odometry error (fwd, left, dtheta_rad) after ``action``."""
        return self._next(False, action)

    def _next(self, actuation: bool, action: Action) -> list[float]:
        buffer = self._buffers.get((actuation, action))
        if not buffer:
            draw = self.noise.sample_actuation if actuation else self.noise.sample_sensor
            buffer = draw(action, self.rng, self.block).tolist()[::-1]
            self._buffers[(actuation, action)] = buffer
        return buffer.pop()


def _mixture(obj: dict) -> GaussianMixture:
    return GaussianMixture(np.array(obj["weights"]), np.array(obj["means"]), np.array(obj["covariances"]))
