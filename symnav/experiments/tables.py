"""The report's tables, with the paper's published numbers beside ours (docs/background.md, "Published numbers").

Every cell is ``mean ± std`` over the evaluation runs (seeds) of the mean area at T=1000 over the split's
episodes (ddof 1, the paper's protocol), then the same of the coverage ratio in percent (the area seen over the
floor's seeable area, :mod:`symnav.eval.coverage`; the ANS paper reports both); a row over training seeds gives the
mean and standard deviation of the training seeds' means.
"""

from __future__ import annotations

import numpy as np

from symnav.experiments.report import Table
from symnav.experiments.runs import Contender

Results = dict[tuple[Contender, str], dict]

# Table 2 of the paper, trained on Gibson: (Gibson, MP3D) area at T=1000 in m2.
PAPER_TABLE2 = {"fbe": (26.5, 69.6), "fbe-rl": (28.2, 63.0), "ans": (32.9, 76.3), "s-ans": (33.7, 84.4)}
# The appendix: trained on MP3D, tested on MP3D.
PAPER_MP3D_TRAINED = {"ans": 80.8, "s-ans": 86.2}
# The appendix: critic rotation spread (K = 24) and mean off-diagonal cosine similarity, (Gibson, MP3D).
PAPER_SPREAD = {"ans": (0.115, 0.160), "s-ans": (0.078, 0.084)}
PAPER_COSINE = {"ans": (0.06, 0.07), "s-ans": (0.40, 0.55)}


def estimate(results: Results, group: list[Contender], test: str, metric: str = "area") -> tuple[float, float]:
    """The ``metric`` (``area`` in m2, or ``coverage``, the ratio) of one row on ``test`` as (mean, std): one
    contender's over its runs, several contenders' (training seeds) over their means (ddof 1)."""
    def summary(c: Contender) -> dict:
        s = results[(c, test)]["summary"]
        return s if metric == "area" else s[metric]

    if len(group) == 1:
        return summary(group[0])["mean"], summary(group[0])["std"]
    means = [summary(c)["mean"] for c in group]
    return float(np.mean(means)), float(np.std(means, ddof=1))


def _pm(mean: float, std: float) -> str:
    return f"{mean:.1f} ± {std:.1f}"


def cell(results: Results, group: list[Contender], test: str) -> str | None:
    """``area ± std (ratio ± std %)`` of one row on ``test``; None (an en dash) where it was not evaluated."""
    if any((c, test) not in results for c in group):
        return None
    ratio = estimate(results, group, test, "coverage")
    return f"{_pm(*estimate(results, group, test))} ({_pm(100 * ratio[0], 100 * ratio[1])}%)"


def area_title(what: str, steps: int, section: str = "") -> str:
    """The title of an area table, ``[SECTION: a|A]rea seen at T=1000 (m2) and coverage ratio (...), WHAT``."""
    title = f"area seen at T={steps} (m2) and coverage ratio (% of the seeable area), {what}"
    return f"{section}: {title}" if section else title[0].upper() + title[1:]


def area_table(title: str, rows: list[tuple[str, list[Contender]]], tests: list[str], results: Results,
               paper: dict[str, str] | None = None, note: str = "") -> Table:
    """Rows ``(name, contenders)``: one contender gives its mean ± std over runs, several (training seeds) the
    mean ± std over their means, of the area and of the coverage ratio (:func:`cell`); ``paper`` adds a column of
    published numbers by row name (an en dash where it has none)."""
    columns = ["policy", *tests] + (["paper"] if paper is not None else [])
    body = []
    for name, group in rows:
        cells = [cell(results, group, test) for test in tests]
        body.append([name, *cells] + ([paper.get(name)] if paper is not None else []))
    return Table(title, columns, body, note=note)


