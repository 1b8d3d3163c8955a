"""The README's promises: its quick-start commands print the figures it gives (run here at their README sizes,
each a few seconds), its results table is the committed tables.md's, row for row, and the figures of the
paragraphs below it are committed evaluations' and the table's."""

from __future__ import annotations

import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()
TOLERANCE = 0.01  # relative: a figure printed here may differ from the README's by 1% (another CPU's floats)
FIGURE = re.compile(r"(\d+(?:\.\d+)?) m2")


def quick_start() -> list[tuple[str, float]]:
    """Every command of the README's quick start whose comment gives a figure, with that figure."""
    section = README.split("## Quick start")[1].split("\n## ")[0]
    commands = []
    for block in re.findall(r"```bash\n(.*?)```", section, re.S):
        for line in block.splitlines():
            command, _, comment = line.partition("#")
            figure = FIGURE.search(comment)
            if figure:
                commands.append((command.strip(), float(figure.group(1))))
    return commands


def test_the_readme_is_a_front_door_of_at_most_200_lines_with_its_two_commands_first():
    assert len(README.splitlines()) <= 200
    first = re.search(r"```bash\n(.*?)```", README, re.S).group(1).splitlines()
    assert [line.split()[:2] for line in first] == [["make", "explore"], ["make", "test"]]
    assert len(quick_start()) >= 6


@pytest.mark.parametrize(("command", "figure"), quick_start(), ids=[c for c, _ in quick_start()])
def test_a_quick_start_command_prints_the_readmes_figure(command, figure, tmp_path):
    (tmp_path / "examples").symlink_to(ROOT / "examples")
    argv = shlex.split(command)
    argv = [sys.executable, "-m", "symnav", *argv[1:]] if argv[0] == "symnav" else \
        [sys.executable, *argv[1:]] if argv[0] == "python" else argv
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    done = subprocess.run(argv, cwd=tmp_path, env=env, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    printed = float(FIGURE.search(done.stdout).group(1))
    assert abs(printed - figure) <= TOLERANCE * figure, f"{command} printed {done.stdout!r}"


def test_the_results_table_has_a_row_per_policy_each_a_row_of_the_committed_tables():
    table = README.split("<!-- results table")[1].split("<!-- end of the results table -->")[0]
    rows = [line for line in table.splitlines() if line.startswith("| ") and not line.startswith("| policy")]
    sources = re.findall(r"results/[\w-]+/tables\.md", table.splitlines()[0])  # the tables its comment names
    assert "results/paper-imitation/tables.md" in sources
    committed = [line for source in sources for line in (ROOT / source).read_text().splitlines()]
    header = next(line for line in table.splitlines() if line.startswith("| policy"))
    assert header in committed
    assert rows and all(row in committed for row in rows)
    policies = [row.split(" | ")[0].lstrip("| ").split(" (")[0] for row in rows]
    assert len(policies) == len(set(policies))  # one row per policy
    assert {"frontier", "fbe", "random", "s-ans-fc"} <= set(policies)


def committed_evaluations() -> list[tuple[float, float]]:
    """The mean and standard deviation (m2) of every committed evaluation, ``results/**/results.json`` (those that
    git tracks, in a clone: not the logs of a benchmark still running)."""
    import json

    paths = list((ROOT / "results").rglob("results.json"))
    if (ROOT / ".git").exists():
        tracked = subprocess.run(["git", "ls-files", "-z", "results"], cwd=ROOT, capture_output=True, text=True)
        paths = [ROOT / name for name in tracked.stdout.split("\0") if name.endswith("/results.json")]
    summaries = [json.loads(path.read_text()) for path in paths]
    return [(s["summary"]["mean"], s["summary"]["std"]) for s in summaries if isinstance(s, dict) and "summary" in s]


def test_the_results_paragraphs_figures_are_committed_evaluations_and_the_tables_ratios():
    """Every 'mean ± std' below the table is a committed evaluation's (to 0.1 m2), and the networks' share of what
    `frontier` sees, in distribution (`procedural-small/test`) and out of it (the other tests), is the table's."""
    section = README.split("## Results")[1].split("\n## ")[0]
    table, prose = section.split("<!-- end of the results table -->")
    evaluations = committed_evaluations()
    figures = [(float(m), float(s)) for m, s in re.findall(r"(\d+\.\d) ± (\d+\.\d)", prose)]
    assert figures
    for figure in figures:
        assert any(all(abs(a - b) <= 0.05 + 1e-6 for a, b in zip(figure, e, strict=True)) for e in evaluations), figure
    header, *rows = [[c.strip() for c in line.strip("|").split("|")] for line in table.splitlines()
                     if line.startswith("| ") and not line.startswith("|---")]
    area = {row[0]: [float(cell.split()[0]) for cell in row[1:-1]] for row in rows}  # each test's mean, m2
    shares = [[100 * a / f for a, f in zip(areas, area["frontier"], strict=True)]
              for policy, areas in area.items() if "training seeds" in policy]  # the networks'
    assert header[1] == "procedural-small/test" and len(shares) >= 3
    inside, outside = [s[0] for s in shares], [x for s in shares for x in s[1:]]
    ranges = [(int(lo), int(hi)) for lo, hi in re.findall(r"(\d+)-(\d+)%", prose)]
    assert ranges[:2] == [(round(min(inside)), round(max(inside))), (round(min(outside)), round(max(outside)))]
