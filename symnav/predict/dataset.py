"""The gain predictor's dataset: decision states of episodes on training floors, each with its unseen-floor label
from the ground truth (docs/training.md, "Gain predictor").

A state is the agent's own map at a global decision, cut to the ``crop`` x ``crop`` map cells centred on the agent
(past the map's edge: unknown), as four binary planes: obstacle, explored, and the label of each target
(:func:`~symnav.policy.unseen.unseen_label`: the true-floor cells not yet seen, carried into the map frame through
the pose estimate; ``visible`` and ``free``), and one coarse plane, ``cast``: the exact gain of each ``cast_factor``
x ``cast_factor`` block (:func:`~symnav.policy.unseen.coarse_cast`, float16 m2, NaN where the block holds no
explored free cell). The binary planes are bit-packed (``numpy.packbits``); both are written in compressed ``.npz``
shards (arrays ``states``, ``cast`` and ``counts``) that hold no Python objects; ``dataset.json`` says what the
dataset is (its format, crop, resolution, the floors and the explorers that visited them) and lists its shards with
the episodes each holds, so that a killed build resumes after its last shard. The visits come from evaluation
episodes (:func:`symnav.eval.evaluate.replay`, run ``seed``) of each explorer of ``visits`` in turn over the
episodes of ``splits``.
"""

from __future__ import annotations

import json
import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from tqdm import tqdm

from symnav.config import from_dict, to_dict
from symnav.errors import SymnavError
from symnav.eval.evaluate import EvalConfig, replay
from symnav.eval.jobs import run_jobs
from symnav.io import atomic_write, atomic_write_bytes, atomic_write_json, ensure_writable_dir
from symnav.planning import NavStatus, Window
from symnav.policy import GlobalPolicy, make_policy
from symnav.policy.base import Cell, DecisionContext
from symnav.policy.unseen import CAST_M2, coarse_cast, coarsen, cut, unseen_label
from symnav.predict.config import CAST, FORMAT, PLANES, DatasetConfig


class StateRecorder(GlobalPolicy):
    """``inner`` unchanged (it is given the ground truth, which the classical explorers ignore), packing the
    dataset's planes and casting its coarse plane at every ``every``-th decision."""

    privileged = True

    def __init__(self, inner: GlobalPolicy, cfg: DatasetConfig):
        self.inner, self.name, self.cfg = inner, inner.name, cfg
        self.states: list[np.ndarray] = []
        self.casts: list[np.ndarray] = []
        self._decisions = 0

    def reset(self, rng: np.random.Generator) -> None:
        self.inner.reset(rng)

    def decide(self, ctx: DecisionContext) -> Cell:
        if self._decisions % self.cfg.every == 0:
            res = self.cfg.agent.mapper.res
            self.states.append(pack_state(ctx, self.cfg.crop, res))
            window = crop_window(ctx.agent_cell, self.cfg.crop)
            self.casts.append(coarse_cast(ctx, window, self.cfg.cast_factor, res).astype(np.float16))
        self._decisions += 1
        return self.inner.decide(ctx)

    def retarget(self, ctx: DecisionContext, status: NavStatus) -> Cell | None:
        return self.inner.retarget(ctx, status)


def crop_window(agent: Cell, crop: int) -> Window:
    """The ``crop`` x ``crop`` map cells centred on the agent's cell (rows/columns ``agent - crop // 2`` on)."""
    i0, j0 = agent[0] - crop // 2, agent[1] - crop // 2
    return Window(i0, j0, i0 + crop, j0 + crop)


def pack_state(ctx: DecisionContext, crop: int, res: float) -> np.ndarray:
    """The planes of a decision (:data:`PLANES`), bit-packed: uint8 (4 crop crop / 8,)."""
    window = crop_window(ctx.agent_cell, crop)
    labels = [unseen_label(ctx, window, target, res) > 0.5 for target in PLANES[2:]]
    planes = [cut(ctx.obstacle, window), cut(ctx.explored, window), *labels]
    return np.packbits(np.stack(planes).astype(bool))


def unpack_states(packed: np.ndarray, crop: int) -> np.ndarray:
    """Bool (N, 4, crop, crop) planes of packed states (N, 4 crop crop / 8)."""
    return np.unpackbits(packed, axis=1).reshape(len(packed), len(PLANES), crop, crop).astype(bool)


def visit(job: tuple[dict, tuple[str, int, str]]) -> tuple[tuple[str, int, str], tuple[np.ndarray, np.ndarray]]:
    """The packed states and cast planes of one episode (split, index, explorer) of run ``cfg.seed``."""
    cfg_dict, (split, index, explorer) = job
    cfg = from_dict(DatasetConfig, cfg_dict)
    recorder = StateRecorder(make_policy(explorer), cfg)
    replay(EvalConfig(policy=explorer, scenes=split, seeds=1, steps=cfg.steps, agent=cfg.agent), cfg.seed, index,
           recorder)
    return (split, index, explorer), (np.stack(recorder.states), np.stack(recorder.casts))


