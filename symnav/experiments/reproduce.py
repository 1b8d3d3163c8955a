"""``symnav reproduce BENCHMARK.yaml --out DIR``: the paper's experiments in one resumable command (docs/design.md,
"Evaluation").

Stages, each skipping what is done: train every run of the file (:mod:`symnav.experiments.runs`; a finished run is
kept), evaluate every (policy, test split) pair in parallel workers (episode by episode, so a kill loses only the
episodes in flight), sample evaluation states and analyse the critics and symmetries on them, draw the paths and
layouts, then write ``DIR/report.html`` (one self-contained page), ``DIR/results.json`` (every evaluation record),
``DIR/tables.md`` (the area tables in Markdown) and the figures as PNG files in ``DIR/figures``.
"""

from __future__ import annotations

import json
import os
import platform
import shutil
import sys
from collections.abc import Callable
from dataclasses import replace
from datetime import datetime, timezone
from pathlib import Path

import numpy as np
import torch

from symnav.config import from_dict, to_dict
from symnav.errors import SymnavError
from symnav.eval.evaluate import completed, replay
from symnav.eval.invariance import critic_rotation_analysis, save_heatmap
from symnav.experiments import figures, tables
from symnav.experiments.goals import goal_table
from symnav.experiments.report import Image, Section, Table, write_report
from symnav.experiments.runs import (
    Contender,
    baseline,
    contenders,
    eval_config,
    eval_folder,
    evaluate_all,
    evaluations,
    explorer_rows,
    export_stages,
    missing_sentence,
    ordering_rows,
    reuse_evaluations,
    shipped_digests,
    train_runs,
    training_runs,
)
from symnav.experiments.spec import BenchmarkSpec, load_benchmark, recipe_title
from symnav.experiments.states import cached_states
from symnav.experiments.symmetry import symmetry_table
from symnav.io import atomic_write_bytes, atomic_write_json, ensure_writable_dir
from symnav.policy import PRIVILEGED
from symnav.policy.checkpoint import load_policy
from symnav.rl.algorithm import LEGACY_ALGORITHM
from symnav.world import episodes, load_scene

DEPARTURES = """\
2.5-D worlds: 2-D floor maps whose obstacles are prisms from the floor to 2.5 m, rendered exactly by ray casting, \
instead of Habitat meshes; furniture blocks rays a real camera would see over.

Procedural buildings stand in for Gibson as the training domain; MP3D and S3DIS floors are the real test domains, \
so the in-distribution column is procedural-small/test where the paper's is Gibson.

An analytic depth projection with correlative scan matching replaces the learned mapper and pose estimator, and a \
deterministic local controller replaces the learned local policy.

The goal of a learned policy is the centre of a cell of the 16 x 16 grid over the local 240 x 240 window (as \
Neural-SLAM's ANS), where the paper's code scales the cell onto the whole pooled map.

Networks: the default preset pools the 240 x 240 state by 4 x 4 first and has narrower layers than the paper's \
code (so that training fits two CPU cores); a 3-tap blur instead of the paper's 4-tap one and orientation pooling \
before the semi-global polar pooling, so that S-ANS's critic is exactly invariant; a ReLU between the actor's two \
fully connected layers for every network; our own s-ans-fc, a fully convolutional p4 actor, is not in the paper.

Training: 4 environments on CPU for the budget given below (the paper trains PPO for millions of frames on GPUs); \
the rotation spread is the population standard deviation over the K rotations (the paper's Eq. 5 is not \
self-consistent)."""

IMITATION_DEPARTURE = """\
The imitation + PPO recipe is ours (docs/training.md, "Imitation"): DAgger on the labels of the privileged \
oracle, which sees the true floor, then PPO fine-tuning from that; the paper trains with PPO alone."""


# The sections whose tables are also written as Markdown to DIR/tables.md, for a README.
MARKDOWN_SECTIONS = ("Table 2", "Explorers", "Must hold", "Both recipes side by side", "The paper's orderings",
                     "Ablation", "Appendix")
WEIGHTS_FILE = "weights.json"  # a benchmark's {run label: SHA-256 of its weights file}


