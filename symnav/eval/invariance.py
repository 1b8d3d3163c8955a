"""The paper's invariance analysis of the critic (appendix, Table 3 and Fig. 8; design.md, "Evaluation").

Every state ``s_i`` is rotated about its centre by ``2 pi k / K``, ``k = 0 .. K-1``, by bilinear resampling
(``torch.nn.functional.grid_sample``, zeros outside; ``k K / 4`` quarter turns equal ``torch.rot90`` up to
round-off). Two figures:

- rotation spread: the standard deviation of the critic's value over the ``K`` rotations of a state, averaged
  over the states, ``std = 1/Q sum_i sqrt(1/K sum_k (y_i^k - ybar_i)^2)`` with ``ybar_i = 1/K sum_k y_i^k``.
  The paper's Eq. 5 is not self-consistent (its mean divides by ``K - 1``, its sum runs over ``K + 1`` terms,
  and it has no ``1/K`` under the root); we take the population standard deviation over the ``K`` rotations.
- cosine similarity: ``sim[a, b] = 1/Q sum_i cos(xi(s_i^a), xi(s_i^b))`` with ``xi`` the critic's features before
  its fully connected layers (Eq. 6 normalises by ``Q - 1`` over ``Q`` terms; we take the mean), and the mean
  of the ``K x K`` matrix off its diagonal. Beside it, the mean cosine between the features of two different
  (unrotated) states: features after a ReLU are never negative, so any two states share much of their direction,
  and only similarity over rotations above that baseline is invariance.

The critic of ``fbe-rl`` is the ANS critic and does not read the frontier map, so a states file needs only
``states``.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import torch
import torch.nn.functional as F
from matplotlib.figure import Figure
from safetensors import SafetensorError
from safetensors.torch import load_file

from symnav.errors import SymnavError
from symnav.io import atomic_write, atomic_write_json, ensure_writable_dir
from symnav.policy.checkpoint import load_policy
from symnav.policy.networks import GlobalPolicyNet, build_global_policy

RESULT_JSON = "invariance.json"
HEATMAP_PNG = "cosine_similarity.png"


def rotate_states(states: torch.Tensor, rotations: int) -> torch.Tensor:
    """``(N, C, G, G)`` -> ``(N, K, C, G, G)``: each state rotated by ``2 pi k / K`` about its centre (bilinear)."""
    n, c, h, w = states.shape
    angles = torch.arange(rotations, dtype=torch.float64) * (2 * math.pi / rotations)
    cos, sin, zero = angles.cos(), angles.sin(), torch.zeros(rotations, dtype=torch.float64)
    # affine_grid maps output (x, y) to the input point theta @ (x, y, 1); this theta turns as torch.rot90 does
    theta = torch.stack([torch.stack([cos, -sin, zero], 1), torch.stack([sin, cos, zero], 1)], 1)
    grid = F.affine_grid(theta.to(states), [rotations, c, h, w], align_corners=False)
    batch = states[:, None].expand(n, rotations, c, h, w).reshape(n * rotations, c, h, w)
    rotated = F.grid_sample(batch, grid.repeat(n, 1, 1, 1), mode="bilinear", padding_mode="zeros",
                            align_corners=False)
    return rotated.reshape(n, rotations, c, h, w)


@torch.no_grad()
def critic_rotation_analysis(model: GlobalPolicyNet, states: torch.Tensor, rotations: int = 24,
                             batch_size: int = 32) -> dict:
    """Rotation spread of the critic's value and the cosine-similarity matrix of its features (module doc).

    ``states``: ``(N, 8, G, G)`` on the model's device. Runs in batches of about ``batch_size`` rotated states.
    """
    if rotations < 2:
        raise SymnavError(f"{rotations} rotations are too few to measure a spread; use at least 2 (the paper: 24).")
    model.eval()
    per_chunk = max(1, batch_size // rotations)
    stds, values, upright = [], [], []
    similarity = torch.zeros(rotations, rotations, dtype=torch.float64)
    feature_dim = 0
    for start in range(0, len(states), per_chunk):
        chunk = states[start:start + per_chunk]
        rotated = rotate_states(chunk, rotations).flatten(0, 1)
        value, features = model.critic(rotated)
        value = value.double().cpu().reshape(len(chunk), rotations)
        unit = F.normalize(features.double(), dim=1).cpu().reshape(len(chunk), rotations, -1)
        feature_dim = unit.shape[-1]
        stds.append(value.std(dim=1, correction=0))
        upright.append(unit[:, 0])
        values.append(value)
        similarity += torch.einsum("nkf,nlf->kl", unit, unit)
    similarity /= len(states)
    off_diagonal = similarity[~torch.eye(rotations, dtype=torch.bool)]
    values, upright = torch.cat(values), torch.cat(upright)
    between = (upright @ upright.T)[~torch.eye(len(states), dtype=torch.bool)]
    return {
        "states": len(states),
        "rotations": rotations,
        "rotation_std": torch.cat(stds).mean().item(),
        "rotation_std_definition": "mean over states of the population std (1/K) of the value over K rotations",
        "value_mean": values.mean().item(),
        "value_mean_by_rotation": values.mean(dim=0).tolist(),
        "feature_dim": feature_dim,
        "cosine_similarity": similarity.tolist(),
        "cosine_similarity_mean_off_diagonal": off_diagonal.mean().item(),
        "cosine_similarity_between_states": between.mean().item() if len(between) else float("nan"),
    }


def load_states(path: str | Path, input_size: int) -> torch.Tensor:
    """The ``states`` tensor ``(N, 8, G, G)`` of a safetensors file, as float32; SymnavError if it is not one."""
    path = Path(path)
    if not path.is_file():
        raise SymnavError(f"states file '{path}' does not exist; give a safetensors file of states (symnav states "
                          "makes one).")
    try:
        tensors = load_file(str(path))
    except (SafetensorError, OSError) as exc:
        raise SymnavError(f"states file '{path}' is not a readable safetensors file ({exc}); write it with "
                          f"safetensors.torch.save_file.") from None
    if "states" not in tensors:
        raise SymnavError(f"states file '{path}' has no 'states' tensor (it has {sorted(tensors)}); save the "
                          f"states under the key 'states'.")
    states = tensors["states"]
    expected = (8, input_size, input_size)
    if states.dim() != 4 or tuple(states.shape[1:]) != expected or len(states) == 0 or not states.is_floating_point():
        raise SymnavError(f"states file '{path}' holds 'states' of shape {tuple(states.shape)} and type "
                          f"{states.dtype}; the policy needs float (N, 8, {input_size}, {input_size}) with N >= 1.")
    return states.float()


def save_heatmap(path: Path, similarity: np.ndarray, title: str) -> None:
    """The ``K x K`` cosine-similarity matrix as a PNG heat map (the paper's Fig. 8)."""
    rotations = len(similarity)
    fig = Figure(figsize=(5.2, 4.4), dpi=120)
    ax = fig.add_subplot()
    image = ax.imshow(similarity, vmin=min(0.0, float(similarity.min())), vmax=1.0, cmap="viridis", origin="upper")
    fig.colorbar(image, ax=ax, label="cosine similarity")
    ticks = np.arange(0, rotations, max(1, rotations // 6))
    ax.set_xticks(ticks, [f"{360 * t / rotations:.0f}" for t in ticks])
    ax.set_yticks(ticks, [f"{360 * t / rotations:.0f}" for t in ticks])
    ax.set_xlabel("rotation (degrees)")
    ax.set_ylabel("rotation (degrees)")
    ax.set_title(title, fontsize=10)
    fig.tight_layout()
    atomic_write(path, lambda tmp: fig.savefig(tmp, format="png"))


def run_invariance(policy: str, states: str | Path, out: str | Path, rotations: int = 24,
                   checkpoint: str | Path | None = None, seed: int = 0) -> dict:
    """``symnav invariance``: analyse the critic of ``policy`` (from ``checkpoint``, else freshly initialised
    with ``seed``) on the states file; write ``invariance.json`` and ``cosine_similarity.png`` into ``out``."""
    if checkpoint is None:
        with torch.random.fork_rng():
            torch.manual_seed(seed)
            model = build_global_policy(policy)
    else:
        model, _, _ = load_policy(checkpoint, expected_name=policy)
    out = ensure_writable_dir(out)
    result = critic_rotation_analysis(model, load_states(states, model.cfg.input_size), rotations)
    result = {"policy": policy, "checkpoint": None if checkpoint is None else str(checkpoint),
              "seed": seed if checkpoint is None else None, "states_file": str(states), **result}
    title = (f"{policy}: mean off-diagonal {result['cosine_similarity_mean_off_diagonal']:.2f}, "
             f"value std {result['rotation_std']:.3g}")
    save_heatmap(out / HEATMAP_PNG, np.asarray(result["cosine_similarity"]), title)
    atomic_write_json(out / RESULT_JSON, result)
    return result
