"""The training output folder: the run's identity, and checkpoints that a killed run resumes from.

Layout of ``--out`` (docs/design.md, "Training": safetensors plus JSON, no pickle)::

    run.json                       what defines the run (policy, network config, env, PPO, envs, seed, ranks)
    checkpoints/episode-000012/    the latest checkpoint, after 12 episode rounds
        model.safetensors          the network's weights  } as symnav.policy.checkpoint.save_policy writes them,
        config.json                its name and config    } so the folder also serves as a --checkpoint
        optimizer.safetensors      the optimiser's per-parameter tensors (Adam moments, step)
        optimizer.json             its hyper-parameters and any non-tensor state
        state.json                 counters, the learning curve so far, the next episode round's seeds
    tb/                            TensorBoard logs
    curve.csv, policy/             at the end: the learning curve and the weights-only export

A checkpoint is written into a hidden temporary folder and renamed into place in one step, then the older ones
are removed, so a kill at any moment leaves at least one complete checkpoint and never a half-written one;
:func:`latest_checkpoint` ignores the hidden leftovers and the next save removes them.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import tempfile
from dataclasses import asdict, dataclass, field
from pathlib import Path

import torch
from safetensors import SafetensorError
from safetensors.torch import load_file, save_file

from symnav.errors import SymnavError
from symnav.io import atomic_write_json
from symnav.policy.checkpoint import load_policy, save_policy
from symnav.policy.networks import GlobalPolicyNet

RUN_FILE = "run.json"
CHECKPOINTS = "checkpoints"
_NAME = re.compile(r"episode-(\d{6,})")


@dataclass
class TrainingState:
    """The counters and history of a run at an episode boundary."""

    episode: int = 0  # episode rounds completed (every environment of every rank)
    updates: int = 0  # PPO updates done
    steps: int = 0  # low-level environment steps, all ranks together
    wall_s: float = 0.0  # training wall time, summed over resumed segments
    curve: list[list[float]] = field(default_factory=list)  # rows [steps, mean episode area m2, wall_s]


@dataclass
class Checkpoint:
    """Everything a run resumes from, as plain tensors and JSON values (what rank 0 broadcasts)."""

    model: dict[str, torch.Tensor]
    optimizer: dict
    state: TrainingState
    seeds: list[dict]  # per rank, the seeds of the next episode (see loop.episode_seeds)


def check_run_folder(out: Path, identity: dict) -> None:
    """Make ``out`` the folder of the run ``identity``: new, or already holding this very run."""
    identity = json.loads(json.dumps(identity))
    run_file = out / RUN_FILE
    if run_file.exists():
        differences = _differences(json.loads(run_file.read_text()), identity)
        if differences:
            key, (theirs, ours) = next(iter(differences.items()))
            raise SymnavError(
                f"output folder '{out}' holds a different run ({key}: {theirs!r} there, {ours!r} here); "
                "choose a new output folder, or that run's own settings to resume it."
            )
        return
    if out.exists() and any(out.iterdir()):
        raise SymnavError(
            f"output folder '{out}' is not empty and holds no symnav training run; choose a new or empty output folder."
        )
    out.mkdir(parents=True, exist_ok=True)
    atomic_write_json(run_file, identity)


def _differences(a: object, b: object, prefix: str = "") -> dict[str, tuple]:
    if isinstance(a, dict) and isinstance(b, dict):
        diffs = {}
        for key in sorted(set(a) | set(b), key=str):
            diffs |= _differences(a.get(key), b.get(key), f"{prefix}.{key}" if prefix else str(key))
        return diffs
    return {} if a == b else {prefix: (a, b)}


def latest_checkpoint(out: Path) -> Path | None:
    """The complete checkpoint folder with the most episodes, or None."""
    found = [
        (int(m.group(1)), p) for p in (out / CHECKPOINTS).glob("episode-*") if (m := _NAME.fullmatch(p.name))
    ]
    return max(found)[1] if found else None


def save_checkpoint(out: Path, model: GlobalPolicyNet, ckpt: Checkpoint) -> Path:
    """Write ``ckpt`` (whose weights are ``model``'s) as ``checkpoints/episode-NNNNNN`` atomically, then
    remove every other checkpoint."""
    folder = out / CHECKPOINTS
    folder.mkdir(parents=True, exist_ok=True)
    final = folder / f"episode-{ckpt.state.episode:06d}"
    tmp = Path(tempfile.mkdtemp(dir=folder, prefix=".tmp-"))
    try:
        save_policy(tmp, model, model.cfg, {"steps": ckpt.state.steps})
        tensors, meta = split_optimizer(ckpt.optimizer)
        save_file(tensors, tmp / "optimizer.safetensors")
        _write_json(tmp / "optimizer.json", meta)
        _write_json(tmp / "state.json", {"state": asdict(ckpt.state), "seeds": ckpt.seeds})
        os.replace(tmp, final)
    finally:
        if tmp.exists():
            shutil.rmtree(tmp)
    for other in folder.iterdir():
        if other != final:
            shutil.rmtree(other)
    return final


def load_checkpoint(path: Path, policy: str) -> Checkpoint:
    """Read a checkpoint folder of network ``policy`` written by :func:`save_checkpoint`."""
    model = load_policy(path, expected_name=policy)[0]
    try:
        saved = json.loads((path / "state.json").read_text())
        return Checkpoint(
            model=model.state_dict(),
            optimizer=join_optimizer(
                load_file(path / "optimizer.safetensors"), json.loads((path / "optimizer.json").read_text())
            ),
            state=TrainingState(**saved["state"]),
            seeds=saved["seeds"],
        )
    except (OSError, ValueError, KeyError, TypeError, SafetensorError) as exc:
        raise SymnavError(
            f"checkpoint '{path}' cannot be read ({exc}); delete that folder to resume from the start."
        ) from None


def split_optimizer(state_dict: dict) -> tuple[dict[str, torch.Tensor], dict]:
    """An optimiser's ``state_dict`` as tensors named ``<param>.<key>`` plus JSON for everything else."""
    tensors, scalars = {}, {}
    for pid, entry in state_dict["state"].items():
        for key, value in entry.items():
            if torch.is_tensor(value):
                tensors[f"{pid}.{key}"] = value.detach().cpu().contiguous()
            else:
                scalars.setdefault(str(pid), {})[key] = value
    return tensors, {"param_groups": state_dict["param_groups"], "scalars": scalars}


def join_optimizer(tensors: dict[str, torch.Tensor], meta: dict) -> dict:
    state: dict[int, dict] = {}
    for name, value in tensors.items():
        pid, key = name.split(".", 1)
        state.setdefault(int(pid), {})[key] = value
    for pid, entries in meta["scalars"].items():
        state.setdefault(int(pid), {}).update(entries)
    return {"state": state, "param_groups": meta["param_groups"]}


def _write_json(path: Path, obj: object) -> None:
    path.write_text(json.dumps(obj, indent=1) + "\n")
