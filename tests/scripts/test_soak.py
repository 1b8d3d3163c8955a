"""scripts/soak.py: its episode list covers every split, policy and length; its summary counts crashes and rates
by step index and gives the late-over-early ratio; a torn log is cut back; episodes on several workers come back
in order; a rerun of an episode not run is refused."""

import argparse
import runpy
import time
from pathlib import Path

import pytest

from symnav.policy import POLICIES
from symnav.world import SPLITS

SOAK = runpy.run_path(str(Path(__file__).parents[2] / "scripts" / "soak.py"))


def test_any_run_of_consecutive_episodes_as_long_as_the_combinations_covers_every_one():
    combinations = len(SPLITS) * len(POLICIES) * 3
    jobs = [SOAK["job"](k) for k in range(1000, 1000 + combinations)]
    assert len({(j["split"], j["policy"], j["steps"]) for j in jobs}) == combinations
    assert SOAK["job"](5) == SOAK["job"](5) and {j["steps"] for j in jobs} == {1000, 2000, 3000}


def test_summary_counts_crashes_and_gives_rates_by_step_index(tmp_path):
    ok = {"k": 0, "policy": "fbe", "scene": "s", "split": "x", "steps_done": 500, "crashed": "",
          "bin_steps_per_s": [100.0, 50.0], "slowest_steps": [[3, 0.5], [400, 0.2]]}
    other = {**ok, "k": 1, "policy": "frontier", "bin_steps_per_s": [100.0, 25.0], "slowest_steps": [[7, 0.9]]}
    crash = {**ok, "k": 2, "crashed": "ValueError: boom", "steps_done": 12}
    summary = SOAK["summarise"]([ok, other, crash])
    assert summary["crashes"] == 1 and summary["crashed"][0]["error"] == "ValueError: boom"
    assert summary["steps"] == 1012 and summary["slowest_steps"][0] == {
        "seconds": 0.9, "step": 7, "policy": "frontier", "scene": "s", "k": 1}
    assert summary["steps_per_s_by_step"]["0-250"] == pytest.approx(100.0)
    assert summary["steps_per_s_by_step"]["250-500"] == pytest.approx(500 / (5 + 10), abs=0.05)  # rounded
    assert summary["steady_speed"]["per_policy"]["fbe"] == {"episodes": 0}  # no episode ran T=3000


def test_steady_speed_is_the_rate_of_late_steps_over_early_ones_of_the_longest_episodes():
    bins = [100.0] * 4 + [50.0] * 8  # steps 0-1000 at 100 steps/s, 1000-3000 at 50
    longest = {"k": 0, "policy": "frontier", "scene": "s", "split": "procedural-small/val", "steps_done": 3000,
               "crashed": "", "bin_steps_per_s": bins, "slowest_steps": [[0, 0.1]]}
    shorter = {**longest, "k": 1, "steps_done": 1000, "bin_steps_per_s": [10.0] * 4}
    steady = SOAK["summarise"]([longest, shorter])["steady_speed"]["frontier on procedural-small/val"]
    assert steady == {"episodes": 1, "steps_per_s_0-1000": 100.0, "steps_per_s_1000-3000": 50.0, "ratio": 0.5}


def test_a_torn_last_line_is_cut_off_the_log(tmp_path):
    log = tmp_path / "episodes.jsonl"
    log.write_text('{"k": 0}\n{"k": 1')
    assert SOAK["read_log"](log) == [{"k": 0}] and log.read_text() == '{"k": 0}\n'


def slow_first(spec: dict) -> dict:
    """A stand-in episode: the earlier the episode, the longer it takes, so the workers finish out of order."""
    time.sleep(0.05 * (6 - spec["k"] % 6))
    return {"k": spec["k"], "policy": spec["policy"]}


@pytest.mark.parametrize("workers", [1, 2])
def test_episodes_come_back_in_order_and_none_starts_after_the_deadline(workers):
    records = list(SOAK["in_order"](range(3, 9), slow_first, workers, float("inf")))
    assert [r["k"] for r in records] == [3, 4, 5, 6, 7, 8]
    assert [r["k"] for r in SOAK["in_order"]([8, 2, 5], slow_first, workers, float("inf"))] == [8, 2, 5]
    assert [r["policy"] for r in records] == [SOAK["job"](k)["policy"] for k in range(3, 9)]
    assert list(SOAK["in_order"](range(3, 9), slow_first, workers, time.perf_counter())) == []


def test_rerunning_an_episode_that_has_not_run_is_refused_and_the_log_is_left_alone(tmp_path, capsys):
    log = tmp_path / "episodes.jsonl"
    log.write_text('{"k": 0}\n')
    with pytest.raises(SystemExit):
        SOAK["rerun"]([{"k": 0}], [0, 1], log, 1, argparse.ArgumentParser())
    assert "--rerun 1 is not a finished episode" in capsys.readouterr().err and log.read_text() == '{"k": 0}\n'
