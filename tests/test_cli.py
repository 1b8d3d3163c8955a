"""The command line: one clear sentence, exit status 2 and no files for every bad input; a real short run."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from symnav.cli import build_parser, main
from symnav.policy import DEFAULT_POLICY
from symnav.world.rosmap import save_rosmap


def write_rosmap(folder: Path, occupied: np.ndarray, image: str = "map.pgm") -> Path:
    """A ROS map_server map (5 cm) with ``occupied`` cells occupied and the rest free, naming ``image``."""
    yaml_path = save_rosmap(folder, ~occupied, occupied, 0.05)
    yaml_path.write_text(yaml_path.read_text().replace("image: map.pgm", f"image: {image}"))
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
    assert re.search(r" m2, [\d.]+ \+- [\d.]+% of the seeable area, at T=25 over 2 runs", capsys.readouterr().out)


def test_evaluate_with_a_failed_episode_exits_non_zero_naming_the_count(tmp_path, monkeypatch, capsys):
    from symnav.eval import evaluate as module

    start = module.start_episode

    def seed_one_raises(cfg, seed, index, policy):
        if seed == 1:
            raise RuntimeError("boom")
        return start(cfg, seed, index, policy)

    monkeypatch.setattr(module, "start_episode", seed_one_raises)
    code = main(["evaluate", "--policy", "random", "--scenes", "procedural:small:2", "--seeds", "2", "--steps",
                 "10", "--workers", "1", "--out", str(tmp_path / "ev")])
    assert code == 2
    err = capsys.readouterr().err
    assert "1 of 2 episodes failed" in err and "failed.jsonl" in err and "run the same command again" in err
    assert json.loads((tmp_path / "ev" / "results.json").read_text())["complete"] is False


def parsers(parser=None, prog="symnav"):
    """Every (sub)command parser of the CLI, by its full command."""
    parser = parser or build_parser()
    yield prog, parser
    for name, sub in parser.commands.items():
        yield from parsers(sub, f"{prog} {name}")


def test_help_gives_every_option_a_text_and_its_default_and_names_every_command():
    top = build_parser()
    for name in top.commands:
        assert f"\n  {name} " in top.description
    assert "export-rosmap" in top.commands["data"].description
    for prog, parser in parsers(top):
        text = " ".join(parser.format_help().split())
        for action in parser._actions:
            if action.option_strings and action.dest != "help":
                option = f"{prog} {action.option_strings[0]}"
                assert action.help, f"{option} has no help text"
                if action.default not in (None, False, []):
                    assert f"default: {action.default}" in text, f"{option} does not show its default"


def test_imitate_names_its_teachers_from_the_one_table(monkeypatch):
    from symnav.policy.teachers import TEACHERS, Teacher

    class Sighted(Teacher):
        privileged = True

    monkeypatch.setattr("symnav.cli.TEACHERS", {**TEACHERS, "sighted": Sighted})
    help_text = " ".join(build_parser().commands["imitate"].format_help().split())
    assert ("frontier, frontier-gain, oracle, oracle-map, sighted (privileged, seeing the true floor: oracle, "
            "oracle-map, sighted)") in help_text


@pytest.mark.parametrize(
    ("argv", "hint"),
    [
        (["explor"], "unknown command 'explor' of symnav (did you mean 'explore'?)"),
        (["data", "expor"], "unknown command 'expor' of symnav data (did you mean 'export-rosmap'?)"),
        (["explore", "--policy", "frontir", "--steps", "0"], "(did you mean 'frontier'?)"),
        (["explore", "--scene", "mp3:house12_floor_0", "--steps", "0"], "(did you mean 'mp3d'?)"),
        (["explore", "--scene", "procedural-small/tset", "--steps", "0"], "(did you mean 'procedural-small/test'?)"),
    ],
)
def test_misspelled_command_policy_or_scene_kind_gets_a_did_you_mean(argv, hint, tmp_path, capsys):
    out = ["--out", str(tmp_path / "o")] if argv[0] == "explore" else []
    assert main([*argv, *out]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and hint in err and err.count("\n") == 1


def test_explore_without_out_never_overwrites_an_earlier_run_and_no_bar_off_a_terminal(tmp_path, monkeypatch,
                                                                                         capsys):
    monkeypatch.chdir(tmp_path)
    for expected in ("runs/explore", "runs/explore-2", "runs/explore-3"):
        assert main(["explore", "--scene", "procedural:small:1", "--steps", "5", "--no-noise"]) == 0
        captured = capsys.readouterr()
        assert f"wrote {expected}/metrics.json" in captured.out and captured.err == ""
        assert (tmp_path / expected / "metrics.json").is_file()


def test_explore_draws_a_progress_bar_with_steps_area_and_speed(tmp_path):
    import io

    from symnav.env import AgentConfig
    from symnav.eval.explore import ExploreRequest, explore

    bar = io.StringIO()
    explore(ExploreRequest(scene="procedural:small:1", policy="frontier", steps=50, seed=0, out=tmp_path,
                           agent=AgentConfig(), progress=bar))
    text = bar.getvalue()
    assert "50/50" in text and "m2 seen" in text and "step/s" in text


def test_evaluate_with_one_seed_says_one_run_not_a_zero_std(tmp_path, capsys):
    assert main(["evaluate", "--policy", "random", "--scenes", "procedural:small:2", "--seeds", "1", "--steps",
                 "25", "--workers", "1", "--out", str(tmp_path / "ev")]) == 0
    out = capsys.readouterr().out
    assert "in one run (no standard deviation from one run" in out and "+-" not in out


def test_states_command_samples_what_invariance_reads(tmp_path, capsys):
    from safetensors.torch import load_file

    states = tmp_path / "states.safetensors"
    assert main(["states", "--scenes", "procedural:small:2", "--steps", "100", "--count", "3", "--out",
                 str(states)]) == 0
    tensors = load_file(str(states))
    assert tuple(tensors["states"].shape) == (3, 8, 240, 240) and tuple(tensors["frontiers"].shape) == (3, 240, 240)
    assert tensors["states"][:, 1].sum() > 0  # explored cells: real decision states, not zeros
    assert "3 decision states of fbe from the first 1 episode of procedural:small:2" in capsys.readouterr().out
    assert main(["invariance", "--policy", "ans", "--states", str(states), "--rotations", "4", "--out",
                 str(tmp_path / "inv")]) == 0
    assert json.loads((tmp_path / "inv" / "invariance.json").read_text())["rotations"] == 4


def test_export_rosmap_reads_back_to_the_same_navigable_area(tmp_path, capsys):
    from symnav.world import load_scene

    scene = load_scene("procedural:small:1")
    assert main(["data", "export-rosmap", "procedural:small:1", "--out", str(tmp_path / "map")]) == 0
    assert f"{scene.navigable_area_m2:.1f} m2 navigable" in capsys.readouterr().out
    back = load_scene(f"rosmap:{tmp_path / 'map' / 'map.yaml'}")
    assert np.array_equal(back.obstacle, scene.obstacle) and back.navigable_area_m2 == scene.navigable_area_m2


def test_train_config_and_set_reach_the_network_sizes(tmp_path, monkeypatch):
    import symnav.rl.trainer as trainer

    seen = {}

    def fake_train(policy, scenes, steps, **kwargs):
        seen.update(kwargs, policy=policy)
        raise SystemExit(0)

    monkeypatch.setattr(trainer, "train", fake_train)
    config = tmp_path / "train.yaml"
    config.write_text("net:\n  actor_hidden: 64\nppo:\n  lr: 0.001\n")
    with pytest.raises(SystemExit):
        main(["train", "--policy", "s-ans", "--steps", "1000", "--out", str(tmp_path / "run"), "--config",
              str(config), "--set", "net.critic_hidden=[32, 16]"])
    net = seen["net"]
    assert (net.actor_hidden, net.critic_hidden, seen["ppo"].lr) == (64, (32, 16), 0.001)
    assert net.widths == (16, 32, 64, 32, 8) and net.leading_pool == 4  # the rest from s-ans's default preset


def test_library_errors_name_their_inputs_not_the_command_line_flags():
    import ast
    import re

    flagged = []
    package = Path(__file__).resolve().parents[1] / "symnav"
    for path in sorted(package.rglob("*.py")):
        if path.name == "cli.py":
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Call) and getattr(node.func, "id", None) == "SymnavError":
                text = "".join(c.value for c in ast.walk(node) if isinstance(c, ast.Constant) and
                               isinstance(c.value, str))
                if re.search(r"(?<![\w-])--[a-z]", text):
                    flagged.append(f"{path}:{node.lineno}")
    assert flagged == []


def test_reproduce_writes_to_results_of_the_benchmark_name_unless_told(tmp_path, monkeypatch):
    import symnav.experiments.reproduce as module

    seen = []
    monkeypatch.setattr(module, "reproduce", lambda path, out, *a, **k: seen.append(Path(out)) or Path(out) / "r")
    bench = tmp_path / "mine.yaml"
    bench.write_text(Path("benchmarks/paper.yaml").read_text().replace("name: paper", "name: mine"))
    assert main(["reproduce", str(bench)]) == 0
    assert main(["reproduce", str(bench), "--out", str(tmp_path / "elsewhere")]) == 0
    assert seen == [Path("results/mine"), tmp_path / "elsewhere"]


def test_explore_replay_and_export_refuse_an_out_folder_of_another_run_unless_forced(tmp_path, capsys):
    out, rec = tmp_path / "a", tmp_path / "rec"
    explore = ["explore", "--scene", "procedural:small:1", "--policy", "frontier", "--steps", "20", "--no-noise"]
    assert main([*explore, "--out", str(out), "--record", str(rec)]) == 0
    assert main([*explore, "--out", str(out), "--record", str(rec)]) == 0  # the same run again: redone
    capsys.readouterr()
    assert main([*explore, "--seed", "1", "--out", str(out)]) == 2
    assert capsys.readouterr().err == (f"error: --out '{out}' holds another run (explore, scene procedural:small:1, "
                                       "policy frontier, steps 20, seed 0); choose another folder, or pass --force "
                                       "to replace it.\n")
    assert main([*explore, "--seed", "1", "--out", str(tmp_path / "b"), "--record", str(rec)]) == 2
    assert capsys.readouterr().err.startswith(f"error: --record '{rec}' holds another run")
    assert main([*explore, "--seed", "1", "--out", str(out), "--force"]) == 0
    assert json.loads((out / "metrics.json").read_text())["seed"] == 1
    for command in (["replay", str(rec)], ["data", "export-rosmap", "procedural:small:1"]):
        assert main([*command, "--out", str(out)]) == 2
        assert "pass --force to replace it" in capsys.readouterr().err
        assert main([*command, "--out", str(tmp_path / command[0])]) == 0
        assert main([*command, "--out", str(tmp_path / command[0])]) == 0  # its own folder again
    assert main(["replay", str(rec), "--out", str(out), "--force"]) == 0


def test_an_interrupted_recording_is_redone_by_the_same_command(tmp_path, capsys, monkeypatch):
    from symnav.robot.bagwriter import BagRecorder

    add_frame, frames = BagRecorder.add_frame, []

    def interrupted(recorder, depth_m, odometry):  # Ctrl-C at the 11th frame, with the bag begun
        frames.append(1)
        if len(frames) == 11:
            raise KeyboardInterrupt
        add_frame(recorder, depth_m, odometry)

    explore = ["explore", "--scene", "procedural:small:1", "--policy", "frontier", "--steps", "20", "--no-noise",
               "--out", str(tmp_path / "a"), "--record", str(tmp_path / "rec")]
    monkeypatch.setattr(BagRecorder, "add_frame", interrupted)
    assert main(explore) == 130
    assert capsys.readouterr().err == "error: interrupted; the same command again resumes or redoes its run.\n"
    assert any((tmp_path / "rec").iterdir())  # the bag up to the interruption
    monkeypatch.setattr(BagRecorder, "add_frame", add_frame)
    assert main(explore) == 0, capsys.readouterr().err
    assert json.loads((tmp_path / "a" / "metrics.json").read_text())["steps"] == 20


def test_explore_names_its_two_area_figures(tmp_path, capsys):
    assert main(["explore", "--scene", "procedural:small:1", "--steps", "30", "--out", str(tmp_path / "o")]) == 0
    printed = capsys.readouterr().out
    assert printed.startswith(f"{DEFAULT_POLICY} on procedural:small:1, 30 steps: ")
    assert "m2 seen by the camera (the paper's area seen), " in printed
    assert "m2 marked explored on the agent's map (wrote " in printed


@pytest.mark.parametrize("argv", [["explore", "--steps", "1", "--config", "README.md"], ["reproduce", "README.md"]])
def test_a_file_that_is_not_yaml_gets_one_sentence_without_the_scanners_text(argv, capsys, tmp_path):
    readme = Path(__file__).resolve().parents[1] / "README.md"
    argv = [str(readme) if a == "README.md" else a for a in argv]
    assert main([*argv, *(["--out", str(tmp_path / "o")] if argv[0] == "explore" else [])]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"error: config file '{readme}' is not YAML (it stops parsing at line ")
    assert err.count("\n") == 1 and "scanning" not in err


def test_a_checkpoint_folder_that_does_not_exist_is_named(capsys, tmp_path):
    assert main(["explore", "--policy", "ans", "--checkpoint", "/nonexistent", "--steps", "1",
                 "--out", str(tmp_path / "o")]) == 2
    assert capsys.readouterr().err.startswith("error: checkpoint folder '/nonexistent' does not exist; ")
