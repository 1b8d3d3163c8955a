"""Policy checkpoints without pickle: ``model.safetensors`` (the weights) + ``config.json`` (what they are).

``config.json`` holds the format tag, the policy name, the ``NetConfig`` as a dict, the caller's metadata
(``extra``: step counts, training config, ...) and the SHA-256 of the weights file. Both files are written
atomically, weights first: the config is the commit point, and its hash makes a weights file from another
save (or a truncated or corrupt one) fail to load instead of loading silently.
"""

from __future__ import annotations

import json
from pathlib import Path

from safetensors import SafetensorError
from safetensors.torch import load_file, save_file

from symnav.errors import SymnavError
from symnav.io import atomic_write, atomic_write_json, ensure_writable_dir, sha256_file
from symnav.policy.networks import POLICY_NAMES, GlobalPolicyNet, NetConfig, build_global_policy

FORMAT = "symnav-policy/1"
WEIGHTS = "model.safetensors"
CONFIG = "config.json"


def save_policy(directory: str | Path, model: GlobalPolicyNet, cfg: NetConfig, extra: dict | None = None) -> Path:
    """Write ``model`` (built with ``cfg``) and ``extra`` (JSON-serialisable) into ``directory``."""
    if cfg != model.cfg:
        raise SymnavError(f"save_policy got a config that is not the one policy '{model.name}' was built with; "
                          f"pass model.cfg.")
    extra = {} if extra is None else extra
    try:
        json.dumps(extra)
    except (TypeError, ValueError) as exc:
        raise SymnavError(f"checkpoint metadata is not JSON-serialisable ({exc}); pass plain numbers, strings, "
                          f"lists and dicts.") from None
    directory = ensure_writable_dir(directory)
    tensors = {key: value.detach().to("cpu").contiguous() for key, value in model.state_dict().items()}
    weights = atomic_write(directory / WEIGHTS, lambda tmp: save_file(tensors, str(tmp), metadata={"format": FORMAT}))
    config = {"format": FORMAT, "policy": model.name, "config": cfg.to_dict(), "extra": extra,
              "weights_sha256": sha256_file(weights)}
    atomic_write_json(directory / CONFIG, config)
    return directory


def _read_config(directory: Path) -> dict:
    if not directory.is_dir():
        what = "is a file, not a folder" if directory.exists() else "does not exist"
        raise SymnavError(f"checkpoint folder '{directory}' {what}; give the folder of a policy (model.safetensors "
                          "+ config.json), e.g. a training run's policy/ folder.")
    path = directory / CONFIG
    try:
        config = json.loads(path.read_text())
    except FileNotFoundError:
        raise SymnavError(f"checkpoint '{directory}' has no {CONFIG}; pass a folder written by save_policy.") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise SymnavError(f"checkpoint config '{path}' does not parse ({exc}); save the checkpoint again.") from None
    if not isinstance(config, dict) or config.get("format") != FORMAT:
        raise SymnavError(f"checkpoint config '{path}' is not a {FORMAT} file; pass a folder written by "
                          f"save_policy.")
    missing = {"policy", "config", "extra", "weights_sha256"} - set(config)
    if missing:
        raise SymnavError(f"checkpoint config '{path}' lacks {sorted(missing)}; save the checkpoint again.")
    if config["policy"] not in POLICY_NAMES:
        raise SymnavError(f"checkpoint '{directory}' holds an unknown policy '{config['policy']}'; use one of "
                          f"{POLICY_NAMES}.")
    return config


def load_policy(directory: str | Path, expected_name: str | None = None) -> tuple[GlobalPolicyNet, NetConfig, dict]:
    """Load ``(model, cfg, meta)`` from ``directory``; ``meta`` is the ``extra`` dict given to ``save_policy``.

    ``expected_name``: refuse a checkpoint of another policy. Every problem is one SymnavError sentence.
    """
    directory = Path(directory)
    config = _read_config(directory)
    name = config["policy"]
    if expected_name is not None and name != expected_name:
        raise SymnavError(f"checkpoint '{directory}' holds a '{name}' policy, not '{expected_name}'; load it as "
                          f"policy '{name}' or choose another checkpoint.")
    cfg = NetConfig.from_dict(config["config"])
    weights = directory / WEIGHTS
    if not weights.is_file():
        raise SymnavError(f"checkpoint '{directory}' has no {WEIGHTS}; save the checkpoint again.")
    if sha256_file(weights) != config["weights_sha256"]:
        raise SymnavError(f"checkpoint weights '{weights}' do not match {CONFIG} (truncated, corrupt or from "
                          f"another save); save the checkpoint again.")
    try:
        state = load_file(str(weights))
    except (SafetensorError, OSError) as exc:
        raise SymnavError(f"checkpoint weights '{weights}' do not load ({exc}); save the checkpoint again.") from None
    model = build_global_policy(name, cfg)
    try:
        model.load_state_dict(state, strict=True)
    except RuntimeError as exc:
        detail = str(exc).splitlines()[-1].strip()
        raise SymnavError(f"checkpoint weights '{weights}' do not fit a '{name}' network with its config "
                          f"({detail}); save the checkpoint again.") from None
    return model, cfg, config["extra"]


def weights_digest(directory: str | Path) -> str:
    """The SHA-256 of a checkpoint's weights as its config records it (``load_policy`` checks the two agree)."""
    return _read_config(Path(directory))["weights_sha256"]

