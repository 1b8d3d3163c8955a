"""The gain predictors: the p4 U-Net rotates its output with its input exactly, its planar twin has the same
parameter count, exports load back, and every bad predictor file is one sentence."""

import json
from pathlib import Path

import numpy as np
import pytest
import torch

from symnav.errors import SymnavError
from symnav.planning import Window
from symnav.policy import make_policy
from symnav.policy.base import DecisionContext
from symnav.policy.predictor import GainUNet, PredictedGain, PredictorConfig, load_predictor, save_predictor
from symnav.policy.unseen import CAST_M2


def test_the_p4_predictor_rotates_its_output_with_its_input_to_round_off():
    torch.manual_seed(0)
    net = GainUNet(PredictorConfig("p4-unet", width=4)).double()
    x = torch.rand(2, 2, 48, 48, dtype=torch.float64)
    y = net(x)
    for k in range(4):
        rotated = net(torch.rot90(x, k, dims=(-2, -1)))
        torch.testing.assert_close(rotated, torch.rot90(y, k, dims=(-2, -1)), rtol=0, atol=1e-12)
    plain = GainUNet(PredictorConfig("plain-unet", width=4)).double()
    z = plain(x)
    assert (plain(torch.rot90(x, 1, dims=(-2, -1))) - torch.rot90(z, 1, dims=(-2, -1))).abs().max() > 1e-4


def test_the_plain_twin_is_within_ten_percent_of_the_p4_parameter_count():
    count = {arch: sum(p.numel() for p in GainUNet(PredictorConfig(arch)).parameters())
             for arch in ("p4-unet", "plain-unet")}
    assert abs(count["plain-unet"] / count["p4-unet"] - 1) < 0.1


def test_an_input_the_network_cannot_keep_exact_is_refused():
    with pytest.raises(SymnavError, match="multiple of 8"):
        GainUNet(PredictorConfig())(torch.zeros(1, 2, 44, 44))
    with pytest.raises(SymnavError, match="unknown predictor architecture 'resnet'"):
        PredictorConfig("resnet")


def test_an_export_loads_back_and_every_bad_file_is_one_sentence(tmp_path):
    torch.manual_seed(1)
    model = GainUNet(PredictorConfig("plain-unet", width=2))
    save_predictor(tmp_path / "ok", model, extra={"seed": 1})
    loaded, extra = load_predictor(tmp_path / "ok")
    x = torch.rand(1, 2, 16, 16)
    torch.testing.assert_close(loaded(x), model(x))
    assert extra == {"seed": 1}
    with pytest.raises(SymnavError, match="does not exist"):
        load_predictor(tmp_path / "missing")
    save_predictor(tmp_path / "cut", model)
    weights = tmp_path / "cut" / "model.safetensors"
    weights.write_bytes(weights.read_bytes()[:100])
    with pytest.raises(SymnavError, match="truncated, corrupt"):
        load_predictor(tmp_path / "cut")
    save_predictor(tmp_path / "other", model)
    config = json.loads((tmp_path / "other" / "config.json").read_text())
    config["config"]["arch"] = "p4-unet"
    (tmp_path / "other" / "config.json").write_text(json.dumps(config))
    with pytest.raises(SymnavError, match="do not fit a 'p4-unet' network"):
        load_predictor(tmp_path / "other")
    (tmp_path / "policy").mkdir()
    (tmp_path / "policy" / "config.json").write_text(json.dumps({"format": "symnav-policy/1"}))
    with pytest.raises(SymnavError, match="not a gain predictor's config"):
        load_predictor(tmp_path / "policy")


def test_the_explorer_scores_every_cell_of_the_area_and_needs_its_predictor(tmp_path, monkeypatch):
    model = GainUNet(PredictorConfig(width=2)).eval()
    maps = np.zeros((4, 200, 200), np.float32)
    maps[1, 90:110, 80:130] = 1.0
    ctx = DecisionContext(maps=maps, pose=np.array([5.0, 5.0, 0.0]), agent_cell=(100, 100), local_size=16)
    area = Window(85, 75, 115, 135)
    gain = PredictedGain(model).gain(ctx, area, 3.25, 0.05)
    assert gain.shape == (30, 60) and np.isfinite(gain).all() and (gain >= 0).all() and gain.max() > 0
    cast = GainUNet(PredictorConfig(width=2, target="cast")).eval()
    monkeypatch.setattr(cast, "forward", lambda x: torch.zeros(len(x), 1, *x.shape[-2:]))
    exact = PredictedGain(cast).gain(ctx, area, 3.25, 0.05)  # the cast target is the gain itself, not box-summed
    np.testing.assert_allclose(exact, np.full((30, 60), 0.5 * CAST_M2))
    with pytest.raises(SymnavError, match="unknown predictor target 'walls'"):
        PredictorConfig(target="walls")
    monkeypatch.setattr("symnav.policy.predictor.SHIPPED", tmp_path / "none")
    with pytest.raises(SymnavError, match="frontier-gain needs a gain predictor"):
        make_policy("frontier-gain")
    save_predictor(tmp_path / "p", model)
    assert not make_policy("frontier-gain", predictor=str(tmp_path / "p")).privileged


def test_evaluations_record_the_predictors_weights(tmp_path):
    from symnav.policy import weights_sha256

    for seed in (0, 1):
        torch.manual_seed(seed)
        save_predictor(tmp_path / str(seed), GainUNet(PredictorConfig(width=2)))
    digests = {weights_sha256("frontier-gain", options={"predictor": str(tmp_path / s)}) for s in "01"}
    assert len(digests) == 2 and all(len(d) == 64 for d in digests)
    shipped = Path(__file__).resolve().parents[2] / "symnav" / "data" / "predictor" / "p4-unet" / "config.json"
    assert weights_sha256("frontier-gain") == json.loads(shipped.read_text())["weights_sha256"]