def reproduce(path: str | Path, out: str | Path, overrides: list[str] | None = None, workers: int | None = None,
              progress: bool = True, train_missing: bool = False) -> Path:
    """Run (or finish) benchmark file ``path`` into ``out``; returns the report's path.

    Every learned network is evaluated with its shipped weights, each file's SHA-256 checked first against the
    benchmark's ``results/<name>/weights.json`` and ``out``'s (SymnavError on a mismatch, before anything is
    written). The evaluations of shipped runs and classical policies run first; then runs whose weights are
    missing are trained with ``train_missing``, and otherwise named, with their estimated training time, in a
    SymnavError that leaves those evaluations kept and no report written. A missing predictor of the explorers or
    results folder of ``reuse`` is refused before anything is written; an evaluation that a folder of ``reuse``
    holds with the identity this benchmark would write is copied from there instead of run again. A section whose
    policy list is empty (ablation, appendix, analysis, paths, orderings) is left out."""
    spec = load_benchmark(path, overrides)
    spec.check_folders()
    say = _Say(spec.name, progress)
    say(f"checking the SHA-256 of the shipped weights of its {len(training_runs(spec))} training runs")
    shipped = _check_weights(spec, Path(out))
    missing = [(run, scenes) for run, scenes in training_runs(spec) if run.label not in shipped]
    out = claim(out, spec)
    _record_weights(spec, out, shipped)
    if spec.reuse:
        copied = reuse_evaluations(spec, out)
        say(f"copied {len(copied)} identical evaluations from {', '.join(spec.reuse)}: "
            + (", ".join(f"{c.label} on {test}" for c, test, _ in copied) or "none new"))
    say(evaluation_plan(spec, out, workers or os.cpu_count() or 1))
    if missing:
        print(f"note: {missing_sentence(spec, [run for run, _ in missing])}; evaluating the shipped runs and "
              f"classical policies first", file=sys.stderr)
        evaluate_all(spec, out, workers=workers, progress=progress, ready_only=True)
        if not train_missing:
            raise SymnavError(missing_sentence(spec, [run for run, _ in missing]) + "; the evaluations of the "
                              f"shipped runs are kept in {out}/eval and no report was written.")
        train_runs(spec, missing, progress)
        _record_weights(spec, out, shipped_digests(spec))
    results = evaluate_all(spec, out, workers=workers, progress=progress)
    _refuse_incomplete(spec, out, results)
    if spec.analysis.critic_policies or spec.analysis.symmetry_policies:
        say("analysing the critics, symmetries and goals on sampled evaluation states (kept once computed)")
    analysis = _analyse(spec, out)
    say("drawing the curves, paths and layouts and writing the tables")
    sections = _sections(spec, Path(path), out, results, analysis, overrides or [])
    records = [{"label": c.label, "policy": c.policy, "trained_on": c.domain, "training_seed": c.seed,
                "predictor": c.predictor, "test": test, **result} for (c, test), result in results.items()]
    atomic_write_bytes(out / "results.json", json.dumps(records, separators=(",", ":")).encode())
    main = [t for section in sections if section.title.startswith(MARKDOWN_SECTIONS) for t in section.tables]
    atomic_write_bytes(out / "tables.md", ("\n\n".join(t.markdown() for t in main) + "\n").encode())
    say(f"writing {out / 'report.html'}")
    return write_report(out / "report.html", f"symnav reproduce: {spec.name}", sections,
                        subtitle=f"T={spec.steps}, {spec.seeds} runs, written {_now()}")


# CPU seconds of one evaluation episode (T=1000) on the development machine, over all 16,200 episodes of
# benchmarks/paper-imitation.yaml (docs/experiments.md, "What each benchmark costs"): the estimate before a run
EPISODE_CPU_S = 1.6


class _Say:
    """One ``reproduce NAME: ...`` line on stderr per stage, so that no stage is silent (none without progress)."""

    def __init__(self, name: str, progress: bool):
        self.name, self.progress = name, progress

    def __call__(self, text: str) -> None:
        if self.progress:
            print(f"reproduce {self.name}: {text}", file=sys.stderr, flush=True)