def paper_table2_column(names: list[str]) -> dict[str, str]:
    """The paper's Table 2 (Gibson / MP3D) for rows named after a policy (``ans``, ``ans (training seeds ...)``)."""
    published = {policy: f"{g} / {m}" for policy, (g, m) in PAPER_TABLE2.items()}
    return {name: published[name.split(" ")[0]] for name in names if name.split(" ")[0] in published}


def critic_tables(analysis: dict[str, dict[str, dict]], tests: list[str]) -> list[Table]:
    """Table 3: ``analysis[test][label]`` of :func:`symnav.eval.invariance.critic_rotation_analysis`, the rotation
    spread and the feature similarity each beside the paper's (Gibson / MP3D)."""
    labels = list(next(iter(analysis.values())))
    out = []
    for key, paper, title, fmt, note in (
        ("rotation_std", PAPER_SPREAD, "Critic rotation spread (the paper's Table 3)", "{:.4f}",
         "Mean over states of the population standard deviation of the value over K rotations of the state."),
        ("cosine_similarity_mean_off_diagonal", PAPER_COSINE, "Critic feature similarity over rotations", "{:.3f}",
         "The mean off the diagonal of the K x K cosine-similarity matrix of the critic's features."),
        ("cosine_similarity_between_states", {}, "Critic feature similarity between different states", "{:.3f}",
         "The baseline of the table above: the mean cosine similarity of the critic's features of two different "
         "unrotated states. Features after a ReLU are never negative, so any two states score well above 0; "
         "similarity over rotations counts as invariance only above this."),
    ):
        body = []
        for label in labels:
            published = paper.get(label.split("@")[0])
            body.append([label, *(fmt.format(analysis[t][label][key]) for t in tests),
                         None if published is None else "{} / {}".format(*published)])
        out.append(Table(title, ["critic", *tests, "paper (Gibson / MP3D)"], body,
                         note=note + " States from the evaluation episodes of each test set."))
    return out


def symmetry_table(table: dict[str, dict[str, dict[str, float]]], test: str, degrees: float) -> Table:
    """Table 1 measured: ``table[label][transform]`` of :func:`symnav.experiments.symmetry.symmetry_table`."""
    transforms = list(next(iter(table.values())))
    names = {"rot90": "90 degrees", "rotate": f"{degrees:g} degrees", "shift": "shift by a goal cell"}
    columns = ["network"] + [f"actor, {names[t]}" for t in transforms] + [f"critic, {names[t]}" for t in transforms]
    body = [[label, *(f"{row[t]['actor_change']:.3g}" for t in transforms),
             *(f"{row[t]['critic_change']:.3g}" for t in transforms)] for label, row in table.items()]
    return Table(f"Symmetries measured (the paper's Table 1 as numbers), states of {test}", columns, body,
                 note="Actor: total-variation distance between the goal distribution of the transformed state and "
                      "the transformed goal distribution (0: equivariant). Critic: mean |V(g s) - V(s)| over mean "
                      "|V(s)| (0: invariant). Cells moved in from outside the window carry no probability, so "
                      "the resampled rotation and the shift are never exactly 0; compare networks.")


def goal_choice_table(table: dict[str, dict[str, float]], test: str) -> Table:
    """What the actors choose: ``table[label]`` of :func:`symnav.experiments.goals.goal_statistics`."""
    body = [[label, f"{row['entropy']:.2f}", f"{row['mass_explored']:.3f}", f"{row['share_explored']:.3f}",
             f"{row['state_tv']:.3f}", f"{row['favourite']:.3f}"] for label, row in table.items()]
    columns = ["network", "goal entropy (uniform 5.55)", "mass on explored cells", "share of explored cells",
               "TV between states", "favourite cell"]
    return Table(f"Goal choice of each actor, states of {test}", columns, body,
                 note="Mass on explored cells: the probability on goal cells more than half explored; a uniform "
                      "actor puts the share of such cells there, an explorer much less. TV between states: 0 means "
                      "the same goals whatever the state. Favourite cell: the mean probability of the cell most "
                      "likely on average. fbe-rl may only choose frontier cells, which are explored by definition.")


