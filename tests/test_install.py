"""symnav installed from its wheel, outside the repository: the wheel is built, installed with --no-deps into a
virtual environment that reuses the installed dependencies (no second torch), and run from another folder."""

from __future__ import annotations

import os
import shutil
import site
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _run(argv: list, cwd: Path, env: dict) -> subprocess.CompletedProcess:
    return subprocess.run([str(a) for a in argv], cwd=cwd, env=env, capture_output=True, text=True, timeout=600)


@pytest.fixture(scope="module")
def installed(tmp_path_factory) -> tuple[Path, Path, dict]:
    tmp = tmp_path_factory.mktemp("install")
    source = tmp / "source"  # a copy, so that the build leaves nothing in the clone
    shutil.copytree(ROOT / "symnav", source / "symnav", ignore=shutil.ignore_patterns("__pycache__"))
    for name in ("pyproject.toml", "README.md"):
        shutil.copy(ROOT / name, source / name)
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "SYMNAV_CHECKPOINTS")}
    built = _run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "--no-index", "-q",
                  "-w", tmp / "dist", source], tmp, env)
    assert built.returncode == 0, built.stderr
    wheel = next((tmp / "dist").glob("symnav-*.whl"))
    venv = tmp / "venv"
    made = _run([sys.executable, "-m", "venv", "--system-site-packages", "--without-pip", venv], tmp, env)
    assert made.returncode == 0, made.stderr
    python = venv / "bin" / "python"
    if sys.prefix != sys.base_prefix:  # the tests run in a virtual environment: reuse its packages too
        purelib = _run([python, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"], tmp, env)
        parent = {sysconfig.get_paths()["purelib"], *site.getsitepackages()}
        (Path(purelib.stdout.strip()) / "symnav-test-parent.pth").write_text("\n".join(sorted(parent)) + "\n")
    done = _run([sys.executable, "-m", "pip", "--python", python, "install", "--no-deps", "--no-index", "-q",
                 wheel], tmp, env)
    assert done.returncode == 0, done.stderr
    elsewhere = tmp / "elsewhere"
    elsewhere.mkdir()
    return wheel, venv, env


def test_the_wheel_holds_the_package_its_data_py_typed_and_the_gain_predictor_but_no_network_weights(installed):
    wheel, _, _ = installed
    names = zipfile.ZipFile(wheel).namelist()
    assert "symnav/py.typed" in names and "symnav/world/splits/procedural-small/val.json" in names
    weights = [n for n in names if n.endswith(".safetensors")]
    assert weights == ["symnav/data/predictor/p4-unet/model.safetensors"]  # under 1 MB: the default explorer's
    assert wheel.stat().st_size < 2 * 2**20


def test_installed_symnav_runs_from_another_folder_and_finds_the_weights_by_symnav_checkpoints(installed):
    _, venv, env = installed
    elsewhere = venv.parent / "elsewhere"
    where = _run([venv / "bin" / "python", "-c", "import symnav; print(symnav.__file__)"], elsewhere, env)
    assert where.stdout.startswith(str(venv)), where.stdout + where.stderr
    explore = [venv / "bin" / "symnav", "explore", "--policy", "s-ans-fc", "--steps", "30"]
    missing = _run([*explore, "--out", "a"], elsewhere, env)
    assert missing.returncode == 2 and missing.stderr.count("\n") == 1
    assert "the shipped weights are not found" in missing.stderr and "set SYMNAV_CHECKPOINTS" in missing.stderr
    found = _run([*explore, "--out", "b"], elsewhere, {**env, "SYMNAV_CHECKPOINTS": str(ROOT / "checkpoints")})
    assert found.returncode == 0, found.stderr
    assert found.stdout.startswith("s-ans-fc on procedural:small:0, 30 steps: ")
    assert (elsewhere / "b" / "map.png").is_file()
    gain = _run([venv / "bin" / "symnav", "explore", "--policy", "frontier-gain", "--steps", "30", "--out", "c"],
                elsewhere, env)  # its predictor is package data: no SYMNAV_CHECKPOINTS needed
    assert gain.returncode == 0 and gain.stdout.startswith("frontier-gain on procedural:small:0"), gain.stderr
