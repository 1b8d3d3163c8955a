"""The coverage ratio: the area seen over the floor's seeable area, which the ANS paper reports beside the area in
m2 (docs/design.md, "Coverage ratio").

A floor's seeable area is every cell the sensor could see from some navigable position
(:func:`symnav.sim.seen.seeable_mask`: a full turn of 2-D rays from the navigable cells' centres on a 0.25 m
lattice, each seeing the floor from the camera's nearest floor row out to the vision range and the first wall it
hits). It depends only on the ground-truth grid and the sensor, so it is computed once per floor and kept in the
data cache, ``$SYMNAV_CACHE/seeable-v1/<sensor>/<grid digest>.json`` (``~/.cache/symnav`` without the variable):
a few seconds for a whole test split the first time, a file read after. Records written before the ratio existed
get it here from their scene's name, without running an episode again.
"""

from __future__ import annotations

import hashlib
import json
from functools import lru_cache

import numpy as np

from symnav.io import atomic_write_json
from symnav.sim import SimConfig
from symnav.sim.seen import seeable_mask
from symnav.world import load_scene
from symnav.world.gibson import cache_dir
from symnav.world.scene import Scene

VERSION = 1  # part of the cache folder's name: a change of the computation computes afresh
LATTICE_M = 0.25
RAYS = 360


def seeable_m2(scene: Scene, sim: SimConfig) -> float:
    """The seeable area of ``scene`` (m2) for the sensor of ``sim`` (module docstring), from the cache if there."""
    near, far = sim.camera.nearest_floor_m, sim.vision_range_m
    grid = hashlib.sha256(np.packbits(scene.obstacle).tobytes() + repr((scene.shape, scene.res)).encode())
    path = (cache_dir() / f"seeable-v{VERSION}" / f"near{near:.4f}-range{far:.4f}-lattice{LATTICE_M}-rays{RAYS}"
            / f"{grid.hexdigest()[:20]}.json")
    if path.is_file():
        return float(json.loads(path.read_text())["seeable_m2"])
    area = float(seeable_mask(scene, near, far, LATTICE_M, RAYS).sum()) * scene.res**2
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_json(path, {"scene": scene.name, "seeable_m2": area})
    return area


def _fields(seeable: float, final_area_m2: float) -> dict:
    return {"seeable_m2": round(seeable, 4), "final_coverage": round(final_area_m2 / seeable, 6)}


def coverage_fields(scene: Scene, final_area_m2: float, sim: SimConfig) -> dict:
    """An episode record's ``seeable_m2`` and ``final_coverage`` (area seen at T over the seeable area)."""
    return _fields(seeable_m2(scene, sim), final_area_m2)


def with_coverage(records: list[dict], sim: SimConfig) -> list[dict]:
    """``records`` (episode records of one evaluation), each with its coverage fields; those that lack them (written
    before the ratio existed) get them from their scene, loaded once per floor."""
    seeable = lru_cache(maxsize=None)(lambda name: seeable_m2(load_scene(name), sim))
    return [r if "final_coverage" in r else {**r, **_fields(seeable(r["scene"]), r["final_area_m2"])}
            for r in records]