def build(cfg: DatasetConfig, out: str | Path, workers: int = 1, shard: tuple[int, int] = (0, 1),
          progress: bool = True, shard_episodes: int = 25) -> dict:
    """Build (or finish) dataset ``cfg`` in ``out``; with ``shard`` (k, n) only every n-th episode from the k-th
    (:func:`merge` joins the parts). Returns ``dataset.json``'s content."""
    bound = cfg.bound_bytes()
    if bound > cfg.max_gb * 1e9:
        raise SymnavError(f"the dataset could take {bound / 1e9:.2f} GB of packed states, over its bound max_gb = "
                          f"{cfg.max_gb}; raise max_gb, keep fewer decisions (a larger every) or use fewer splits.")
    out = ensure_writable_dir(out)
    identity = {"format": FORMAT, "planes": [*PLANES, CAST], **to_dict(cfg), "shard": list(shard)}
    path = out / "dataset.json"
    if path.exists():
        header = json.loads(path.read_text())
        if _with_defaults(header) != identity:
            raise SymnavError(f"output folder '{out}' holds another dataset (its dataset.json differs); choose "
                              "another output folder or delete that one.")
    else:
        header = {**identity, "shards": []}
        atomic_write_json(path, header)
    done = {tuple(job) for entry in header["shards"] for job in entry["jobs"]}
    k, n = shard
    jobs = [job for job in cfg.jobs()[k::n] if job not in done]
    bar = tqdm(total=len(done) + len(jobs), initial=len(done), disable=not progress, unit="ep", desc="dataset")
    pending: list[tuple[tuple, tuple[np.ndarray, np.ndarray]]] = []
    with bar:
        for job, states in run_jobs(visit, [(to_dict(cfg), job) for job in jobs], workers):
            pending.append((job, states))
            bar.update()
            if len(pending) >= shard_episodes:
                header = _flush(out, header, pending)
                pending = []
        if pending:
            header = _flush(out, header, pending)
    return header


def _with_defaults(header: dict) -> dict:
    """A stored header's identity with the defaults of settings added since it was written."""
    extra = ("format", "planes", "shard", "shards")
    try:
        cfg = to_dict(from_dict(DatasetConfig, {k: v for k, v in header.items() if k not in extra}))
    except SymnavError:
        return header
    return {"format": header.get("format"), "planes": header.get("planes"), **cfg, "shard": header.get("shard")}


def _flush(out: Path, header: dict, pending: list[tuple[tuple, tuple[np.ndarray, np.ndarray]]]) -> dict:
    """Write one shard, then list it (with its episodes) in ``dataset.json``: a kill in between leaves a shard
    that the header does not list, which the next build overwrites."""
    name = f"shard-{len(header['shards']):05d}.npz"
    states = np.concatenate([s for _, (s, _) in pending])
    cast = np.concatenate([c for _, (_, c) in pending])
    counts = np.array([len(s) for _, (s, _) in pending], dtype=np.int64)
    atomic_write(out / name, lambda p: np.savez_compressed(p, states=states, cast=cast, counts=counts))
    entry = {"file": name, "jobs": [list(job) for job, _ in pending], "counts": counts.tolist(),
             "states": int(counts.sum())}
    header = {**header, "shards": [*header["shards"], entry]}
    atomic_write_json(out / "dataset.json", header)
    return header


def merge(out: str | Path, folders: list[str | Path]) -> dict:
    """Join the folders of all N shards of one dataset build into ``out``, as one unsharded build lists them."""
    headers = [json.loads((Path(f) / "dataset.json").read_text()) for f in folders]
    base = {k: v for k, v in headers[0].items() if k not in ("shards", "shard")}
    count = headers[0]["shard"][1]
    if any({k: v for k, v in h.items() if k not in ("shards", "shard")} != base for h in headers):
        raise SymnavError("the folders to merge hold different datasets (their dataset.json differ); merge the "
                          "shards of one build.")
    found = sorted(h["shard"][0] for h in headers)
    if found != list(range(count)):
        raise SymnavError(f"merging needs all {count} shards of the build, once each; got shards {found}.")
    out = ensure_writable_dir(out)
    shards = []
    for folder, h in zip(folders, headers, strict=True):
        for entry in h["shards"]:
            name = f"shard-{len(shards):05d}.npz"
            atomic_write_bytes(out / name, (Path(folder) / entry["file"]).read_bytes())
            shards.append({**entry, "file": name})
    header = {**base, "shard": [0, 1], "shards": shards}
    atomic_write_json(out / "dataset.json", header)
    return header


