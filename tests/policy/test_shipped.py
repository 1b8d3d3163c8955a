"""The shipped weights (checkpoints/procedural-small/<policy>/): each loads as its network, stays within 10 MB, and
is what a learned policy without --checkpoint runs."""

import json

import pytest
import torch

from symnav.policy import LEARNED, make_policy, weights_sha256
from symnav.policy.checkpoint import load_policy
from symnav.policy.learned import SHIPPED

SHIPPED_NAMES = [name for name in LEARNED if (SHIPPED / name / "config.json").is_file()]


def test_the_main_job_policy_is_shipped():
    assert "s-ans-fc" in SHIPPED_NAMES


@pytest.mark.parametrize("name", SHIPPED_NAMES)
def test_a_shipped_policy_loads_and_fits(name):
    folder = SHIPPED / name
    assert sum(f.stat().st_size for f in folder.iterdir()) <= 10 * 2**20
    assert {f.name for f in folder.iterdir()} == {"model.safetensors", "config.json", "curve.csv", "curve.png"}
    model, _, meta = load_policy(folder, expected_name=name)
    assert meta["steps"] >= 500_000 and meta["wall_s"] > 0 and meta["run"]["seed"] == 0
    loaded = make_policy(name).model.state_dict()  # no --checkpoint: the shipped weights
    assert all(torch.equal(loaded[key], value) for key, value in model.state_dict().items())
    assert weights_sha256(name) == json.loads((folder / "config.json").read_text())["weights_sha256"]
