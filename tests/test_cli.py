"""The command line: one clear sentence, exit status 2 and no files for every bad input; a real short run."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from symnav.cli import main


def write_rosmap(folder: Path, occupied: np.ndarray, image: str = "map.pgm") -> Path:
    """A ROS map_server map (P5 PGM, 5 cm) with ``occupied`` cells black and the rest white."""
    pixels = np.where(occupied, 0, 254).astype(np.uint8)
    header = f"P5\n# made by a test\n{pixels.shape[1]} {pixels.shape[0]}\n255\n".encode()
    (folder / "map.pgm").write_bytes(header + pixels.tobytes())
    yaml_path = folder / "map.yaml"
    yaml_path.write_text(
        f"image: {image}\nresolution: 0.05\norigin: [0.0, 0.0, 0.0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n"
    )
    return yaml_path


def room(n: int = 80) -> np.ndarray:
    occupied = np.zeros((n, n), bool)
    occupied[:3], occupied[-3:], occupied[:, :3], occupied[:, -3:] = True, True, True, True
    return occupied


def bad_inputs(tmp_path: Path) -> dict[str, list[str]]:
    garbage = tmp_path / "garbage"
    garbage.mkdir()
    (garbage / "map.yaml").write_text("image: map.pgm\nresolution: [unclosed\n")
    missing = tmp_path / "missing"
    missing.mkdir()
    write_rosmap(missing, room(), image="nowhere.pgm")
    solid = tmp_path / "solid"
    solid.mkdir()
    write_rosmap(solid, np.ones((40, 40), bool))
    good = tmp_path / "good"
    good.mkdir()
    good_yaml = write_rosmap(good, room())
    blocker = tmp_path / "a-file"
    blocker.write_text("not a folder")
    return {
        "map that does not parse": ["--scene", f"rosmap:{garbage / 'map.yaml'}"],
        "yaml naming a missing image": ["--scene", f"rosmap:{missing / 'map.yaml'}"],
        "map with no navigable area": ["--scene", f"rosmap:{solid / 'map.yaml'}"],
        "scene spec that names nothing": ["--scene", "nowhere:at:all"],
        "start inside an obstacle": ["--scene", f"rosmap:{good_yaml}", "--start", "0.05,0.05,0"],
        "negative step count": ["--steps", "-5"],
        "unknown policy": ["--policy", "teleport"],
        "unwritable output folder": ["--out", str(blocker / "out")],
    }


@pytest.mark.parametrize(
    "case",
    [
        "map that does not parse",
        "yaml naming a missing image",
        "map with no navigable area",
        "scene spec that names nothing",
        "start inside an obstacle",
        "negative step count",
        "unknown policy",
        "unwritable output folder",
    ],
)
def test_bad_input_is_one_sentence_and_writes_nothing(case, tmp_path, capsys):
    args = bad_inputs(tmp_path)[case]
    out = tmp_path / "out"
    if "--out" not in args:
        args = [*args, "--out", str(out)]
    code = main(["explore", "--steps", "30", *args] if "--steps" not in args else ["explore", *args])
    err = capsys.readouterr().err.strip()
    print(case, "->", err)
    assert code == 2
    assert err.startswith("error: ") and "\n" not in err and "Traceback" not in err
    assert not out.exists() or not any(out.iterdir())


def test_bad_input_from_a_real_process_has_no_traceback(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "symnav", "explore", "--scene", "nowhere", "--out", str(tmp_path / "o")],
        capture_output=True, text=True, timeout=120,
    )
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr and proc.stderr.startswith("error: ")


def test_explore_writes_metrics_map_and_video(tmp_path, capsys):
    out = tmp_path / "run"
    code = main(["explore", "--scene", "procedural:small:1", "--policy", "frontier", "--steps", "100",
                 "--seed", "3", "--out", str(out), "--video"])
    assert code == 0
    metrics = json.loads((out / "metrics.json").read_text())
    steps = [s for s, _ in metrics["area_seen_m2"]]
    areas = [a for _, a in metrics["area_seen_m2"]]
    assert steps == [0, 25, 50, 75, 100]
    assert np.all(np.diff(areas) >= 0) and areas[-1] == metrics["final_area_m2"] > 0
    assert metrics["noise"] is True
    for name in ("map.png", "episode.gif"):
        assert (out / name).stat().st_size > 1000
    assert f"{metrics['final_area_m2']:.2f} m2" in capsys.readouterr().out


def test_invariance_and_evaluate_commands(tmp_path, capsys):
    import torch
    from safetensors.torch import save_file

    states = torch.rand(2, 8, 240, 240)
    save_file({"states": states}, str(tmp_path / "states.safetensors"))
    code = main(["invariance", "--policy", "s-ans", "--states", str(tmp_path / "states.safetensors"),
                 "--rotations", "8", "--out", str(tmp_path / "inv")])
    assert code == 0
    result = json.loads((tmp_path / "inv" / "invariance.json").read_text())
    assert result["rotations"] == 8
    assert (tmp_path / "inv" / "cosine_similarity.png").exists()

    code = main(["evaluate", "--policy", "random", "--scenes", "procedural:small:2", "--seeds", "2", "--steps",
                 "25", "--workers", "1", "--out", str(tmp_path / "ev")])
    assert code == 0
    results = json.loads((tmp_path / "ev" / "results.json").read_text())
    assert len(results["episodes"]) == 2 and results["summary"]["ddof"] == 1
    assert "m2 at T=25 over 2 runs" in capsys.readouterr().out


def test_evaluate_with_a_failed_episode_exits_non_zero_naming_the_count(tmp_path, monkeypatch, capsys):
    from symnav.eval import evaluate as module

    replay = module.replay

    def seed_one_raises(cfg, seed, index, policy=None):
        if seed == 1:
            raise RuntimeError("boom")
        return replay(cfg, seed, index, policy)

    monkeypatch.setattr(module, "replay", seed_one_raises)
    code = main(["evaluate", "--policy", "random", "--scenes", "procedural:small:2", "--seeds", "2", "--steps",
                 "10", "--workers", "1", "--out", str(tmp_path / "ev")])
    assert code == 2
    err = capsys.readouterr().err
    assert "1 of 2 episodes failed" in err and "failed.jsonl" in err and "run the same command again" in err
    assert json.loads((tmp_path / "ev" / "results.json").read_text())["complete"] is False