def evaluation_plan(spec: BenchmarkSpec, out: Path, workers: int) -> str:
    """How many episodes the benchmark evaluates, how many of them ``out`` holds done, and about how long the rest
    take on ``workers`` cores here (at :data:`EPISODE_CPU_S` an episode)."""
    pairs = evaluations(spec)
    total = sum(spec.seeds * len(episodes(test)) for _, test in pairs)
    done = sum(_lines(eval_folder(out, c, test) / "episodes.jsonl") for c, test in pairs)
    left = max(total - done, 0)
    hours = left * EPISODE_CPU_S / workers / 3600
    on = f"{workers} worker{'s' if workers > 1 else ''}"
    cost = "nothing left to evaluate" if not left else (
        f"{left:,} to run, about {hours:.1f} h on {on} here ({EPISODE_CPU_S} CPU s an episode)")
    return f"{len(pairs)} evaluations of {total:,} episodes, {done:,} done in {out}: {cost}"


def _lines(path: Path) -> int:
    return path.read_bytes().count(b"\n") if path.is_file() else 0


def _check_weights(spec: BenchmarkSpec, out: Path) -> dict[str, str]:
    """The SHA-256 of every shipped run's weights file (:func:`shipped_digests`), refused where the benchmark's
    committed ``results/<name>/weights.json`` or ``out/weights.json`` records another for that run: the tables
    would mix results of other weights."""
    shipped = shipped_digests(spec)
    for manifest in dict.fromkeys([Path("results") / spec.name / WEIGHTS_FILE, out / WEIGHTS_FILE]):
        recorded = json.loads(manifest.read_text()) if manifest.is_file() else {}
        for run, _ in training_runs(spec):
            if run.label in shipped and recorded.get(run.label, shipped[run.label]) != shipped[run.label]:
                raise SymnavError(
                    f"the weights of {run.label} in '{run.shipped(spec)}' have SHA-256 {shipped[run.label][:12]}..., "
                    f"but '{manifest}' records {recorded[run.label][:12]}... for them, so they are not the weights "
                    f"its results were made with; restore the shipped file (git checkout {run.shipped(spec)}), or, "
                    f"for new weights on purpose, delete that entry and {eval_folder(manifest.parent, run)}.")
    return shipped


def _record_weights(spec: BenchmarkSpec, out: Path, digests: dict[str, str]) -> None:
    """Write ``digests`` into ``out/weights.json``; what ``out`` holds of a run whose weights changed since (a run
    trained anew) is deleted first: its evaluations, its critic analyses, and the symmetry and goal tables and the
    path figure, which include every network. An evaluation folder would refuse the new weights anyway
    (``evaluate``)."""
    marker = out / WEIGHTS_FILE
    before = json.loads(marker.read_text()) if marker.is_file() else {}
    changed = [run for run, _ in training_runs(spec)
               if run.label in before and run.label in digests and before[run.label] != digests[run.label]]
    for run in changed:
        shutil.rmtree(eval_folder(out, run), ignore_errors=True)
    if changed:
        policies = {run.policy for run in changed}
        stale = [f for f in (out / "analysis").glob("*/*") if f.suffix in (".json", ".png")
                 and (f.stem in ("symmetry", "goals") or f.stem.removeprefix("critic-") in policies)]
        for path in [*stale, out / "figures" / "paths.png"]:
            path.unlink(missing_ok=True)
    atomic_write_json(marker, {**before, **digests})


def _refuse_incomplete(spec: BenchmarkSpec, out: Path, results: tables.Results) -> None:
    """Stop before the analysis when an evaluation episode failed: the other evaluations are kept, and no report,
    ``results.json`` or ``tables.md`` claims a complete benchmark (one from an earlier run is deleted)."""
    incomplete = {(c, test): r for (c, test), r in results.items() if not r["complete"]}
    if not incomplete:
        return
    for name in ("report.html", "results.json", "tables.md"):
        (out / name).unlink(missing_ok=True)
    failed = sum(r["summary"]["failed"] for r in incomplete.values())
    where = "; ".join(f"{c.label} on {test}: {r['summary']['failed']} (see {eval_folder(out, c, test)}/failed.jsonl)"
                      for (c, test), r in incomplete.items())
    raise SymnavError(f"{failed} evaluation episodes failed, so benchmark '{spec.name}' is incomplete and no report "
                      f"was written ({where}); fix the cause and run the same command again to retry them.")


