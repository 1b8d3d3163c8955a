"""Checkpoints: exact round trip of weights and Adam state, atomic replacement, the run folder's identity."""

import pytest
import torch
from rl_standins import G, tiny_net

from symnav.errors import SymnavError
from symnav.policy.checkpoint import load_policy
from symnav.rl import checkpoint as ck


def adam_step(model, opt, seed):
    g = torch.Generator().manual_seed(seed)
    logits, value = model((torch.rand(4, 8, G, G, generator=g) < 0.3).float())
    opt.zero_grad()
    (logits.square().mean() + value.mean()).backward()
    opt.step()


def trained(seed=0):
    torch.manual_seed(seed)
    model = tiny_net()
    opt = torch.optim.Adam(model.parameters(), lr=1e-2, eps=1e-5)
    for k in range(3):
        adam_step(model, opt, k)
    return model, opt


def checkpoint(model, opt, episode=3):
    state = ck.TrainingState(episode=episode, updates=6, steps=600, wall_s=1.5, curve=[[200, 1.0, 0.5]])
    return ck.Checkpoint(model.state_dict(), opt.state_dict(), state, [{"torch": 1, "numpy": 2, "envs": [3]}])


def test_a_loaded_checkpoint_continues_exactly_as_the_original(tmp_path):
    model, opt = trained()
    path = ck.save_checkpoint(tmp_path, model, checkpoint(model, opt))
    ckpt = ck.load_checkpoint(path, "ans")
    assert ckpt.state == checkpoint(model, opt).state and ckpt.seeds == [{"torch": 1, "numpy": 2, "envs": [3]}]
    copy = tiny_net()
    copy_opt = torch.optim.Adam(copy.parameters(), lr=0.5)
    copy.load_state_dict(ckpt.model)
    copy_opt.load_state_dict(ckpt.optimizer)
    assert copy_opt.param_groups[0]["lr"] == 1e-2
    for m, o in ((model, opt), (copy, copy_opt)):
        adam_step(m, o, 99)
    for a, b in zip(model.parameters(), copy.parameters(), strict=True):
        assert torch.equal(a, b)
    assert load_policy(path, expected_name="ans")[2] == {"steps": 600}


def test_a_new_checkpoint_replaces_the_old_one_and_leftovers_of_a_killed_save_are_ignored(tmp_path):
    model, opt = trained()
    ck.save_checkpoint(tmp_path, model, checkpoint(model, opt, episode=1))
    leftover = tmp_path / "checkpoints" / ".tmp-killed"
    leftover.mkdir()
    (leftover / "model.safetensors").write_bytes(b"half")
    assert ck.latest_checkpoint(tmp_path).name == "episode-000001"
    ck.save_checkpoint(tmp_path, model, checkpoint(model, opt, episode=2))
    assert [p.name for p in (tmp_path / "checkpoints").iterdir()] == ["episode-000002"]
    assert ck.latest_checkpoint(tmp_path / "elsewhere") is None


def test_a_damaged_checkpoint_is_one_sentence(tmp_path):
    model, opt = trained()
    path = ck.save_checkpoint(tmp_path, model, checkpoint(model, opt))
    (path / "optimizer.safetensors").write_bytes(b"\x00" * 9)
    with pytest.raises(SymnavError, match="cannot be read .*; delete that folder"):
        ck.load_checkpoint(path, "ans")
    with pytest.raises(SymnavError, match="holds a 'ans' policy, not 's-ans'"):
        ck.load_checkpoint(path, "s-ans")


def test_the_run_folder_accepts_its_own_run_only(tmp_path):
    identity = {"policy": "tiny", "ppo": {"lr": 2.5e-4, "betas": (0.9, 0.99)}, "envs": 2}
    ck.check_run_folder(tmp_path / "out", identity)
    ck.check_run_folder(tmp_path / "out", identity)  # the same run: resume
    other = {**identity, "ppo": {"lr": 2.5e-4, "betas": (0.9, 0.9)}}
    with pytest.raises(SymnavError, match=r"'.*out' holds a different run \(ppo.betas: \[0.9, 0.99\] there"):
        ck.check_run_folder(tmp_path / "out", other)
    with pytest.raises(SymnavError, match=r"\(policy: 'tiny' there, 'ans' here\)"):
        ck.check_run_folder(tmp_path / "out", {**identity, "policy": "ans"})
