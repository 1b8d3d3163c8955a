"""Speed of the World stage (docs/design.md, "Performance"): ``python -m symnav.world.bench`` prints the figures.

Milliseconds per procedural plan (generator alone, and the whole :class:`Scene` with its navigable mask), median
over seeds, and per real floor loaded from the cache when the data is fetched.
"""

from __future__ import annotations

import functools
import json

from symnav.timing import median_seconds
from symnav.world import gibson
from symnav.world.procedural import PRESETS, generate_layout
from symnav.world.scene import Scene


def _median_ms(fn, args) -> float:
    """The median milliseconds of ``fn(a)`` over ``args``."""
    return 1e3 * median_seconds(functools.partial(fn, a) for a in args)


def bench_world(seeds: int = 40) -> dict:
    """Median ms per layout and per scene for each preset, and per cached real floor."""
    figures: dict = {}
    for name, preset in PRESETS.items():
        figures[f"procedural_{name}_layout_ms"] = _median_ms(lambda s, p=preset: generate_layout(p, s), range(seeds))
        figures[f"procedural_{name}_scene_ms"] = _median_ms(
            lambda s, p=preset: Scene("bench", "procedural", generate_layout(p, s).obstacle), range(seeds)
        )
    cached = [f.spec for f in gibson.list_floors() if f.cached][:20]
    if cached:
        figures["real_floor_load_ms"] = _median_ms(gibson.load_floor, cached)
    return figures


if __name__ == "__main__":
    print(json.dumps(bench_world(), indent=1))
