"""The benchmarks' one timer (``symnav bench`` and each stage's ``bench.py``; docs/design.md, "Performance")."""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable, Iterable


def call_seconds(calls: Iterable[Callable[[], object]]) -> list[float]:
    """The wall time of each call, timed alone (``functools.partial`` binds a call's inputs)."""
    times = []
    for call in calls:
        start = time.perf_counter()
        call()
        times.append(time.perf_counter() - start)
    return times


def median_seconds(calls: Iterable[Callable[[], object]]) -> float:
    """The median of :func:`call_seconds`."""
    return statistics.median(call_seconds(calls))