def _identity(spec: BenchmarkSpec) -> dict:
    """What the results in a benchmark's folder depend on: its name, T, runs, agent and training recipe. The
    tables, analyses and orderings may change (each evaluation folder guards its own episodes), and so may where
    runs train and are shipped."""
    training = replace(spec.training, runs=(), train_dir="", checkpoints="")
    return {"name": spec.name, "steps": spec.steps, "seeds": spec.seeds, "agent": to_dict(spec.agent),
            "training": to_dict(training)}


def claim(out: str | Path, spec: BenchmarkSpec) -> Path:
    """``out``, refused if it holds another benchmark's results (its ``benchmark.json`` has another identity,
    :func:`_identity`; a file written before a setting existed has that setting's default)."""
    out = ensure_writable_dir(out)
    marker = out / "benchmark.json"
    if marker.exists() and _identity(from_dict(BenchmarkSpec, json.loads(marker.read_text()))) != _identity(spec):
        raise SymnavError(f"output folder '{out}' holds a different benchmark (its benchmark.json differs); choose "
                          f"another output folder or delete that one.")
    atomic_write_json(marker, to_dict(spec))
    return out


def _now() -> str:
    return datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC")


def _cached_json(path: Path, compute: Callable[..., dict], *args: object, **kwargs: object) -> dict:
    """``compute(*args, **kwargs)``, kept in the JSON file ``path`` (computed only if the file is missing)."""
    if not path.is_file():
        atomic_write_json(path, compute(*args, **kwargs))
    return json.loads(path.read_text())


def _model(spec: BenchmarkSpec, contender: Contender) -> torch.nn.Module:
    return load_policy(contender.checkpoint(spec), expected_name=contender.policy)[0].eval()


def _analyse(spec: BenchmarkSpec, out: Path) -> dict:
    """Per Table 2 test set: the critic analysis of every critic policy, and the symmetry table and the goal choice
    of every network, on states of the evaluation episodes of ``analysis.states_from``; nothing (no states either)
    without critic and symmetry policies."""
    a, t2 = spec.analysis, spec.table2
    critic: dict[str, dict] = {}
    symmetry: dict[str, dict] = {}
    goals: dict[str, dict] = {}
    if not (a.critic_policies or a.symmetry_policies):
        return {"critic": critic, "symmetry": symmetry, "goals": goals}
    source = contenders(spec, a.states_from, t2.trained_on)[0]
    critics = [c for p in a.critic_policies for c in contenders(spec, p, t2.trained_on)]
    models = {c.label: _model(spec, c) for p in {*a.critic_policies, *a.symmetry_policies}
              for c in contenders(spec, p, t2.trained_on)}
    symmetric = {c.label: models[c.label] for p in a.symmetry_policies for c in contenders(spec, p, t2.trained_on)}
    for test in t2.tests:
        folder = out / "analysis" / test.replace(":", "_")
        count = min(a.episodes, len(episodes(test)))
        states = cached_states(folder / "states.safetensors", eval_config(spec, source, test), list(range(count)),
                               a.states)
        critic[test] = {}
        for c in critics:
            result = _cached_json(folder / f"critic-{c.policy}.json", critic_rotation_analysis, models[c.label],
                                  states["states"], a.rotations)
            heatmap = folder / f"critic-{c.policy}.png"
            if not heatmap.is_file():
                save_heatmap(heatmap, np.asarray(result["cosine_similarity"]), f"{c.policy} on {test}: "
                             f"{result['cosine_similarity_mean_off_diagonal']:.2f} off the diagonal")
            critic[test][c.label] = result
        if symmetric:
            symmetry[test] = _cached_json(folder / "symmetry.json", symmetry_table, symmetric, states["states"],
                                          states["frontiers"], degrees=a.angle_deg)
            goals[test] = _cached_json(folder / "goals.json", goal_table, symmetric, states["states"],
                                       states["frontiers"])
    return {"critic": critic, "symmetry": symmetry, "goals": goals}


