import json
import math

import numpy as np
import pytest
import torch
from safetensors.torch import save_file

from symnav.errors import SymnavError
from symnav.eval.invariance import critic_rotation_analysis, load_states, rotate_states, run_invariance
from symnav.policy.checkpoint import save_policy
from symnav.policy.networks import build_global_policy, net_config


def smooth_states(n: int, size: int, seed: int = 0) -> torch.Tensor:
    generator = torch.Generator().manual_seed(seed)
    coarse = torch.rand(n, 8, 5, 5, generator=generator)
    return torch.nn.functional.interpolate(coarse, size=(size, size), mode="bilinear", align_corners=False)


def test_quarter_turns_of_the_resampling_are_rot90():
    states = torch.rand(2, 8, 16, 16, dtype=torch.float64)
    rotated = rotate_states(states, 4)
    for k in range(4):
        torch.testing.assert_close(rotated[:, k], torch.rot90(states, k, dims=(-2, -1)), atol=1e-12, rtol=0)


def test_resampling_turns_a_point_about_the_centre():
    states = torch.zeros(1, 8, 33, 33, dtype=torch.float64)
    states[0, 0, 16, 26] = 1.0  # 10 cells along +column from the centre cell (16, 16)
    rotated = rotate_states(states, 12)[0, 2, 0]  # 60 degrees, toward rot90's direction (-row)
    i, j = np.unravel_index(rotated.argmax().item(), rotated.shape)
    assert (i, j) == (16 - round(10 * math.sin(math.pi / 3)), 16 + round(10 * math.cos(math.pi / 3)))


class ToyCritic:
    """A stand-in critic: value = mean of the first quadrant of channel 0, features = two cells of it."""

    def eval(self):
        return self

    def critic(self, x):
        value = x[:, 0, :8, :8].mean(dim=(-2, -1))[:, None]
        return value, torch.stack([x[:, 0, 2, 3], x[:, 0, 12, 5] + 0.1], dim=1)


def test_spread_and_similarity_follow_the_documented_formulas():
    states = torch.rand(5, 8, 16, 16, dtype=torch.float64)
    result = critic_rotation_analysis(ToyCritic(), states, rotations=6, batch_size=12)  # 2 states per batch
    rotated = rotate_states(states, 6)
    values = rotated[:, :, 0, :8, :8].mean(dim=(-2, -1)).numpy()
    assert result["rotation_std"] == pytest.approx(values.std(axis=1, ddof=0).mean(), rel=1e-12)
    features = torch.stack([rotated[:, :, 0, 2, 3], rotated[:, :, 0, 12, 5] + 0.1], dim=-1).numpy()
    unit = features / np.linalg.norm(features, axis=-1, keepdims=True)
    expected = np.einsum("nkf,nlf->kl", unit, unit) / 5
    np.testing.assert_allclose(result["cosine_similarity"], expected, atol=1e-12)
    off = expected[~np.eye(6, dtype=bool)].mean()
    assert result["cosine_similarity_mean_off_diagonal"] == pytest.approx(off, rel=1e-12)
    between = unit[:, 0] @ unit[:, 0].T  # the unrotated states against each other
    assert result["cosine_similarity_between_states"] == pytest.approx(between[~np.eye(5, dtype=bool)].mean(),
                                                                       rel=1e-12)
    assert result["feature_dim"] == 2 and result["states"] == 5


def test_s_ans_critic_is_invariant_to_quarter_turns_and_ans_is_not():
    torch.manual_seed(0)
    states = smooth_states(3, 64)
    sans = critic_rotation_analysis(build_global_policy("s-ans", net_config("s-ans", "tiny")), states, 4)
    ans = critic_rotation_analysis(build_global_policy("ans", net_config("ans", "tiny")), states, 4)
    print(f"K=4 value std: s-ans {sans['rotation_std']:.3g}, ans {ans['rotation_std']:.3g}; "
          f"cosine: s-ans {sans['cosine_similarity_mean_off_diagonal']:.4f}, "
          f"ans {ans['cosine_similarity_mean_off_diagonal']:.4f}")
    assert sans["rotation_std"] < 1e-6
    assert sans["cosine_similarity_mean_off_diagonal"] > 1 - 1e-6
    assert ans["rotation_std"] > 100 * sans["rotation_std"]
    assert ans["cosine_similarity_mean_off_diagonal"] < 0.999


def write_states(path, **tensors):
    save_file({k: v.contiguous() for k, v in tensors.items()}, str(path))
    return path


def test_run_invariance_writes_json_and_heat_map(tmp_path):
    torch.manual_seed(0)
    model = build_global_policy("g-ans", net_config("g-ans", "tiny"))
    save_policy(tmp_path / "ckpt", model, model.cfg, {"env_steps": 0})
    states = write_states(tmp_path / "states.safetensors", states=smooth_states(3, 64))
    result = run_invariance("g-ans", states, tmp_path / "out", rotations=8, checkpoint=tmp_path / "ckpt")
    written = json.loads((tmp_path / "out" / "invariance.json").read_text())
    assert written == json.loads(json.dumps(result))
    assert written["policy"] == "g-ans" and written["rotations"] == 8 and written["states"] == 3
    assert np.asarray(written["cosine_similarity"]).shape == (8, 8)
    assert (tmp_path / "out" / "cosine_similarity.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["cosine_similarity.png", "invariance.json"]


def test_untrained_default_network_runs(tmp_path):
    states = write_states(tmp_path / "s.safetensors", states=smooth_states(1, 240))
    result = run_invariance("s-ans", states, tmp_path / "out", rotations=4)
    assert result["checkpoint"] is None and result["seed"] == 0
    assert result["rotation_std"] < 1e-5


def test_bad_inputs(tmp_path):
    with pytest.raises(SymnavError, match="does not exist"):
        load_states(tmp_path / "missing.safetensors", 64)
    (tmp_path / "junk.safetensors").write_bytes(b"not a tensor file")
    with pytest.raises(SymnavError, match="not a readable safetensors file"):
        load_states(tmp_path / "junk.safetensors", 64)
    write_states(tmp_path / "other.safetensors", maps=torch.zeros(1, 8, 64, 64))
    with pytest.raises(SymnavError, match="has no 'states' tensor"):
        load_states(tmp_path / "other.safetensors", 64)
    write_states(tmp_path / "small.safetensors", states=torch.zeros(2, 8, 32, 32))
    with pytest.raises(SymnavError, match=r"needs float \(N, 8, 64, 64\)"):
        load_states(tmp_path / "small.safetensors", 64)
    write_states(tmp_path / "ints.safetensors", states=torch.zeros(2, 8, 64, 64, dtype=torch.int32))
    with pytest.raises(SymnavError, match="int32"):
        load_states(tmp_path / "ints.safetensors", 64)
    with pytest.raises(SymnavError, match="too few"):
        critic_rotation_analysis(ToyCritic(), torch.zeros(1, 8, 16, 16), rotations=1)
    model = build_global_policy("ans", net_config("ans", "tiny"))
    save_policy(tmp_path / "ckpt", model, model.cfg)
    with pytest.raises(SymnavError, match="holds a 'ans' policy, not 's-ans'"):
        run_invariance("s-ans", tmp_path / "small.safetensors", tmp_path / "out", checkpoint=tmp_path / "ckpt")
