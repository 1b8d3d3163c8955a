"""scripts/compare_speed.py: old and new alternate in each pair's lead, and the summary is the median of the
per-pair ratios new / old with the medians of the absolute figures (nothing timed here)."""

import runpy
from pathlib import Path

import pytest

COMPARE = runpy.run_path(str(Path(__file__).parents[2] / "scripts" / "compare_speed.py"))


def test_pairs_alternate_which_side_runs_first():
    order = COMPARE["pair_order"](5)
    assert order == [("old", "new"), ("new", "old"), ("old", "new"), ("new", "old"), ("old", "new")]
    assert all(sorted(pair) == ["new", "old"] for pair in order)


def test_summary_is_the_median_of_the_per_pair_ratios():
    olds, news = [100.0, 200.0, 100.0, 400.0, 100.0], [150.0, 500.0, 110.0, 400.0, 300.0]
    runs = [{"old": {"loop": o}, "new": {"loop": n}} for o, n in zip(olds, news, strict=True)]
    row = COMPARE["summarise"](runs)["loop"]
    assert row["ratios"] == pytest.approx([1.5, 2.5, 1.1, 1.0, 3.0])
    assert row["ratio"] == pytest.approx(1.5)  # the median pair's ratio, not the ratio of the medians (1.5 / 1)
    assert row["old"] == 100.0 and row["new"] == 300.0