def _curves(spec: BenchmarkSpec, results: tables.Results, labelled: list[tuple[str, Contender]],
            test: str) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """Per contender the (runs, steps) mean area curves on ``test``."""
    series, steps = {}, None
    for name, c in labelled:
        records = results[(c, test)]["episodes"]
        steps = np.array([s for s, _ in records[0]["area_seen_m2"]])
        runs = [np.mean([[a for _, a in r["area_seen_m2"]] for r in records if r["seed"] == seed], axis=0)
                for seed in range(spec.seeds)]
        series[name] = np.array(runs)
    return series, steps


def _save_png(out: Path, name: str, png: bytes, title: str, caption: str = "") -> Image:
    path = ensure_writable_dir(out / "figures") / name
    if not (path.is_file() and path.read_bytes() == png):
        atomic_write_bytes(path, png)
    return Image(title, png, caption)


def _paths(spec: BenchmarkSpec, out: Path) -> bytes:
    """The path figure: the explored map and trajectory of each policy on the chosen episodes (run 0)."""
    cached = out / "figures" / "paths.png"
    if cached.is_file():
        return cached.read_bytes()
    p, trained_on = spec.paths, spec.table2.trained_on
    rows = []
    for index in p.episodes:
        row = []
        for c in (contenders(spec, name, trained_on)[0] for name in p.policies):
            explorer, record = replay(eval_config(spec, c, p.scenes), 0, index)
            row.append((f"{c.label}, {p.scenes} #{index}", explorer.scene, explorer.sim.seen.copy(),
                        record.true_path[:, :2], record.final_area_m2))
        rows.append(row)
    return figures.path_grid(rows)


def _layouts(spec: BenchmarkSpec) -> bytes:
    """Sample layouts of every domain: the first distinct scenes of each split."""
    domains = {}
    for split in spec.paths.layouts:
        names = list(dict.fromkeys(e.scene for e in episodes(split)))[: spec.paths.layouts_per_domain]
        domains[split] = [load_scene(name) for name in names]
    return figures.layouts(domains)


def _machine() -> str:
    return (f"{platform.platform()}, {os.cpu_count()} CPU cores ({platform.processor() or platform.machine()}), "
            f"Python {platform.python_version()}, torch {torch.__version__}, "
            f"{'CUDA ' + torch.version.cuda if torch.cuda.is_available() else 'no GPU'}")


