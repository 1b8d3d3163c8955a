"""Training a gain predictor: a resumed run equals an uninterrupted one, and two ranks take the step of one process
on the union of their batches."""

import math
import os
import socket

import pytest
import torch
import torch.multiprocessing as mp
from safetensors.torch import load_file, save_file

from symnav.policy.predictor import GainUNet, PredictorConfig, load_predictor
from symnav.predict.config import DatasetConfig
from symnav.predict.dataset import build
from symnav.predict.train import TrainConfig, train_predictor, update
from symnav.rl.distributed import Ranks, close_ranks, init_ranks


@pytest.fixture(scope="module")
def dataset(tmp_path_factory):
    out = tmp_path_factory.mktemp("gain") / "d"
    build(DatasetConfig(splits=("procedural-small/val",), episodes=4, every=2, steps=150, crop=128), out,
          progress=False)
    return out


def test_a_resumed_training_run_equals_an_uninterrupted_one(tmp_path, dataset):
    cfg = TrainConfig(arch="plain-unet", dataset=str(dataset), width=2, epochs=3, batch=4, val_fraction=0.25)
    whole = train_predictor(cfg, tmp_path / "whole", progress=False)
    first = TrainConfig(**{**cfg.__dict__, "epochs": 1})
    train_predictor(first, tmp_path / "part", progress=False)
    (tmp_path / "part" / "run.json").unlink()  # the same run asked for more epochs: its identity is the longer one
    resumed = train_predictor(cfg, tmp_path / "part", progress=False)
    assert whole["epoch"] == 3 and resumed.pop("wall_s") > 0 and whole.pop("wall_s") > 0
    assert resumed == whole  # every counter and loss; only the wall time differs
    a, b = (load_file(tmp_path / run / "model.safetensors") for run in ("whole", "part"))
    assert all(torch.equal(a[k], b[k]) for k in a)


def rank_data(rank: int) -> tuple[torch.Tensor, torch.Tensor]:
    g = torch.Generator().manual_seed(10 + rank)
    x, y = torch.rand(3, 2, 16, 16, generator=g), torch.rand(3, 1, 16, 16, generator=g)
    return x, torch.where(y < 0.3, torch.nan, y)  # cells without a target, as many as the draw gives each rank


def step(x, y, ranks: Ranks) -> dict:
    torch.manual_seed(0)
    model = GainUNet(PredictorConfig("p4-unet", width=2))
    update(model, torch.optim.SGD(model.parameters(), lr=0.1), x, y, ranks)
    return model.state_dict()


def rank_main(rank: int, port: int, out: str) -> None:
    os.environ.update(MASTER_ADDR="127.0.0.1", MASTER_PORT=str(port), RANK=str(rank), LOCAL_RANK=str(rank),
                      WORLD_SIZE="2")
    torch.set_num_threads(1)
    ranks = init_ranks("cpu")
    try:
        save_file(step(*rank_data(rank), ranks), f"{out}/rank-{rank}.safetensors")
    finally:
        close_ranks(ranks)


def test_two_ranks_take_the_step_of_one_process_on_the_union_batch(tmp_path):
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    mp.spawn(rank_main, args=(port, str(tmp_path)), nprocs=2, join=True)
    got = [load_file(tmp_path / f"rank-{r}.safetensors") for r in range(2)]
    (x0, y0), (x1, y1) = rank_data(0), rank_data(1)
    torch.set_num_threads(1)
    union = step(torch.cat([x0, x1]), torch.cat([y0, y1]), Ranks())
    alone = step(x0, y0, Ranks())
    for key, value in union.items():
        assert torch.equal(got[0][key], got[1][key]), key
        torch.testing.assert_close(got[0][key], value, rtol=0, atol=1e-6)
    assert max((got[0][k] - alone[k]).abs().max().item() for k in alone) > 1e-5  # the other rank counts


def test_quality_figures_are_in_range_and_a_predictor_of_nothing_has_gain_error_one(dataset, monkeypatch):
    from symnav.predict.dataset import load_dataset
    from symnav.predict.quality import quality

    data = load_dataset(dataset)
    model = GainUNet(PredictorConfig("plain-unet", width=2)).eval()
    figures = quality(model, data)
    assert figures["states"] == len(data.states) and figures["bce"] > 0 and 0 <= figures["iou"] <= 1
    assert -1 <= figures["gain_rank"] <= 1 and figures["gain_error"] > 0
    monkeypatch.setattr(model, "forward", lambda x: torch.full((len(x), 1, *x.shape[-2:]), -50.0))
    nothing = quality(model, data)
    assert nothing["gain_error"] == pytest.approx(1.0) and nothing["iou"] == 0.0


def test_a_cast_predictor_learns_the_exact_gain_only_where_a_block_has_one(tmp_path, dataset, monkeypatch):
    from symnav.predict.dataset import load_dataset
    from symnav.predict.quality import quality

    cfg = TrainConfig(arch="plain-unet", dataset=str(dataset), target="cast", width=2, epochs=1, batch=4,
                      val_fraction=0.25)
    state = train_predictor(cfg, tmp_path / "cast", progress=False)
    assert 0 < state["train_loss"] < 1 and 0 < state["val_loss"] < 1
    model, _ = load_predictor(tmp_path / "cast")
    data = load_dataset(dataset, "cast", factor=8)
    figures = quality(model, data)
    assert math.isnan(figures["iou"]) and figures["gain_error"] > 0 and -1 <= figures["gain_rank"] <= 1
    monkeypatch.setattr(model, "forward", lambda x: torch.full((len(x), 1, *x.shape[-2:]), -50.0))
    assert quality(model, data)["gain_error"] == pytest.approx(1.0)
