"""The robot figures of ``symnav bench``: both paths timed on the same steps, the recorded runs' peak memory, and
the figures in the table."""

from symnav.bench import format_table
from symnav.env.bench import bench_agent, bench_recording, format_agent, format_recording


def test_agent_figure_times_both_paths_on_the_same_work():
    figures = bench_agent(steps=40, scenes=("procedural:small:0",))
    assert figures["act_ms"] > 0 and figures["loop_without_sim_ms"] > 0
    assert figures["act_over_loop_runs"] == [figures["act_over_loop"]]
    assert 0.2 < figures["act_over_loop"] < 5  # the same work: a ratio far from 1 would mean different steps
    line = format_agent(figures)
    assert line.startswith("agent.act: ") and "median of 1 episodes" in line
    table = format_table({"loop_steps_per_s": 300.0, "loop_steps_per_s_runs": [300.0], "loop_steps_per_cpu_s": 310.0,
                          "loop_share": {"plan": 0.5}, "agent": figures})
    assert line in table.splitlines()


def test_recording_figure_reads_the_peak_memory_of_each_recorded_run():
    figures = bench_recording(steps=(20, 60))
    assert figures["steps"] == [20, 60] and all(p > 50 for p in figures["peak_mib"])  # python + numpy at least
    assert figures["bag_mib"][1] > figures["bag_mib"][0] > 0
    assert figures["peak_ratio"] == figures["peak_mib"][1] / figures["peak_mib"][0]
    line = format_recording(figures)
    assert line.startswith("recording peak memory: 20 steps: ") and "ratio" in line
    assert line in format_table({"loop_steps_per_s": 300.0, "loop_steps_per_s_runs": [300.0],
                                 "loop_steps_per_cpu_s": 310.0, "loop_share": {"plan": 0.5},
                                 "recording": figures}).splitlines()
