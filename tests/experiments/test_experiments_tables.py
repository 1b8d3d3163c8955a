"""The report's area estimates, the verdicts on the paper's orderings, and the explorers' paired ratio and must-hold
rule."""

from __future__ import annotations

import numpy as np
import pytest

from symnav.experiments.runs import Contender
from symnav.experiments.tables import (
    area_table,
    estimate,
    must_hold,
    must_hold_table,
    ordering,
    orderings_table,
    paired_ratio,
    recipes_table,
)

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


GAIN = [Contender("frontier-gain", seed=k, predictor="p4-unet") for k in range(3)]
FRONTIER = Contender("frontier")


@pytest.mark.parametrize(("seeds", "expected"), [
    ((100.0, 102.0, 104.0), (+1.0, 2.0 + 2.5, "holds", 0.990, "holds")),
    ((96.0, 97.0, 98.0), (-4.0, 1.0 + 2.5, "fails", 0.950, "holds")),     # -4 below -(1 + 2.5)
    ((108.0, 110.0, 89.0), (+1.3, 11.6 + 2.5, "holds", 0.881, "fails")),  # the seeds' spread hides a bad seed
])
def test_must_hold_judges_the_seeds_mean_within_the_sum_of_stds_and_the_worst_seeds_ratio(seeds, expected):
    results = _results({FRONTIER: (101.0, 2.5), **{c: (m, 1.0) for c, m in zip(GAIN, seeds, strict=True)}})
    v = must_hold(results, GAIN, FRONTIER, TEST, 0.95)
    difference, noise, level, ratio, worst = expected
    assert (v["difference"], v["noise"]) == pytest.approx((difference, noise), abs=0.05)
    assert (v["level"], round(v["worst_ratio"], 3), v["worst"]) == (level, ratio, worst)
    assert v["worst_seed"] == GAIN[int(np.argmin(seeds))].label


def test_must_hold_fails_a_mean_below_the_sum_of_stds_and_says_so_in_its_table():
    results = _results({FRONTIER: (101.0, 1.0), GAIN[0]: (95.0, 1.0), GAIN[1]: (96.0, 1.0), GAIN[2]: (97.0, 1.0)})
    v = must_hold(results, GAIN, FRONTIER, TEST, 0.95)
    assert (v["level"], v["worst"]) == ("fails", "fails")  # -5 < -(1 + 1); 95 / 101 = 0.941
    table = must_hold_table("frontier-gain[p4-unet]", GAIN, FRONTIER, [TEST], results, 0.95)
    assert table.rows == [[TEST, "96.0 ± 1.0", "101.0 ± 1.0", "-5.0", "2.0", "fails",
                           "frontier-gain[p4-unet#0]: 0.941", "fails"]]
    one = must_hold(results, GAIN[2:], FRONTIER, TEST, 0.95)  # one seed: its run spread
    assert (one["noise"], one["level"], one["worst"]) == (2.0, "fails", "holds")


def test_the_paired_ratio_sums_the_areas_of_the_same_episodes():
    def episodes(areas):
        return {"episodes": [{"seed": s, "index": i, "final_area_m2": a} for (s, i), a in areas.items()]}

    results = {(FRONTIER, TEST): episodes({(0, 0): 10.0, (0, 1): 30.0, (1, 0): 20.0}),
               (GAIN[0], TEST): episodes({(0, 0): 12.0, (0, 1): 30.0, (1, 0): 24.0}),
               (GAIN[1], TEST): episodes({(0, 0): 10.0, (0, 1): 26.0})}  # the episodes both ran: 36 / 40
    assert paired_ratio(results, GAIN[:1], FRONTIER, TEST) == pytest.approx(66 / 60)
    assert paired_ratio(results, GAIN[:2], FRONTIER, TEST) == pytest.approx((66 / 60 + 36 / 40) / 2)
    assert paired_ratio(results, GAIN, FRONTIER, TEST) is None
