"""The report's area estimates and the verdicts on the paper's orderings."""

from __future__ import annotations

import pytest

from symnav.experiments.runs import Contender
from symnav.experiments.tables import area_table, estimate, ordering, orderings_table, recipes_table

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
    ((90.0, 1.0), "holds", "s-ans > ans: +8.0 ± 3.0, clear"),           # 8 > 1 + 2
    ((83.0, 1.0), "not resolved", "s-ans > ans: +1.0 ± 3.0, within noise"),
    ((81.5, 0.1), "not resolved", "s-ans > ans: -0.5 ± 2.1, within noise"),  # lower, but inside the training noise
    ((75.0, 1.0), "does not hold", "s-ans > ans: -7.0 ± 3.0, reversed"),
])
def test_ordering_judges_each_step_against_the_sum_of_stds(sans, verdict, step):
    results = _results({FBE: (70.0, 2.0), ANS[0]: (80.0, 1.0), ANS[1]: (82.0, 1.0), ANS[2]: (84.0, 1.0),
                        SANS[0]: sans})
    steps, chain = ordering(results, [("s-ans", SANS[:1]), ("ans", ANS), ("fbe", [FBE])], TEST)
    assert chain == verdict and steps == [step, "ans > fbe: +12.0 ± 4.0, clear"]  # 12 > 2 + 2, ans over 3 seeds


def test_the_orderings_table_gives_each_recipe_its_verdicts_side_by_side():
    """Under one recipe S-ANS is clearly above ANS over three training seeds; the other benchmark trained S-ANS with
    one seed and never evaluated FBE on the test, so its chain with FBE is a dash."""
    ppo = _results({FBE: (70.0, 2.0), ANS[0]: (80.0, 1.0), ANS[1]: (82.0, 1.0), ANS[2]: (84.0, 1.0),
                    SANS[0]: (90.0, 1.0), SANS[1]: (91.0, 1.0), SANS[2]: (92.0, 1.0)})
    imitation = _results({ANS[0]: (95.0, 1.0), SANS[0]: (94.5, 1.0)})
    chains = [("Table 2", [("s-ans", SANS), ("ans", ANS)], [TEST]), ("OOD", [("s-ans", SANS), ("fbe", [FBE])], [TEST])]
    table = orderings_table(chains, [("paper (PPO only)", ppo), ("paper-imitation (imitation + PPO)", imitation)])
    assert table.columns == ["ordering", "claim", "test", "steps, paper (PPO only)", "chain, paper (PPO only)",
                             "steps, paper-imitation (imitation + PPO)", "chain, paper-imitation (imitation + PPO)"]
    assert table.rows[0] == ["s-ans > ans", "Table 2", TEST, "s-ans > ans: +9.0 ± 3.0, clear", "holds",
                             "s-ans > ans: -0.5 ± 2.0, within noise", "not resolved"]
    assert table.rows[1][3:] == ["s-ans > fbe: +21.0 ± 3.0, clear", "holds", None, None]
    assert "| s-ans > fbe | OOD | mp3d/test |" in table.markdown()


def test_the_recipes_table_puts_each_recipes_cell_beside_the_others():
    ppo = _results({ANS[0]: (80.0, 1.0), ANS[1]: (82.0, 1.0), ANS[2]: (84.0, 1.0)})
    imitation = _results({ANS[0]: (95.0, 1.0)})
    table = recipes_table("t", [("ans (training seeds 0, 1, 2)", ANS)], [TEST], [("ppo", ppo), ("im", imitation)])
    assert table.columns == ["policy", f"{TEST}, ppo", f"{TEST}, im"]
    assert table.rows == [["ans (training seeds 0, 1, 2)", "82.0 ± 2.0 (41.0 ± 1.0%)", "95.0 ± 1.0 (47.5 ± 0.5%)"]]
