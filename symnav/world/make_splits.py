"""Write the committed episode splits and the real floors' exclusions: ``python -m symnav.world.make_splits``.

Procedural splits (no download): ``procedural-small/train`` (500 scenes, one start each), ``val`` (20) and
``test`` (50), on disjoint scene seeds; ``procedural-large/test`` (50) and ``procedural-large/val`` (20, on seeds
disjoint from the test's). Real splits (fetches the data first):
``exclusions.json`` (every floor's statistics and exclusion, :func:`symnav.world.gibson.assess_floor`), then
``mp3d/{train,val,test}`` split by house with a seeded shuffle (13 test houses, 8 val, the rest train; val 20
episodes and test 50 spread round-robin over the floors, train 5 starts a floor) and ``s3dis/all`` (5 starts on
each usable S3DIS floor). Starts are drawn uniformly on the navigable area (``Scene.sample_start``).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from tqdm import tqdm

from symnav.io import atomic_write_json
from symnav.world import gibson
from symnav.world.procedural import generate_scene
from symnav.world.scene import Episode, Scene
from symnav.world.specs import stable_seed

SPLITS_DIR = Path(__file__).parent / "splits"
PROCEDURAL_SMALL = {"train": 500, "val": 20, "test": 50}
PROCEDURAL_LARGE_TEST = 50
PROCEDURAL_LARGE_VAL = 20  # added after the test split: its own stream, seeds disjoint from the test's
MP3D_HOUSES = {"test": 13, "val": 8}  # the rest are train
MP3D_EPISODES = {"val": 20, "test": 50}
MP3D_TRAIN_STARTS_PER_FLOOR = 5
S3DIS_STARTS_PER_FLOOR = 5


def _rng(seed: int, split: str) -> np.random.Generator:
    return np.random.default_rng([seed, stable_seed(split) % 2**32])


def _write(split: str, seed: int, eps: list[Episode], **extra: object) -> None:
    path = SPLITS_DIR / f"{split}.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_json(path, {"spec": split, "seed": seed, **extra, "episodes": [e.to_json() for e in eps]})
    print(f"{split}: {len(eps)} episodes")


def procedural_splits(seed: int) -> None:
    rng = _rng(seed, "procedural-small")
    seeds = rng.choice(10**6, size=sum(PROCEDURAL_SMALL.values()), replace=False)
    bounds = np.cumsum([0, *PROCEDURAL_SMALL.values()])
    for (split, _), lo, hi in zip(PROCEDURAL_SMALL.items(), bounds[:-1], bounds[1:], strict=True):
        name = f"procedural-small/{split}"
        split_rng = _rng(seed, name)
        eps = [Episode(f"procedural:small:{s}", generate_scene("small", int(s)).sample_start(split_rng))
               for s in tqdm(seeds[lo:hi], desc=name, leave=False)]
        _write(name, seed, eps)
    name = "procedural-large/test"
    split_rng = _rng(seed, name)
    test_seeds = split_rng.choice(10**6, size=PROCEDURAL_LARGE_TEST, replace=False)
    eps = [Episode(f"procedural:large:{s}", generate_scene("large", int(s)).sample_start(split_rng))
           for s in tqdm(test_seeds, desc=name, leave=False)]
    _write(name, seed, eps)
    name = "procedural-large/val"
    split_rng = _rng(seed, name)
    candidates = split_rng.choice(10**6, size=PROCEDURAL_LARGE_VAL + PROCEDURAL_LARGE_TEST, replace=False)
    val_seeds = [s for s in candidates if s not in set(test_seeds)][:PROCEDURAL_LARGE_VAL]
    eps = [Episode(f"procedural:large:{s}", generate_scene("large", int(s)).sample_start(split_rng))
           for s in tqdm(val_seeds, desc=name, leave=False)]
    _write(name, seed, eps)


def exclusions(cache: Path | None) -> dict[str, gibson.FloorReport]:
    """Assess every real floor and write ``splits/exclusions.json``."""
    gibson.fetch(cache)
    floors = gibson.sdist_floors(gibson.download_sdist(cache or gibson.cache_dir()))
    reports = {}
    for spec, (png, meta) in tqdm(floors.items(), desc="assessing floors"):
        obstacle, _ = gibson.read_npz(gibson.floor_path(spec, cache))
        probe, _ = gibson.convert_floor(png, meta, gibson.LEAK_PROBE_SEAL_M)
        reports[spec] = gibson.assess_floor(obstacle, probe)
    rules = {"geometry_grey_below": gibson.GEOMETRY_GREY, "seal_m": gibson.SEAL_M, "tiny_m2": gibson.TINY_M2,
             "leak_probe_seal_m": gibson.LEAK_PROBE_SEAL_M, "leak_growth": gibson.LEAK_GROWTH,
             "min_largest_fraction": gibson.MIN_LARGEST_FRACTION}
    atomic_write_json(SPLITS_DIR / "exclusions.json", {
        "source": gibson.SDIST_REQUIREMENT, "sha256": gibson.SDIST_SHA256, "rules": rules,
        "floors": {spec: {"navigable_m2": r.navigable_m2, "largest_fraction": r.largest_fraction,
                          "probe_m2": r.probe_m2, "excluded": r.excluded} for spec, r in reports.items()},
    })
    excluded = [r.excluded for r in reports.values() if r.excluded]
    print(f"exclusions: {len(excluded)} of {len(reports)} floors "
          f"({', '.join(f'{k} {excluded.count(k)}' for k in sorted(set(excluded)))})")
    return reports


def _starts(scene: Scene, n: int, rng: np.random.Generator) -> list[Episode]:
    return [Episode(scene.name, scene.sample_start(rng)) for _ in range(n)]


def _spread(floors: list[str], n: int, rng: np.random.Generator, cache: Path | None) -> list[Episode]:
    """``n`` episodes round-robin over ``floors`` in a shuffled order."""
    order = [floors[int(k)] for k in rng.permutation(len(floors))]
    scenes = {spec: gibson.load_floor(spec, cache) for spec in order[:n]}
    return [_starts(scenes[order[k % len(order)]], 1, rng)[0] for k in range(n)]


def real_splits(seed: int, cache: Path | None) -> None:
    reports = exclusions(cache)
    gibson.catalogue.cache_clear()
    usable = sorted(spec for spec, r in reports.items() if r.excluded is None)
    mp3d = [spec for spec in usable if spec.startswith("mp3d:")]
    houses = sorted({gibson.house_of(spec) for spec in mp3d}, key=lambda h: int(h.split("house")[1]))
    shuffled = [houses[int(k)] for k in _rng(seed, "mp3d").permutation(len(houses))]
    n_test, n_val = MP3D_HOUSES["test"], MP3D_HOUSES["val"]
    assigned = {"test": shuffled[:n_test], "val": shuffled[n_test : n_test + n_val],
                "train": shuffled[n_test + n_val :]}
    for split, split_houses in assigned.items():
        name = f"mp3d/{split}"
        rng = _rng(seed, name)
        floors = [spec for spec in mp3d if gibson.house_of(spec) in split_houses]
        if split == "train":
            eps = [e for spec in floors for e in _starts(gibson.load_floor(spec, cache), MP3D_TRAIN_STARTS_PER_FLOOR,
                                                            rng)]
        else:
            eps = _spread(floors, MP3D_EPISODES[split], rng, cache)
        _write(name, seed, eps, houses=sorted(split_houses, key=lambda h: int(h.split("house")[1])))
    rng = _rng(seed, "s3dis/all")
    s3dis = [spec for spec in usable if spec.startswith("s3dis:")]
    _write("s3dis/all", seed, [e for spec in s3dis for e in _starts(gibson.load_floor(spec, cache),
                                                                    S3DIS_STARTS_PER_FLOOR, rng)])


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--only", choices=("procedural", "real"), help="write only these splits")
    parser.add_argument("--cache", type=Path, help="data cache (default $SYMNAV_CACHE or ~/.cache/symnav)")
    args = parser.parse_args(argv)
    if args.only != "real":
        procedural_splits(args.seed)
    if args.only != "procedural":
        real_splits(args.seed, args.cache)


if __name__ == "__main__":
    main()
