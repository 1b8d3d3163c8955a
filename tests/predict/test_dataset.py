"""The gain dataset: labelled states of training episodes, bounded before it starts, resumed after a kill, split
over machines and merged, and refused when it is not the dataset asked for."""

import json

import numpy as np
import pytest
from scipy import ndimage

from symnav.errors import SymnavError
from symnav.policy.unseen import CAST_M2
from symnav.predict import dataset as ds
from symnav.predict.config import DatasetConfig
from symnav.predict.dataset import build, load_dataset, merge

CFG = DatasetConfig(splits=("procedural-small/val",), episodes=3, every=3, steps=150, crop=128)


def test_a_build_holds_every_episodes_labelled_states(tmp_path):
    header = build(CFG, tmp_path / "d", progress=False, shard_episodes=2)
    data = load_dataset(tmp_path / "d", target="free", res=0.05)
    assert [e["counts"] for e in header["shards"]] == [[2, 2], [2]]  # decisions 0 and 3 of the 6 of 150 steps
    assert [job[2] for e in header["shards"] for job in e["jobs"]] == ["frontier", "frontier-gain-cast-oracle",
                                                                        "frontier"]
    assert {k: v.tolist() for k, v in data.by_split().items()} == {"procedural-small/val": list(range(6))}
    planes = data.planes(np.arange(len(data.states)))
    obstacle, explored, visible, free = planes.transpose(1, 0, 2, 3)
    assert free.sum() > 0 and (free <= visible).all()  # the free label is part of the visible one
    # what the agent has mapped is mostly not unseen floor (the two differ by the pose drift and the mapper's fan)
    assert visible[explored].mean() < 0.1 and visible[~explored].mean() > 5 * visible[explored].mean()
    # the cast plane: a gain at every block holding an explored free cell, none elsewhere, within a full turn's
    cast = load_dataset(tmp_path / "d", target="cast", factor=8).cast.astype(np.float64)
    blocks = (explored & ~obstacle).reshape(len(planes), 16, 8, 16, 8).any(axis=(2, 4))
    assert cast.shape == (6, 16, 16) and (np.isfinite(cast) == blocks).all()
    assert np.nanmin(cast) >= 0 and np.nanmax(cast) <= CAST_M2 and np.nanmean(cast) > 0.5
    # the exact gain is highest where the label lies close by: blocks next to much unseen floor gain more
    near = visible.reshape(len(planes), 16, 8, 16, 8).mean(axis=(2, 4))
    rich = ndimage.uniform_filter(near, size=(1, 5, 5))[blocks] > 0.2
    assert cast[blocks][rich].mean() > 2 * cast[blocks][~rich].mean()
    with pytest.raises(SymnavError, match="casts blocks of 8 map cells, not the predictor's factor of 4"):
        load_dataset(tmp_path / "d", target="cast", factor=4)


def test_a_killed_build_resumes_to_what_an_uninterrupted_one_writes(tmp_path, monkeypatch):
    whole = build(CFG, tmp_path / "whole", progress=False, shard_episodes=1)
    flush = ds._flush

    def killed(out, header, pending):
        if header["shards"]:
            raise KeyboardInterrupt  # killed after the first shard
        return flush(out, header, pending)

    monkeypatch.setattr(ds, "_flush", killed)
    with pytest.raises(KeyboardInterrupt):
        build(CFG, tmp_path / "again", progress=False, shard_episodes=1)
    monkeypatch.setattr(ds, "_flush", flush)
    again = build(CFG, tmp_path / "again", progress=False, shard_episodes=1)
    assert again == whole
    np.testing.assert_array_equal(load_dataset(tmp_path / "again").states, load_dataset(tmp_path / "whole").states)
    with pytest.raises(SymnavError, match="holds another dataset"):
        build(DatasetConfig(splits=CFG.splits, episodes=2, every=3, steps=150, crop=128), tmp_path / "again")


def test_shards_of_a_build_merge_into_the_unsharded_build(tmp_path):
    whole = build(CFG, tmp_path / "whole", progress=False, shard_episodes=5)
    parts = [tmp_path / f"part{k}" for k in range(2)]
    for k, part in enumerate(parts):
        build(CFG, part, shard=(k, 2), progress=False, shard_episodes=5)
    with pytest.raises(SymnavError, match="all 2 shards"):
        merge(tmp_path / "bad", parts[:1])
    merge(tmp_path / "merged", parts)
    jobs = {tuple(j): n for e in json.loads((tmp_path / "merged" / "dataset.json").read_text())["shards"]
            for j, n in zip(e["jobs"], e["counts"], strict=True)}
    assert jobs == {tuple(j): n for e in whole["shards"] for j, n in zip(e["jobs"], e["counts"], strict=True)}
    assert len(load_dataset(tmp_path / "merged").states) == len(load_dataset(tmp_path / "whole").states)


def test_a_dataset_over_its_bound_is_refused_before_anything_is_written(tmp_path):
    with pytest.raises(SymnavError, match="over its bound max_gb"):
        build(DatasetConfig(splits=CFG.splits, crop=128, max_gb=1e-6), tmp_path / "big")
    assert not (tmp_path / "big").exists()


def test_a_folder_that_is_not_the_dataset_asked_for_is_refused(tmp_path):
    with pytest.raises(SymnavError, match="holds no gain dataset"):
        load_dataset(tmp_path)
    build(DatasetConfig(splits=CFG.splits, episodes=1, every=3, steps=50, crop=64), tmp_path / "d", progress=False)
    with pytest.raises(SymnavError, match="no label of the target 'walls'"):
        load_dataset(tmp_path / "d", target="walls")
    with pytest.raises(SymnavError, match="map of 0.05 m cells, not 0.1 m"):
        load_dataset(tmp_path / "d", res=0.1)
    shard = tmp_path / "d" / "shard-00000.npz"
    shard.write_bytes(shard.read_bytes()[:50])
    with pytest.raises(SymnavError, match="cannot be read"):
        load_dataset(tmp_path / "d")
    with pytest.raises(SymnavError, match="not a positive multiple of 8"):
        DatasetConfig(crop=100)


def test_bad_predictor_inputs_on_the_command_line_are_one_sentence_and_write_nothing(tmp_path, capsys):
    from symnav.cli import main

    out = tmp_path / "run"
    assert main(["explore", "--policy", "frontier-gain", "--option", f"predictor={tmp_path / 'none'}", "--steps",
                 "5", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "predictor folder" in err and "does not exist" in err and not out.exists()
    assert main(["predictor", "dataset", "--splits", "procedural-small/val", "--max-gb", "0.000001", "--out",
                 str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "over its bound max_gb" in err and not out.exists()
    assert main(["predictor", "train", "--arch", "p4-unet", "--dataset", str(tmp_path), "--out", str(out)]) == 2
    assert "holds no gain dataset" in capsys.readouterr().err and not out.exists()
