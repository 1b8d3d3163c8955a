"""The gain predictors: encoder-decoders from the agent's map to the unseen-floor label or the exact gain, and the
gain source that scores the explorer's frontier cells with one (docs/training.md, "Gain predictor").

Input: the agent's map coarsened by ``factor`` (8: 40 cm cells), two planes: the fraction of each coarse cell that
is obstacle and that is explored. Output, by the predictor's ``target``: the logit of the fraction of each coarse
cell that is unseen floor (``visible`` or ``free``: :func:`~symnav.policy.unseen.unseen_label`, box-summed into the
gain), or (``cast``) the logit of each coarse cell's exact gain over its largest possible value,
:data:`~symnav.policy.unseen.CAST_M2` (:func:`~symnav.policy.unseen.coarse_cast`), which is the gain itself.

Both architectures are U-Nets of three binomial-blur downsamplings (:class:`~symnav.nn.BlurPool`) and
nearest-neighbour upsamplings with skip connections:

- ``p4-unet``: p4 group convolutions (``P4ConvZ2`` lifting, then ``P4ConvP4``), the orientations max-pooled
  (``GroupPool``) at the end, so that the output rotates with the input, exactly (paper Sec. 3.4: blur pooling
  and zero padding at sizes that obey the exactness rule; the input side is a multiple of 8 coarse cells);
- ``plain-unet``: the same network with planar convolutions of twice the channels (the same parameter count:
  a ``P4ConvP4`` of ``a`` to ``b`` fields has ``36 a b`` weights, a planar one of ``2a`` to ``2b`` channels too).
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import ClassVar, Literal, get_args

import numpy as np
import torch
import torch.nn.functional as F
from safetensors import SafetensorError
from safetensors.torch import load_file, save_file
from torch import nn

from symnav.errors import SymnavError
from symnav.io import atomic_write, atomic_write_json, ensure_writable_dir, sha256_file
from symnav.nn import BlurPool, GroupPool, P4ConvP4, P4ConvZ2
from symnav.planning import Window
from symnav.policy.base import DecisionContext
from symnav.policy.unseen import CAST_M2, coarsen, cut, padded_window

Arch = Literal["p4-unet", "plain-unet"]
Output = Literal["visible", "free", "cast"]  # what a predictor estimates: an unseen-floor label, or the exact gain
LEVELS = 3  # downsamplings: the input side must be a multiple of 2**LEVELS coarse cells


@dataclass(frozen=True)
class PredictorConfig:
    """A predictor's architecture, width and input resolution (stored beside its weights)."""

    arch: Arch = "p4-unet"
    width: int = 8  # fields of the first level (p4), or half the channels (plain)
    factor: int = 8  # map cells per coarse cell (a side): 40 cm
    target: Output = "visible"

    def __post_init__(self) -> None:
        if self.target not in get_args(Output):
            raise SymnavError(f"unknown predictor target '{self.target}'; choose one of: "
                              f"{', '.join(get_args(Output))}.")
        if self.arch not in get_args(Arch):
            raise SymnavError(f"unknown predictor architecture '{self.arch}'; choose one of: "
                              f"{', '.join(get_args(Arch))}.")
        if self.width < 1 or self.factor < 1:
            raise SymnavError(f"predictor width and factor must be positive, got {self.width} and {self.factor}.")