def _present(results: Results, group: list[Contender], test: str) -> list[Contender]:
    """The contenders of ``group`` evaluated on ``test`` in ``results`` (another benchmark may have fewer seeds)."""
    return [c for c in group if (c, test) in results]


def ordering(results: Results, chain: list[tuple[str, list[Contender]]], test: str) -> tuple[list[str], str] | None:
    """Whether the areas on ``test`` fall in the order of ``chain`` (highest first): a verdict per step and one for
    the chain; None when a member was not evaluated there. Each step is *clear* when the difference of the means
    exceeds the sum of the two standard deviations, *reversed* when it falls below minus that sum, and *within
    noise* otherwise; the chain *holds* when every step is clear, *does not hold* when a step is reversed, and is
    *not resolved* otherwise. A row of several contenders (training seeds) is judged by the spread of their means,
    so the verdict includes training noise."""
    groups = [(name, _present(results, group, test)) for name, group in chain]
    if not all(group for _, group in groups):
        return None
    rows = [(name, *estimate(results, group, test)) for name, group in groups]
    steps, verdicts = [], set()
    for (a, mean_a, std_a), (b, mean_b, std_b) in zip(rows, rows[1:], strict=False):
        diff, noise = mean_a - mean_b, std_a + std_b
        verdict = "clear" if diff > noise else "reversed" if diff < -noise else "within noise"
        verdicts.add(verdict)
        steps.append(f"{a} > {b}: {diff:+.1f} ± {noise:.1f}, {verdict}")
    chain_verdict = ("holds" if verdicts == {"clear"} else "does not hold" if "reversed" in verdicts
                     else "not resolved")
    return steps, chain_verdict


def orderings_table(orderings: list[tuple[str, list[tuple[str, list[Contender]]], list[str]]],
                    recipes: list[tuple[str, Results]]) -> Table:
    """The paper's orderings, ``(claim, chain, tests)`` each, as one row per ordering and test, with the verdict of
    each step and of the chain under each recipe's results (``(name, results)``; an en dash where that benchmark did
    not evaluate a member there)."""
    columns = ["ordering", "claim", "test"]
    for name, _ in recipes:
        columns += [f"steps, {name}", f"chain, {name}"]
    body = []
    for claim, chain, tests in orderings:
        for test in tests:
            row: list = [" > ".join(name for name, _ in chain), claim, test]
            for _, results in recipes:
                verdict = ordering(results, chain, test)
                row += [None, None] if verdict is None else ["; ".join(verdict[0]), verdict[1]]
            body.append(row)
    return Table("The paper's orderings, judged on the area seen", columns, body,
                 note="A step a > b is clear when the difference of the means (m2) exceeds the sum of the two standard "
                      "deviations (after ±), reversed when it falls below minus that sum, and within noise otherwise; "
                      "a chain holds when every step is clear, does not hold when a step is reversed, and is not "
                      "resolved otherwise. A network trained with several seeds is judged over the seeds' means, so "
                      "training noise counts; over its evaluation runs where a benchmark trained one seed.")


def recipes_table(title: str, rows: list[tuple[str, list[Contender]]], tests: list[str],
                  recipes: list[tuple[str, Results]]) -> Table:
    """Rows ``(name, contenders)`` under each recipe side by side: per test, one column per recipe (:func:`cell`,
    over the training seeds that benchmark evaluated)."""
    columns = ["policy"] + [f"{test}, {name}" for test in tests for name, _ in recipes]
    body = []
    for name, group in rows:
        cells = []
        for test in tests:
            for _, results in recipes:
                present = _present(results, group, test)
                cells.append(cell(results, present, test) if present else None)
        body.append([name, *cells])
    return Table(title, columns, body, note="Each recipe's benchmark as its own results.json has it; a row over "
                                            "training seeds takes the seeds that benchmark trained.")