@dataclass(frozen=True)
class GainDataset:
    """A built dataset in memory: ``states`` packed uint8 (N, 4 crop crop / 8), the ``cast`` planes float16
    (N, crop / cast_factor, crop / cast_factor; None in a dataset built without them) and its header."""

    header: dict
    states: np.ndarray
    cast: np.ndarray | None = None

    @property
    def crop(self) -> int:
        return int(self.header["crop"])

    def by_split(self) -> dict[str, np.ndarray]:
        """The state indices of each split the dataset visited, in build order."""
        splits = [job[0] for entry in self.header["shards"] for job, n in zip(entry["jobs"], entry["counts"],
                                                                              strict=True) for _ in range(n)]
        return {name: np.flatnonzero(np.array(splits) == name) for name in dict.fromkeys(splits)}

    def planes(self, index: np.ndarray) -> np.ndarray:
        """Bool (len(index), 4, crop, crop) planes of the states ``index``."""
        return unpack_states(self.states[index], self.crop)

    def targets(self, index: np.ndarray, target: str, factor: int, planes: np.ndarray | None = None) -> np.ndarray:
        """The float32 targets (len(index), 1, n, n) of a predictor of ``target`` and ``factor`` for the states
        ``index`` (their bit ``planes``, if unpacked already): a label's fraction of each coarse cell, or the cast
        plane over :data:`~symnav.policy.unseen.CAST_M2` (NaN where a block has no target; its block size is
        checked by :func:`load_dataset`)."""
        if target == CAST:
            return np.minimum(self.cast[index].astype(np.float32) / CAST_M2, 1.0)[:, None]
        planes = self.planes(index) if planes is None else planes
        plane = PLANES.index(target)
        return coarsen(planes[:, plane : plane + 1], factor)


def load_dataset(folder: str | Path, target: str | None = None, res: float | None = None,
                 factor: int | None = None) -> GainDataset:
    """The dataset in ``folder``; with ``target``, ``res`` or ``factor`` given, one without that target's label, of
    another map resolution, or (target ``cast``) whose cast plane has blocks of another size is refused."""
    path = Path(folder) / "dataset.json"
    if not path.is_file():
        raise SymnavError(f"'{folder}' holds no gain dataset (no dataset.json); build one with `symnav predictor "
                          "dataset`.")
    header = json.loads(path.read_text())
    if header.get("format") != FORMAT:
        raise SymnavError(f"'{folder}' is not a gain dataset of format {FORMAT} (it says {header.get('format')!r}); "
                          "build it again with this version of symnav.")
    if target is not None and target not in header["planes"]:
        raise SymnavError(f"the dataset '{folder}' has no label of the target '{target}' (its planes: "
                          f"{', '.join(header['planes'])}); build one with this version of symnav.")
    if target == CAST and factor is not None and header["cast_factor"] != factor:
        raise SymnavError(f"the dataset '{folder}' casts blocks of {header['cast_factor']} map cells, not the "
                          f"predictor's factor of {factor}; train with that factor or build a dataset with "
                          f"cast_factor {factor}.")
    map_res = header["agent"]["mapper"]["res"]
    if res is not None and map_res != res:
        raise SymnavError(f"the dataset '{folder}' was built on a map of {map_res} m cells, not {res} m; build one "
                          "with this map resolution.")
    if not header["shards"]:
        raise SymnavError(f"the dataset '{folder}' holds no states yet; run its build to the end first.")
    parts, casts = [], []
    has_cast = CAST in header["planes"]
    for entry in header["shards"]:
        try:
            with np.load(Path(folder) / entry["file"], allow_pickle=False) as data:
                parts.append(data["states"])
                if has_cast:
                    casts.append(data[CAST])
        except (OSError, ValueError, KeyError, zipfile.BadZipFile) as exc:
            raise SymnavError(f"shard '{entry['file']}' of the dataset '{folder}' cannot be read ({exc}); build "
                              "the dataset again.") from None
    states = np.concatenate(parts)
    if states.shape[1] != len(PLANES) * header["crop"] ** 2 // 8:
        raise SymnavError(f"the dataset '{folder}' has states of {states.shape[1]} bytes, not of its crop "
                          f"{header['crop']}; build it again.")
    cast = np.concatenate(casts) if has_cast else None
    if cast is not None and cast.shape != (len(states), *(2 * [header["crop"] // header["cast_factor"]])):
        raise SymnavError(f"the dataset '{folder}' has cast planes of shape {cast.shape[1:]} for {len(cast)} "
                          f"states, not of its {len(states)} states and crop; build it again.")
    return GainDataset(header, states, cast)