def _conv(arch: Arch, a: int, b: int, kernel: int = 3, first: bool = False, last: bool = False) -> nn.Module:
    """A p4 convolution of ``a`` to ``b`` fields (``first``: lifting the two input planes), or its planar twin of
    ``2a`` to ``2b`` channels (``last``: to the one output plane)."""
    if arch == "plain-unet":
        return nn.Conv2d(2 if first else 2 * a, 1 if last else 2 * b, kernel, padding=kernel // 2)
    return P4ConvZ2(2, b, kernel) if first else P4ConvP4(a, b, kernel)


class GainUNet(nn.Module):
    """The encoder-decoder of :class:`PredictorConfig` (module docstring): (B, 2, N, N) -> (B, 1, N, N) logits."""

    def __init__(self, cfg: PredictorConfig):
        super().__init__()
        self.cfg = cfg
        w, arch = cfg.width, cfg.arch
        widths = [w, 2 * w, 4 * w, 4 * w]
        self.down = nn.ModuleList()
        for level, b in enumerate(widths):
            a = widths[level - 1] if level else 0
            self.down.append(nn.Sequential(_conv(arch, a, b, first=level == 0), nn.ReLU(),
                                           _conv(arch, b, b), nn.ReLU()))
        self.pool = BlurPool(stride=2)
        self.up = nn.ModuleList()
        current = widths[LEVELS]
        for level in reversed(range(LEVELS)):
            b = widths[level - 1] if level else w
            self.up.append(nn.Sequential(_conv(arch, current + widths[level], b), nn.ReLU()))
            current = b
        self.head = _conv(arch, w, 1, kernel=1, last=True)
        self.group_pool = GroupPool("max") if arch == "p4-unet" else nn.Identity()

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        size = x.shape[-1]
        if x.shape[-2] != size or size % 2**LEVELS:
            raise SymnavError(f"a gain predictor needs square inputs whose side is a multiple of {2**LEVELS}, got "
                              f"{tuple(x.shape[-2:])}; pad the map.")
        skips = []
        for level, block in enumerate(self.down):
            x = block(x if level == 0 else self.pool(x))
            skips.append(x)
        x = skips.pop()
        for block in self.up:
            x = block(torch.cat([F.interpolate(x, scale_factor=2, mode="nearest"), skips.pop()], dim=1))
        return self.group_pool(self.head(x))


def coarse_gain(prob: torch.Tensor, radius: int, cell_m2: float) -> torch.Tensor:
    """The gain field (m2) over coarse cells: the sum of the unseen-floor fractions ``prob`` (B, 1, N, N) over the
    (2 radius + 1)-cell square around each cell, times the area of a coarse cell ``cell_m2``."""
    k = 2 * radius + 1
    return F.avg_pool2d(prob, k, stride=1, padding=radius, count_include_pad=True) * (k * k * cell_m2)


def gain_field(cfg: PredictorConfig, fraction: torch.Tensor, radius_m: float, res: float) -> torch.Tensor:
    """The gain field (m2) over coarse cells of a predictor's output ``fraction`` (B, 1, N, N: its probabilities, or
    the targets it learns): a label box-summed, or the cast target scaled back (module docstring)."""
    if cfg.target == "cast":
        return fraction * CAST_M2
    return coarse_gain(fraction, int(round(radius_m / (res * cfg.factor))), (res * cfg.factor) ** 2)


@dataclass(eq=False)
class PredictedGain:
    """The gain from a predictor over the explored area (the explorer's :class:`~symnav.policy.gain.GainSource`):
    the map window of the candidates grown by the gain's radius, padded to a square whose side is a multiple of
    ``factor * 8`` map cells, coarsened, predicted, turned into the gain (a label box-summed; the ``cast`` target
    scaled by :data:`~symnav.policy.unseen.CAST_M2`), and read back at every map cell of the window."""

    model: GainUNet
    privileged: ClassVar[bool] = False

    def gain(self, ctx: DecisionContext, area: Window, radius_m: float, res: float) -> np.ndarray:
        factor = self.model.cfg.factor
        pad = int(math.ceil(radius_m / res))
        grown = padded_window(area, pad)  # not clipped: past the map is unknown
        side = max(grown.i1 - grown.i0, grown.j1 - grown.j0)
        unit = factor * 2**LEVELS
        side = -(-side // unit) * unit
        window = Window(grown.i0, grown.j0, grown.i0 + side, grown.j0 + side)
        planes = np.stack([cut(ctx.obstacle, window), cut(ctx.explored, window)]).astype(np.float32)
        with torch.no_grad():
            logits = self.model(torch.from_numpy(coarsen(planes, factor))[None])
            field_ = gain_field(self.model.cfg, torch.sigmoid(logits), radius_m, res)
        coarse = field_[0, 0].numpy().astype(np.float64)
        rows = (np.arange(area.i0, area.i1) - window.i0) // factor
        cols = (np.arange(area.j0, area.j1) - window.j0) // factor
        return coarse[rows[:, None], cols[None, :]]



PREDICTOR_FORMAT = "symnav-gain-predictor/1"
WEIGHTS, CONFIG = "model.safetensors", "config.json"


def save_predictor(directory: str | Path, model: GainUNet, extra: dict | None = None) -> Path:
    """Write ``model``'s weights (safetensors) and config (JSON, with the weights' SHA-256) into ``directory``."""
    directory = ensure_writable_dir(directory)
    tensors = {key: value.detach().cpu().contiguous() for key, value in model.state_dict().items()}
    weights = atomic_write(directory / WEIGHTS, lambda tmp: save_file(tensors, str(tmp),
                                                                      metadata={"format": PREDICTOR_FORMAT}))
    atomic_write_json(directory / CONFIG, {"format": PREDICTOR_FORMAT, "config": asdict(model.cfg),
                                           "extra": extra or {}, "weights_sha256": sha256_file(weights)})
    return directory


def load_predictor(directory: str | Path) -> tuple[GainUNet, dict]:
    """``(model, extra)`` of a predictor folder written by :func:`save_predictor`; every problem (missing,
    truncated, another kind of file or another architecture's weights) is one SymnavError sentence."""
    directory = Path(directory)
    path = directory / CONFIG
    if not directory.is_dir():
        raise SymnavError(f"predictor folder '{directory}' does not exist; train one with `symnav predictor train` "
                          "or give the folder of one.")
    try:
        meta = json.loads(path.read_text())
    except FileNotFoundError:
        raise SymnavError(f"predictor folder '{directory}' has no {CONFIG}; give a folder written by `symnav "
                          "predictor train`.") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise SymnavError(f"predictor config '{path}' does not parse ({exc}); export the predictor again.") from None
    if not isinstance(meta, dict) or meta.get("format") != PREDICTOR_FORMAT:
        raise SymnavError(f"'{path}' is not a gain predictor's config ({PREDICTOR_FORMAT}); a global policy's "
                          "checkpoint is loaded as that policy's checkpoint, not as a predictor.")
    try:
        cfg = PredictorConfig(**meta["config"])
    except TypeError as exc:
        raise SymnavError(f"predictor config '{path}' does not describe a predictor ({exc}); export it "
                          "again.") from None
    weights = directory / WEIGHTS
    if not weights.is_file() or sha256_file(weights) != meta.get("weights_sha256"):
        raise SymnavError(f"predictor weights '{weights}' are missing or do not match {CONFIG} (truncated, corrupt "
                          "or from another export); export the predictor again.")
    model = GainUNet(cfg)
    try:
        model.load_state_dict(load_file(str(weights)), strict=True)
    except (SafetensorError, RuntimeError) as exc:
        detail = str(exc).splitlines()[-1].strip()
        raise SymnavError(f"predictor weights '{weights}' do not fit a '{cfg.arch}' network with its config "
                          f"({detail}); export the predictor again.") from None
    return model.eval(), meta["extra"]


SHIPPED = Path(__file__).resolve().parents[1] / "data" / "predictor" / "p4-unet"  # the default one, package data


def predictor_folder(predictor: str | Path | None = None) -> Path:
    """The folder of the predictor ``predictor`` names, else of the shipped one; one sentence if there is none."""
    folder = Path(predictor) if predictor is not None else SHIPPED
    if predictor is None and not (folder / CONFIG).is_file():
        raise SymnavError(f"frontier-gain needs a gain predictor and none is shipped at '{folder}'; train one with "
                          "`symnav predictor train` and pass its folder as the explorer's predictor option.")
    return folder


def predictor_digest(predictor: str | Path | None = None) -> str:
    """The SHA-256 of a predictor's weights as its config records it (:func:`load_predictor` checks the two agree)."""
    folder = predictor_folder(predictor)
    try:
        return json.loads((folder / CONFIG).read_text())["weights_sha256"]
    except (OSError, ValueError, KeyError, TypeError):
        load_predictor(folder)  # says what is wrong with the folder, in one sentence
        raise
