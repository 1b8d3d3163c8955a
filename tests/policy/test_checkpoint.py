import hashlib
import json

import pytest
import torch

from symnav.errors import SymnavError
from symnav.policy.checkpoint import load_policy, save_policy
from symnav.policy.networks import build_global_policy, net_config


def tiny(name="s-ans"):
    torch.manual_seed(0)
    return build_global_policy(name, net_config(name, "tiny"))


def edit_config(directory, change):
    path = directory / "config.json"
    config = json.loads(path.read_text())
    change(config)
    path.write_text(json.dumps(config))


def rehash(directory):
    edit_config(directory, lambda c: c.update(
        weights_sha256=hashlib.sha256((directory / "model.safetensors").read_bytes()).hexdigest()))


def test_round_trip(tmp_path):
    model = tiny()
    extra = {"env_steps": 12_000, "updates": [1, 2], "trainer": {"lr": 2.5e-4}}
    save_policy(tmp_path / "ckpt", model, model.cfg, extra)
    assert sorted(p.name for p in (tmp_path / "ckpt").iterdir()) == ["config.json", "model.safetensors"]
    loaded, cfg, meta = load_policy(tmp_path / "ckpt", expected_name="s-ans")
    assert cfg == model.cfg and meta == extra and loaded.name == "s-ans"
    for key, value in model.state_dict().items():
        assert torch.equal(loaded.state_dict()[key], value)
    x = torch.rand(2, 8, 64, 64)
    with torch.no_grad():
        assert all(torch.equal(a, b) for a, b in zip(loaded(x), model(x), strict=True))
    config = json.loads((tmp_path / "ckpt" / "config.json").read_text())
    assert config["config"]["widths"] == [4, 8, 2] and config["policy"] == "s-ans"


def test_saving_again_replaces_the_checkpoint(tmp_path):
    save_policy(tmp_path, tiny(), tiny().cfg, {"step": 1})
    other = tiny("g-ans")
    save_policy(tmp_path, other, other.cfg, {"step": 2})
    model, _, meta = load_policy(tmp_path)
    assert model.name == "g-ans" and meta == {"step": 2}


def test_another_policy_is_refused(tmp_path):
    save_policy(tmp_path, tiny("ans"), tiny("ans").cfg)
    with pytest.raises(SymnavError, match="holds a 'ans' policy, not 's-ans'"):
        load_policy(tmp_path, expected_name="s-ans")


def test_weights_of_another_architecture_are_refused(tmp_path):
    save_policy(tmp_path, tiny("ans"), tiny("ans").cfg)
    edit_config(tmp_path, lambda c: c.update(policy="s-ans"))
    with pytest.raises(SymnavError, match="do not fit a 's-ans' network"):
        load_policy(tmp_path)
    save_policy(tmp_path, tiny("ans"), tiny("ans").cfg)
    edit_config(tmp_path, lambda c: c["config"].update(widths=[8, 16, 16]))
    with pytest.raises(SymnavError, match="size mismatch"):
        load_policy(tmp_path)


def test_missing_truncated_and_corrupt_weights_are_refused(tmp_path):
    model = tiny()
    save_policy(tmp_path, model, model.cfg)
    weights = tmp_path / "model.safetensors"
    data = weights.read_bytes()
    weights.write_bytes(data[: len(data) // 2])
    with pytest.raises(SymnavError, match="do not match config.json"):
        load_policy(tmp_path)
    rehash(tmp_path)  # a truncated file whose hash was recorded: safetensors itself refuses it
    with pytest.raises(SymnavError, match="do not load"):
        load_policy(tmp_path)
    weights.write_bytes(b"\x10" + data[1:])
    rehash(tmp_path)
    with pytest.raises(SymnavError, match="do not load"):
        load_policy(tmp_path)
    weights.unlink()
    with pytest.raises(SymnavError, match="has no model.safetensors"):
        load_policy(tmp_path)


def test_bad_configs_are_refused(tmp_path):
    with pytest.raises(SymnavError, match="has no config.json"):
        load_policy(tmp_path)
    model = tiny()
    save_policy(tmp_path, model, model.cfg)
    (tmp_path / "config.json").write_text('{"format": "symnav-policy/1", "policy": ')
    with pytest.raises(SymnavError, match="does not parse"):
        load_policy(tmp_path)
    (tmp_path / "config.json").write_text("[1, 2]")
    with pytest.raises(SymnavError, match="is not a symnav-policy/1 file"):
        load_policy(tmp_path)
    save_policy(tmp_path, model, model.cfg)
    edit_config(tmp_path, lambda c: c["config"].update(depth=3))
    with pytest.raises(SymnavError, match="config key 'net.depth' does not exist"):
        load_policy(tmp_path)
    save_policy(tmp_path, model, model.cfg)
    edit_config(tmp_path, lambda c: c.update(policy="ppo"))
    with pytest.raises(SymnavError, match="unknown policy 'ppo'"):
        load_policy(tmp_path)
    save_policy(tmp_path, model, model.cfg)
    edit_config(tmp_path, lambda c: c.pop("weights_sha256"))
    with pytest.raises(SymnavError, match="lacks \\['weights_sha256'\\]"):
        load_policy(tmp_path)


def test_bad_saves_are_refused(tmp_path):
    model = tiny()
    with pytest.raises(SymnavError, match="not JSON-serialisable"):
        save_policy(tmp_path, model, model.cfg, {"tensor": torch.zeros(1)})
    with pytest.raises(SymnavError, match="pass model.cfg"):
        save_policy(tmp_path, model, net_config("s-ans"))
    assert not list(tmp_path.iterdir())
