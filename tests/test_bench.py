"""``symnav bench``: the steady-speed figure (symnav.bench)."""

import pytest

from symnav import bench


def test_step_rates_are_steps_over_the_seconds_between_the_edges():
    clock = [10.0 + 0.01 * t for t in range(101)] + [11.0 + 0.04 * t for t in range(1, 101)]
    assert bench.step_rates(clock, [0, 100, 200]) == pytest.approx([100.0, 25.0])


def test_steady_figure_compares_late_steps_with_early_ones():
    figures = bench.bench_steady(steps=120, split_at=40, episode=("procedural:small:2", 0))
    early, late = figures["steady_steps_per_cpu_s"]
    assert early > 0 and late > 0 and figures["steady_ratio"] == pytest.approx(late / early)
    assert figures["steady_split"] == 40 and "120 steps" in figures["steady_episode"]
    text = bench.format_table({
        "loop_steps_per_s": 300.0, "loop_steps_per_s_runs": [300.0], "loop_steps_per_cpu_s": 310.0,
        "loop_share": {"plan": 0.5}, **figures,
    })  # fmt: skip
    assert f"ratio {figures['steady_ratio']:.2f}" in text and "before step 40" in text
    with pytest.raises(ValueError, match="split_at 120"):
        bench.bench_steady(steps=120, split_at=120)


def test_evaluation_figure_times_one_episode_and_its_decisions():
    figures = bench.bench_eval(steps=30)
    assert figures["eval_episode_s"] > 0 and figures["eval_episode_cpu_s"] > 0
    assert 0.0 < figures["eval_decide_share"] < 1.0 and "s-ans, 30 steps" in figures["eval_episode"]
    text = bench.format_table({
        "loop_steps_per_s": 300.0, "loop_steps_per_s_runs": [300.0], "loop_steps_per_cpu_s": 310.0,
        "loop_share": {"plan": 0.5}, **figures,
    })  # fmt: skip
    assert "s an episode" in text and "deciding" in text
