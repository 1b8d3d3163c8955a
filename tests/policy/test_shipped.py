"""The shipped weights (checkpoints/<recipe>/<domain>/<policy>/seed<k>/): each loads as its network, stays within
10 MB, all of them together within 120 MB, and checkpoints/default.json says which one a policy without
--checkpoint runs."""

import json

import pytest
import torch

from symnav.policy import LEARNED, make_policy, weights_sha256
from symnav.policy.checkpoint import load_policy
from symnav.policy.learned import CLONE_CHECKPOINTS as CHECKPOINTS
from symnav.policy.learned import default_checkpoints, shipped_checkpoint
from symnav.rl.algorithm import ALGORITHMS

SHIPPED_NAMES = list(default_checkpoints())
FOLDERS = sorted(p.parent for p in CHECKPOINTS.glob("*/*/*/seed*/config.json"))


def test_the_main_job_policy_is_shipped_and_every_default_is_a_shipped_folder():
    assert "s-ans-fc" in SHIPPED_NAMES and set(SHIPPED_NAMES) <= set(LEARNED)
    assert {shipped_checkpoint(name) for name in SHIPPED_NAMES} <= set(FOLDERS)


def test_the_layout_is_recipe_domain_policy_seed_and_the_weights_stay_within_120_mb():
    for folder in FOLDERS:
        recipe, _, policy, seed = folder.relative_to(CHECKPOINTS).parts
        assert set(recipe.split("-")) <= set(ALGORITHMS) and policy in LEARNED and seed.startswith("seed")
    assert sum(f.stat().st_size for f in CHECKPOINTS.rglob("*") if f.is_file()) <= 120 * 2**20


@pytest.mark.parametrize("name", SHIPPED_NAMES)
def test_a_shipped_policy_loads_and_fits(name):
    folder = shipped_checkpoint(name)
    assert sum(f.stat().st_size for f in folder.iterdir()) <= 10 * 2**20
    assert {f.name for f in folder.iterdir()} == {"model.safetensors", "config.json", "curve.csv", "curve.png"}
    model, _, meta = load_policy(folder, expected_name=name)
    init = meta["run"].get("init") or {}  # imitation + PPO: the imitation stage's steps count too
    assert meta["steps"] + (init.get("steps") or 0) >= 500_000 and meta["wall_s"] > 0 and meta["run"]["seed"] == 0
    loaded = make_policy(name).model.state_dict()  # no --checkpoint: the shipped weights
    assert all(torch.equal(loaded[key], value) for key, value in model.state_dict().items())
    assert weights_sha256(name) == json.loads((folder / "config.json").read_text())["weights_sha256"]
