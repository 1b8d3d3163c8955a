import json
import math
from importlib import resources

import numpy as np
import pytest

from symnav.errors import SymnavError
from symnav.sim.actions import Action
from symnav.sim.noise import MotionNoise, NoiseStream

N = 10_000
KEYS = {Action.FORWARD: "forward", Action.TURN_LEFT: "turn_left", Action.TURN_RIGHT: "turn_right"}
CASES = [(source, action) for source in ("actuation", "sensor") for action in Action]


def json_moments(source: str, action: Action):
    """Per-coordinate mean, std and 4th central moment of the JSON's mixture, from its parameters."""
    obj = json.loads(resources.files("symnav").joinpath("data", "locobot_noise.json").read_text())
    mix = obj[source][KEYS[action]]
    w = np.array(mix["weights"])
    m = np.array(mix["means"])
    var = np.array([np.diag(c) for c in mix["covariances"]])
    mean = w @ m
    d = m - mean
    second = w @ (var + d**2)
    fourth = w @ (d**4 + 6 * d**2 * var + 3 * var**2)
    return mean, np.sqrt(second), fourth


def assert_moments(samples: np.ndarray, mean, std, fourth):
    """Sample mean and std within 5 standard errors of the model's."""
    n = len(samples)
    se_mean = std / math.sqrt(n)
    se_std = np.sqrt((fourth - std**4) / n) / (2 * std)
    assert np.all(np.abs(samples.mean(0) - mean) < 5 * se_mean), (samples.mean(0), mean, se_mean)
    assert np.all(np.abs(samples.std(0) - std) < 5 * se_std), (samples.std(0), std, se_std)


@pytest.mark.parametrize(("source", "action"), CASES)
def test_mixture_samples_match_the_json_in_its_own_frame(source, action):
    noise = MotionNoise.load()
    mixture = getattr(noise, source)[action]
    mean, std, fourth = json_moments(source, action)
    np.testing.assert_allclose(mixture.mean(), mean, rtol=1e-12)
    np.testing.assert_allclose(mixture.std(), std, rtol=1e-12)
    assert_moments(mixture.sample(np.random.default_rng(1), N), mean, std, fourth)


@pytest.mark.parametrize(("source", "action"), CASES)
def test_body_frame_samples_are_the_converted_mixture(source, action):
    stream = NoiseStream(MotionNoise.load(), np.random.default_rng(2))
    draw = stream.actuation if source == "actuation" else stream.sensor
    samples = np.array([draw(action) for _ in range(N)])
    mean, std, fourth = json_moments(source, action)
    sign = -1.0 if source == "actuation" else 1.0  # actuation: y right, clockwise -> our y left, ccw
    scale = np.array([1.0, sign, sign * math.pi / 180])
    assert_moments(samples, mean * scale, std * np.abs(scale), fourth * scale**4)


def test_conversion_signs_on_the_robot_motions():
    stream = NoiseStream(MotionNoise.load(), np.random.default_rng(3))
    left = np.mean([stream.actuation(Action.TURN_LEFT) for _ in range(2000)], axis=0)
    right = np.mean([stream.actuation(Action.TURN_RIGHT) for _ in range(2000)], axis=0)
    forward = np.mean([stream.actuation(Action.FORWARD) for _ in range(2000)], axis=0)
    assert math.radians(11.0) < left[2] < math.radians(11.5) and left[1] > 0.015  # ccw, drifting left
    assert math.radians(-11.3) < right[2] < math.radians(-10.9) and right[1] < -0.015  # cw, drifting right
    assert 0.244 < forward[0] < 0.247 and forward[1] < 0  # drifts about 2 mm to the right


def test_stream_is_deterministic_per_seed():
    a = NoiseStream(MotionNoise.load(), np.random.default_rng(5), block=7)
    b = NoiseStream(MotionNoise.load(), np.random.default_rng(5), block=7)
    seq = [Action.FORWARD, Action.TURN_LEFT] * 10
    assert [a.actuation(x) for x in seq] == [b.actuation(x) for x in seq]


def test_bad_noise_file_is_a_symnav_error(tmp_path):
    bad = tmp_path / "noise.json"
    bad.write_text('{"actuation": {}}')
    with pytest.raises(SymnavError, match="noise.json"):
        MotionNoise.load(bad)
    with pytest.raises(SymnavError, match="missing.json"):
        MotionNoise.load(tmp_path / "missing.json")
