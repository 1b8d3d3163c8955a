"""The default policy keeps its promise: it is the strongest shipped non-privileged explorer by the rule of
docs/policies.md, "The default policy", measured in the committed results, and every place that names it agrees."""

from __future__ import annotations

import inspect
import json
import re
from pathlib import Path

from symnav.policy import DEFAULT_POLICY, LEARNED, PREDICTOR_POLICIES, PRIVILEGED
from symnav.policy.checkpoint import weights_digest
from symnav.policy.learned import default_checkpoints
from symnav.policy.predictor import predictor_digest

ROOT = Path(__file__).resolve().parents[2]
RULE_SPLITS = ("procedural-small/val", "mp3d/val")
# the committed evaluations of the rule (3 seeds, T=1000, noise on) of every shipped non-privileged policy
EVIDENCE = {
    "fbe": ("results/val/fbe", "results/val-mp3d/fbe"),
    "random": ("results/val/random", "results/val-mp3d/random"),
    "frontier": ("results/defaults/procedural-small-val/frontier", "results/defaults/mp3d-val/frontier"),
    "frontier-gain": ("results/defaults/procedural-small-val/frontier-gain", "results/defaults/mp3d-val/frontier-gain"),
    **{name: (f"results/val/imitation-ppo/{name}", f"results/val-mp3d/imitation-ppo/{name}") for name in LEARNED},
}


def rule_means() -> dict[str, tuple[float, ...]]:
    """Each policy's mean area on each of the rule's two splits, from its committed results."""
    means = {}
    for policy, folders in EVIDENCE.items():
        means[policy] = []
        for split, folder in zip(RULE_SPLITS, folders, strict=True):
            results = json.loads((ROOT / folder / "results.json").read_text())
            cfg = results["config"]
            assert (cfg["policy"], cfg["scenes"], cfg["seeds"], cfg["steps"], cfg["agent"]["sim"]["noise"]) == \
                (policy, split, 3, 1000, True), folder
            if policy in LEARNED:  # evaluated with the weights shipped today
                assert cfg["weights_sha256"] == weights_digest(ROOT / "checkpoints" / default_checkpoints()[policy])
            if policy in PREDICTOR_POLICIES:  # with the gain predictor shipped today
                assert cfg["weights_sha256"] == predictor_digest() and not cfg["options"], folder
            means[policy].append(results["summary"]["mean"])
        means[policy] = tuple(means[policy])
    return means


def rule_figures() -> dict[str, float]:
    """Each policy's mean area over the rule's two splits (the mean of the two splits' means)."""
    return {policy: sum(means) / len(means) for policy, means in rule_means().items()}


def test_the_default_wins_the_rule_over_every_shipped_non_privileged_policy():
    figures = rule_figures()
    assert set(figures) == {"fbe", "random", "frontier", *PREDICTOR_POLICIES, *LEARNED}
    assert not set(figures) & PRIVILEGED
    assert max(figures, key=figures.get) == DEFAULT_POLICY


def test_the_command_line_the_agent_the_makefile_and_the_docs_name_the_same_default():
    from symnav.cli import build_parser
    from symnav.robot import ExplorationAgent

    assert build_parser().commands["explore"].parse_args([]).policy == DEFAULT_POLICY
    assert inspect.signature(ExplorationAgent).parameters["policy"].default == DEFAULT_POLICY
    makefile = (ROOT / "Makefile").read_text()
    assert "--policy" not in makefile.split("\nexplore:")[1].split("\n\n")[0] or "$(POLICY)" in makefile
    assert not re.search(r"^POLICY \?= \S", makefile, re.M)  # `make explore` runs the command's default
    for doc in ("README.md", "docs/robot.md", "docs/policies.md"):
        named = re.findall(r"default (?:policy|explorer) (?:is )?`([\w-]+)`", (ROOT / doc).read_text())
        assert named and set(named) == {DEFAULT_POLICY}, doc


def test_the_rules_table_in_the_docs_is_the_committed_evaluations():
    """docs/policies.md, "The default policy": one row per policy of the rule, best first, its figures (m2, to
    0.1) those of the committed results, rounded."""
    section = (ROOT / "docs" / "policies.md").read_text().split("## The default policy")[1].split("\n## ")[0]
    rows = [[cell.strip() for cell in line.strip("|").split("|")] for line in section.splitlines()
            if line.startswith("| ") and not line.startswith("| policy")]
    table = {row[0].split(" (")[0]: tuple(float(cell) for cell in row[1:]) for row in rows}
    means, figures = rule_means(), rule_figures()
    assert list(table) == sorted(figures, key=figures.get, reverse=True)
    for policy, printed in table.items():
        committed = (*means[policy], figures[policy])
        assert all(abs(a - b) <= 0.05 + 1e-6 for a, b in zip(printed, committed, strict=True)), (policy, committed)
