"""Scene specs and episode splits: the names by which every later stage asks for worlds (architecture.md, "World").

A scene spec names one floor: ``procedural:small:SEED``, ``procedural:large:SEED``, ``mp3d:<floor>``,
``s3dis:<floor>`` or ``rosmap:PATH.yaml``. A split names a committed episode list,
``symnav/world/splits/<domain>/<split>.json`` (written by ``python -m symnav.world.make_splits``). A scene spec
given where episodes are wanted is a split of one episode whose start is drawn with a seed derived from the spec
(:func:`stable_seed`, the same in every process).
"""

from __future__ import annotations

import hashlib
import json
from functools import lru_cache
from importlib import resources

import numpy as np

from symnav.errors import SymnavError, did_you_mean
from symnav.world.gibson import DATASETS, load_floor
from symnav.world.procedural import PRESETS, generate_scene
from symnav.world.rosmap import load_rosmap
from symnav.world.scene import Episode, Scene

SPLITS = (
    "procedural-small/train",
    "procedural-small/val",
    "procedural-small/test",
    "procedural-large/val",
    "procedural-large/test",
    "mp3d/train",
    "mp3d/val",
    "mp3d/test",
    "s3dis/all",
)
SCENE_KINDS = ("procedural", *DATASETS, "rosmap")
_FORMS = (
    f"procedural:<{'|'.join(PRESETS)}>:SEED, mp3d:<floor>, s3dis:<floor>, rosmap:PATH.yaml, or a split "
    f"({', '.join(SPLITS)})"
)


def stable_seed(text: str) -> int:
    """A 64-bit seed from ``text`` that is the same in every process (unlike ``hash``)."""
    return int.from_bytes(hashlib.sha256(text.encode()).digest()[:8], "little")


@lru_cache(maxsize=32)
def load_scene(spec: str) -> Scene:
    """The scene a spec names (cached per process: later calls with the same spec return the same object)."""
    kind, _, rest = spec.partition(":")
    if kind == "procedural":
        preset, _, seed = rest.partition(":")
        if preset not in PRESETS or not seed.isdigit():
            raise SymnavError(
                f"scene spec '{spec}'{did_you_mean(preset, PRESETS)} is not procedural:<{'|'.join(PRESETS)}>:SEED "
                "with a whole-number SEED, e.g. procedural:small:0."
            )
        return generate_scene(PRESETS[preset], int(seed))
    if kind in DATASETS and rest:
        return load_floor(spec)
    if kind == "rosmap" and rest:
        return load_rosmap(rest)
    if spec in SPLITS:
        raise SymnavError(f"'{spec}' is a split of many scenes, not one; read it with episodes('{spec}').")
    hint = did_you_mean(spec, SPLITS) if "/" in spec else did_you_mean(kind, SCENE_KINDS)
    raise SymnavError(f"scene spec '{spec}' names nothing{hint}; use {_FORMS}.")


def read_split(name: str) -> dict:
    """The committed split file ``splits/<name>.json``: ``{"spec", "seed", "episodes": [...], ...}``."""
    return json.loads(resources.files("symnav.world").joinpath(f"splits/{name}.json").read_text())


def episodes(spec: str) -> list[Episode]:
    """The episodes of a split, or the one episode of a scene spec (its start fixed by the spec)."""
    if spec in SPLITS:
        return [Episode.from_json(e) for e in read_split(spec)["episodes"]]
    scene = load_scene(spec)
    return [Episode(scene=spec, start=scene.sample_start(np.random.default_rng(stable_seed(spec))))]
