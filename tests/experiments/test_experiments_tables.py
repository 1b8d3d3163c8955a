"""The report's area estimates and the verdicts on the paper's orderings."""

from __future__ import annotations

import pytest

from symnav.experiments.runs import Contender
from symnav.experiments.tables import area_table, estimate, ordering

TEST = "mp3d/test"


def _results(rows: dict[Contender, tuple[float, float]]) -> dict:
    """Summaries of area (m, s) and, as if every floor's seeable area were 200 m2, of coverage (m / 200, s / 200)."""
    return {(c, TEST): {"summary": {"mean": m, "std": s, "coverage": {"mean": m / 200, "std": s / 200}}}
            for c, (m, s) in rows.items()}


FBE = Contender("fbe")
ANS = [Contender("ans", "procedural-small", k) for k in range(3)]
SANS = [Contender("s-ans", "procedural-small", k) for k in range(3)]


def test_estimate_of_one_run_set_and_of_training_seeds():
    results = _results({FBE: (70.0, 2.0), ANS[0]: (80.0, 1.0), ANS[1]: (82.0, 1.0), ANS[2]: (84.0, 1.0)})
    assert estimate(results, [FBE], TEST) == (70.0, 2.0)
    assert estimate(results, ANS, TEST) == pytest.approx((82.0, 2.0))  # std of the seeds' means, ddof 1
    assert estimate(results, ANS, TEST, "coverage") == pytest.approx((0.41, 0.01))


def test_every_area_cell_gives_the_coverage_ratio_too_and_a_dash_where_nothing_was_evaluated():
    results = _results({FBE: (70.0, 2.0), ANS[0]: (80.0, 1.0), ANS[1]: (82.0, 1.0), ANS[2]: (84.0, 1.0)})
    table = area_table("t", [("fbe", [FBE]), ("ans (seeds)", ANS), ("s-ans", SANS[:1])], [TEST], results)
    assert table.rows == [["fbe", "70.0 ± 2.0 (35.0 ± 1.0%)"], ["ans (seeds)", "82.0 ± 2.0 (41.0 ± 1.0%)"],
                          ["s-ans", None]]
    assert "| s-ans | \u2013 |" in table.markdown()


@pytest.mark.parametrize(("sans", "verdict", "step"), [
    ((90.0, 1.0), "holds", "s-ans - ans +8.0 (clear)"),           # 8 > 1 + 2
    ((83.0, 1.0), "not resolved", "s-ans - ans +1.0 (within noise)"),
    ((81.5, 0.1), "not resolved", "s-ans - ans -0.5 (within noise)"),  # lower, but inside the training noise
    ((75.0, 1.0), "does not hold", "s-ans - ans -7.0 (reversed)"),
])
def test_ordering_judges_each_step_against_the_sum_of_stds(sans, verdict, step):
    results = _results({FBE: (70.0, 2.0), ANS[0]: (80.0, 1.0), ANS[1]: (82.0, 1.0), ANS[2]: (84.0, 1.0),
                        SANS[0]: sans})
    sentence = ordering(results, [("s-ans", SANS[:1]), ("ans", ANS), ("fbe", [FBE])], TEST)
    assert sentence.startswith(f"s-ans > ans > fbe on {TEST}: {verdict} (")
    assert step in sentence and "ans - fbe +12.0 (clear)" in sentence  # 12 > 2 + 2
    assert "ans 82.0 ± 2.0 (3 training seeds)" in sentence
