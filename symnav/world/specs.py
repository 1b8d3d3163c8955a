"""Scene specs and episode splits: the names by which every later stage asks for worlds (architecture.md, "World").

A scene spec names one floor: ``procedural:small:SEED``, ``procedural:large:SEED``, ``mp3d:<floor>``,
``s3dis:<floor>`` or ``rosmap:PATH.yaml``, each prefix a kind of :data:`SCENE_KINDS` (:class:`SceneKind`). A
split names a committed episode list,
``symnav/world/splits/<domain>/<split>.json`` (written by ``python -m symnav.world.make_splits``). A scene spec
given where episodes are wanted is a split of one episode whose start is drawn with a seed derived from the spec
(:func:`stable_seed`, the same in every process), or for a ROS map from the map itself (:func:`start_seed`, the
kind's ``start_key``).
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Callable
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources
from types import MappingProxyType

import numpy as np

from symnav.errors import SymnavError, did_you_mean
from symnav.world.gibson import DATASETS, catalogue, load_floor
from symnav.world.procedural import PRESETS, generate_scene
from symnav.world.rosmap import load_rosmap
from symnav.world.rosmap import start_key as rosmap_start_key
from symnav.world.scene import Episode, Scene


@dataclass(frozen=True)
class SceneKind:
    """A kind of scene spec, ``<kind>:<rest>``, as :data:`SCENE_KINDS` holds it: ``form``, how its specs are
    written (for messages); ``parse(rest)``, the arguments of ``load`` (SymnavError naming the form for a bad
    ``rest``); ``load(*arguments)``, the scene; ``names()``, the specs it offers (its floors; none where any
    argument goes); ``splits``, its committed episode splits (``symnav/world/splits/<split>.json``);
    ``start_key(spec, scene)``, the text whose :func:`stable_seed` draws the start of a spec's one episode (the
    spec itself by default)."""

    form: str
    parse: Callable[[str], tuple]
    load: Callable[..., Scene]
    names: Callable[[], list[str]] = list
    splits: tuple[str, ...] = ()
    start_key: Callable[[str, Scene], str] = lambda spec, scene: spec


def _procedural_arguments(rest: str) -> tuple:
    preset, _, seed = rest.partition(":")
    if preset not in PRESETS or not seed.isdigit():
        raise SymnavError(
            f"scene spec 'procedural:{rest}'{did_you_mean(preset, PRESETS)} is not "
            f"procedural:<{'|'.join(PRESETS)}>:SEED with a whole-number SEED, e.g. procedural:small:0."
        )
    return PRESETS[preset], int(seed)


def _floor_kind(dataset: str, splits: tuple[str, ...]) -> SceneKind:
    def names() -> list[str]:
        return [spec for spec in catalogue()["floors"] if spec.startswith(f"{dataset}:")]

    return SceneKind(f"{dataset}:<floor>", lambda rest: (f"{dataset}:{rest}",), load_floor, names, splits)


# The scene kinds, by the spec's prefix; a kind joins by one line here or, from outside the package, one call of
# register_scene_kind.
_KINDS: dict[str, SceneKind] = {
    "procedural": SceneKind(f"procedural:<{'|'.join(PRESETS)}>:SEED", _procedural_arguments, generate_scene,
                            splits=("procedural-small/train", "procedural-small/val", "procedural-small/test",
                                    "procedural-large/val", "procedural-large/test")),
    DATASETS[0]: _floor_kind(DATASETS[0], ("mp3d/train", "mp3d/val", "mp3d/test")),
    DATASETS[1]: _floor_kind(DATASETS[1], ("s3dis/all",)),
    "rosmap": SceneKind("rosmap:PATH.yaml", lambda rest: (rest,), load_rosmap, start_key=rosmap_start_key),
}
SCENE_KINDS = MappingProxyType(_KINDS)
SPLITS = tuple(split for kind in _KINDS.values() for split in kind.splits)


def register_scene_kind(name: str, kind: SceneKind) -> None:
    """Make specs ``<name>:<rest>`` load through ``kind`` (its splits must be the committed ones: none)."""
    if not name.isidentifier() or name in _KINDS:
        raise SymnavError(f"scene kind '{name}' is not a plain name or is taken; register another name.")
    if kind.splits:
        raise SymnavError(f"scene kind '{name}' declares splits {list(kind.splits)}; a registered kind's "
                          "episodes are its scene specs (splits are the committed files of symnav/world/splits).")
    _KINDS[name] = kind


def _forms() -> str:
    return ", ".join(kind.form for kind in _KINDS.values()) + f", or a split ({', '.join(SPLITS)})"


def stable_seed(text: str) -> int:
    """A 64-bit seed from ``text`` that is the same in every process (unlike ``hash``)."""
    return int.from_bytes(hashlib.sha256(text.encode()).digest()[:8], "little")


@lru_cache(maxsize=32)
def load_scene(spec: str) -> Scene:
    """The scene a spec names (cached per process: later calls with the same spec return the same object)."""
    kind, _, rest = spec.partition(":")
    if kind in _KINDS and rest:
        source = _KINDS[kind]
        return source.load(*source.parse(rest))
    if spec in SPLITS:
        raise SymnavError(f"'{spec}' is a split of many scenes, not one; read it with episodes('{spec}').")
    hint = did_you_mean(spec, SPLITS) if "/" in spec else did_you_mean(kind, SCENE_KINDS)
    raise SymnavError(f"scene spec '{spec}' names nothing{hint}; use {_forms()}.")


def read_split(name: str) -> dict:
    """The committed split file ``splits/<name>.json``: ``{"spec", "seed", "episodes": [...], ...}``."""
    return json.loads(resources.files("symnav.world").joinpath(f"splits/{name}.json").read_text())


def episodes(spec: str) -> list[Episode]:
    """The episodes of a split, or the one episode of a scene spec (its start fixed by the spec)."""
    if spec in SPLITS:
        return [Episode.from_json(e) for e in read_split(spec)["episodes"]]
    scene = load_scene(spec)
    return [Episode(scene=spec, start=scene.sample_start(np.random.default_rng(start_seed(spec, scene))))]


def start_seed(spec: str, scene: Scene) -> int:
    """The seed of a single-scene spec's start: of its kind's ``start_key`` (the spec itself; a ROS map's grid)."""
    return stable_seed(_KINDS[spec.partition(":")[0]].start_key(spec, scene))