def _sections(spec: BenchmarkSpec, path: Path, out: Path, results: tables.Results, analysis: dict,
              overrides: list[str]) -> list[Section]:
    t2, ab, ap = spec.table2, spec.ablation, spec.appendix
    first = {p: contenders(spec, p, t2.trained_on)[0] for p in {*t2.policies, *ab.policies}}
    command = " ".join(["symnav reproduce", str(path), "--out", str(out), *(f"--set {o}" for o in overrides)])

    budgets = []
    for run, scenes in training_runs(spec):
        stages = export_stages(run.shipped(spec))
        steps = " + ".join(f"{stage['steps']:,} {stage['run'].get('algorithm', LEGACY_ALGORITHM)}" for stage in stages)
        hours = sum(stage.get("wall_s", float("nan")) for stage in stages) / 3600
        budgets.append([run.label, scenes, steps, f"{hours:.2f}", str(stages[-1]["run"]["envs"])])
    setup = Section("Set-up", text=f"Command, run on {_machine()}.\n\nEvery area is the mean over a split's "
                    f"episodes of the area seen at T={spec.steps} (m2), as mean ± standard deviation (ddof 1) over "
                    f"{spec.seeds} runs (evaluation seeds); noise {'on' if spec.agent.sim.noise else 'off'}, "
                    f"pose from {spec.agent.mapper.pose_mode}.",
                    code=command + "\n\n" + path.read_text(),
                    tables=[Table("Training runs", ["run", "trained on", "steps", "wall time (h)", "environments"],
                                  budgets)])

    # every training seed where Table 2 evaluates them all (evaluations), else the first
    groups = {p: contenders(spec, p, t2.trained_on, all_seeds=p in t2.policies) for p in first}
    rows = [(f"{p} (training seed {first[p].seed})" if len(groups[p]) > 1 else
             f"{p} (privileged: sees the true floor)" if p in PRIVILEGED else p, [first[p]]) for p in t2.policies]
    rows += [(f"{p} (training seeds {', '.join(str(c.seed) for c in groups[p])})", groups[p])
             for p in t2.policies if len(groups[p]) > 1]
    table2 = tables.area_table(
        tables.area_title(f"trained on {t2.trained_on} (the paper's Table 2)", spec.steps), rows, list(t2.tests),
        results, paper=tables.paper_table2_column([name for name, _ in rows]),
        note="paper: trained on Gibson, tested on Gibson / MP3D. A row over training seeds gives the mean ± std of "
             "the seeds' means.")

    recipes = [(f"{spec.name} ({recipe_title(spec.training)})", results), *compared_results(spec, out)]
    declared = [(o.claim, ordering_rows(spec, o), list(o.tests)) for o in spec.orderings]
    orderings = [Section("The paper's orderings", tables=[tables.orderings_table(declared, recipes)], text=(
        "The orderings of the benchmark file, under this benchmark's recipe" + (
            " and beside it under the recipes of " + ", ".join(name for name, _ in recipes[1:])
            if len(recipes) > 1 else "") + "."))] if declared else []
    side_by_side = [Section("Both recipes side by side", tables=[tables.recipes_table(
        tables.area_title(f"trained on {t2.trained_on} (the paper's Table 2), by recipe", spec.steps), rows,
        list(t2.tests), recipes)])] if len(recipes) > 1 else []

    ablation_section = []
    if ab.policies:
        curve_images = []
        for test in t2.tests:
            series, steps = _curves(spec, results, [(p, first[p]) for p in ab.policies], test)
            name = f"ablation-{test.replace('/', '-').replace(':', '_')}.png"
            curve_images.append(_save_png(out, name, figures.coverage_curves(series, steps, f"Area seen on {test}"),
                                          f"Area against step on {test}",
                                          "mean over runs, band: one standard deviation"))
        ablation_section = [Section("Ablation: area against time", images=curve_images, columns=2, tables=[
            tables.area_table(tables.area_title(f"trained on {t2.trained_on}", spec.steps, "Ablation"),
                              [(first[p].label, [first[p]]) for p in ab.policies], list(t2.tests), results)])]

    appendix_rows = [(f"{p} trained on {domain}", contenders(spec, p, domain)[:1])
                     for domain in (ap.trained_on, t2.trained_on) for p in ap.policies]
    appendix = Section(f"Appendix: trained on {ap.trained_on}", tables=[tables.area_table(
        tables.area_title(f"trained on {ap.trained_on} beside {t2.trained_on}", spec.steps, "Appendix"),
        appendix_rows, list(ap.tests), results,
        paper={f"{p} trained on {ap.trained_on}": str(v) for p, v in tables.PAPER_MP3D_TRAINED.items()},
        note="paper: trained on MP3D, tested on MP3D.")])

    critic, symmetry = [], []
    if spec.analysis.critic_policies:
        heatmaps = [Image(f"{label} on {test}", (out / "analysis" / test.replace(":", "_") /
                                                 f"critic-{label.split('@')[0]}.png").read_bytes(),
                          figures.heatmap_caption(result["cosine_similarity"]))
                    for test in t2.tests for label, result in analysis["critic"][test].items()]
        critic = [Section("Critic invariance (the paper's appendix)", tables=tables.critic_tables(
            analysis["critic"], list(t2.tests)), images=heatmaps, columns=len(spec.analysis.critic_policies))]
    if spec.analysis.symmetry_policies:
        symmetry = [Section("Symmetries measured (the paper's Table 1)", tables=[
            tables.symmetry_table(analysis["symmetry"][test], test, spec.analysis.angle_deg) for test in t2.tests]),
                    Section("What the actors learned to choose", tables=[
            tables.goal_choice_table(analysis["goals"][test], test) for test in t2.tests])]

    images = [_save_png(out, "paths.png", _paths(spec, out), f"Paths on {spec.paths.scenes}",
                        "explored map (blue), obstacles, true trajectory (red), start (green), area in the corner")
              ] if spec.paths.policies else []
    images += [_save_png(out, "layouts.png", _layouts(spec), "Sample layouts of each domain",
                         "navigable cells white, obstacles dark grey")] if spec.paths.layouts else []
    pictures = [Section("Paths and layouts", images=images)] if images else []
    departures = Section("Where symnav departs from the paper", text=DEPARTURES + (
        "\n\n" + IMITATION_DEPARTURE if any(a.teacher for a in spec.training.algorithms()) else ""))
    return [setup, Section("Table 2", tables=[table2]), *_explorer_sections(spec, results), *side_by_side,
            *orderings, *ablation_section, *([appendix] if ap.policies else []), *critic, *symmetry, *pictures,
            departures]


