"""The frontier-gain figures of ``symnav bench --gain``: both explorers timed on the same episodes, and the line."""

from symnav.predict.bench import bench_gain, format_gain


def test_gain_figures_time_both_explorers_on_the_same_episodes():
    figures = bench_gain(steps=60, episodes=(("procedural-small/val", 0),))
    assert figures["gain_forward_ms"] > 0 and figures["gain_choices"] > 0 and 0 < figures["gain_predict_share"] < 1
    ratio = figures["gain_episode_cpu_s"] / figures["frontier_episode_cpu_s"]
    assert abs(figures["gain_episode_ratio"] - ratio) < 1e-12
    assert format_gain(figures).startswith("frontier-gain (procedural-small/val #0, 60 steps): predictor forward ")