def paired_ratio(results: Results, group: list[Contender], base: Contender, test: str) -> float | None:
    """The sum of the final areas of each contender of ``group`` on ``test`` over ``base``'s on the same episodes
    and runs (seed, index), averaged over the group; None where one of them was not evaluated there."""
    def areas(c: Contender) -> dict[tuple[int, int], float]:
        return {(r["seed"], r["index"]): r["final_area_m2"] for r in results[(c, test)]["episodes"]}

    if any((c, test) not in results for c in [*group, base]):
        return None
    theirs = areas(base)
    ratios = []
    for c in group:
        mine = areas(c)
        both = mine.keys() & theirs.keys()
        ratios.append(sum(mine[k] for k in both) / sum(theirs[k] for k in both))
    return float(np.mean(ratios))


def paired_table(title: str, rows: list[tuple[str, list[Contender]]], base: Contender, tests: list[str],
                 results: Results) -> Table:
    """Rows ``(name, contenders)``: the paired ratio over ``base`` on each test (:func:`paired_ratio`)."""
    body = []
    for name, group in rows:
        ratios = [paired_ratio(results, group, base, test) for test in tests]
        body.append([name, *(None if r is None else f"{r:.3f}" for r in ratios)])
    return Table(title, ["policy", *tests], body, note=f"The sum of the areas at the end of the episodes over "
                 f"{base.label}'s on the same episodes and runs; a row over training seeds: the mean of the seeds' "
                 f"ratios. Above 1: more seen.")


def must_hold(results: Results, group: list[Contender], base: Contender, test: str, worst_ratio: float) -> dict:
    """The must-hold rule of an explorer over its predictor seeds ``group`` against ``base`` on ``test``
    (docs/experiments.md, "Benchmarking the explorers"): *level* holds when the difference of the means (the
    explorer's over its seeds' means) is at least minus the sum of the two standard deviations (the seeds' spread,
    or one seed's run spread, plus the baseline's run spread); *worst seed* holds when the lowest seed's mean is at
    least ``worst_ratio`` of the baseline's mean."""
    mean, std = estimate(results, group, test)
    base_mean, base_std = estimate(results, [base], test)
    means = {c.label: results[(c, test)]["summary"]["mean"] for c in group}
    worst = min(means, key=means.get)
    difference, noise, ratio = mean - base_mean, std + base_std, means[worst] / base_mean
    return {"mean": mean, "std": std, "baseline_mean": base_mean, "baseline_std": base_std,
            "difference": difference, "noise": noise, "level": "holds" if difference >= -noise else "fails",
            "worst_seed": worst, "worst_ratio": ratio, "worst": "holds" if ratio >= worst_ratio else "fails"}


def must_hold_table(name: str, group: list[Contender], base: Contender, tests: list[str], results: Results,
                    worst_ratio: float) -> Table:
    """:func:`must_hold` of ``name`` (the explorer over ``group``) against ``base`` on each test, one row each."""
    body = []
    for test in tests:
        v = must_hold(results, group, base, test, worst_ratio)
        body.append([test, _pm(v["mean"], v["std"]), _pm(v["baseline_mean"], v["baseline_std"]),
                     f"{v['difference']:+.1f}", f"{v['noise']:.1f}", v["level"],
                     f"{v['worst_seed']}: {v['worst_ratio']:.3f}", v["worst"]])
    columns = ["test", f"{name} (m2)", f"{base.label} (m2)", "difference", "sum of stds", "level",
               "worst seed / baseline", f"worst seed (>= {worst_ratio:g})"]
    return Table(f"Must hold: {name} against {base.label}", columns, body,
                 note=f"Level holds when the difference of the means is at least minus the sum of the standard "
                      f"deviations (the spread of the {len(group)} predictor seeds' means plus {base.label}'s over "
                      f"its runs); the worst seed holds when its mean is at least {worst_ratio:g} of "
                      f"{base.label}'s.")