def _explorer_sections(spec: BenchmarkSpec, results: tables.Results) -> list[Section]:
    """The explorer with each predictor seed, and over the seeds of each architecture, beside the baseline on the
    Table 2 tests, in Table 2's columns; their paired ratios; and the must-hold rule of the default architecture
    (docs/experiments.md, "Benchmarking the explorers"). Nothing without ``explorers.runs``."""
    e, tests = spec.explorers, list(spec.table2.tests)
    if not e.runs:
        return []
    base, groups = baseline(spec), dict(explorer_rows(spec))
    rows = [(base.label, [base])]
    for arch, group in groups.items():
        rows += [(c.label, [c]) for c in group]
        if len(group) > 1:
            rows.append((f"{e.policy}[{arch}] (seeds {', '.join(str(c.seed) for c in group)})", group))
    area = tables.area_table(tables.area_title(f"{e.policy} with each gain predictor", spec.steps, "Explorers"), rows,
                             tests, results, paper=tables.paper_table2_column([name for name, _ in rows]),
                             note="POLICY[ARCH#K]: the predictor of architecture ARCH trained with seed K. A row over "
                             "seeds gives the mean ± std of the seeds' means.")
    paired = tables.paired_table(f"Explorers: paired ratio over {base.label}", rows, base, tests, results)
    rule = tables.must_hold_table(f"{e.policy}[{e.default}]", groups[e.default], base, tests, results, e.worst_ratio)
    return [Section("Explorers", tables=[area, paired]), Section("Must hold", tables=[rule])]


def compared_results(spec: BenchmarkSpec, out: Path) -> list[tuple[str, tables.Results]]:
    """``(name, results)`` per recipe of the benchmarks of ``compare`` whose folders hold results (their
    ``results.json``, with the coverage ratio computed from the floors where it predates it); benchmarks of one
    recipe share a column (``paper`` and ``paper-large``: PPO only on other tests), the first folder's record kept
    where two hold the same contender and test. Another folder is left out of the report."""
    merged: dict[str, tuple[list[str], tables.Results]] = {}
    for folder in map(Path, spec.compare):
        if folder.resolve() == out.resolve() or not (folder / "results.json").is_file():
            print(f"note: the report leaves out {folder}, which holds no results of another benchmark yet",
                  file=sys.stderr)
            continue
        other = from_dict(BenchmarkSpec, json.loads((folder / "benchmark.json").read_text()))
        records = json.loads((folder / "results.json").read_text())
        names, results = merged.setdefault(recipe_title(other.training), ([], {}))
        names.append(other.name)
        for r in records:
            contender = Contender(r["policy"], r["trained_on"], r["training_seed"], r.get("predictor"))
            results.setdefault((contender, r["test"]), completed(r))
    return [(f"{' + '.join(names)} ({recipe})", results) for recipe, (names, results) in merged.items()]

