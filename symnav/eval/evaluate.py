"""``symnav evaluate``: every episode of a split once per seed, in parallel workers, resumable (docs/design.md,
"Evaluation").

A run is one pass over the split's fixed episode list with one seed; the paper's "five runs" are seeds 0..4. Each
finished episode is appended to ``DIR/episodes.jsonl`` at once (:mod:`symnav.eval.jobs`, the log and worker pool
that the soak run shares), so a killed evaluation loses only the episodes in flight and the same command finishes
the rest. An episode that raises is appended to ``DIR/failed.jsonl`` instead (its scene, start, seed, index, error
and traceback) and the others go on; the same command retries it, because only ``episodes.jsonl`` counts as done
(``failed.jsonl`` keeps every failed attempt).

``DIR/results.json`` is written when every episode has run once: ``{"config", "complete", "episodes": [{"scene",
"start", "seed", "area_seen_m2", "final_area_m2", "seeable_m2", "final_coverage"}], "failed": [{"scene", "start",
"seed", "index", "error"}], "summary": {"per_seed_mean", "mean", "std", "ddof", "episodes", "failed", "coverage":
{"per_seed_mean", "mean", "std"}}}``, where ``std`` is the sample standard deviation (ddof 1) over the seeds' mean
final areas, and ``coverage`` the same of the coverage ratio, the area seen over the floor's seeable area
(:mod:`symnav.eval.coverage`; records of a log written before the ratio existed get it from their floor).
``complete`` is False when an episode failed: the summary is then over the finished episodes only (a seed with none
has a ``per_seed_mean`` of null) and says how many failed.
"""

from __future__ import annotations

import json
import os
import traceback
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import torch
from tqdm import tqdm

from symnav.config import from_dict, to_dict
from symnav.env import AgentConfig, EpisodeRecord, EpisodeRun, Explorer
from symnav.errors import SymnavError
from symnav.eval.coverage import coverage_fields, with_coverage
from symnav.eval.jobs import append_record, read_log, run_jobs
from symnav.io import atomic_write_json, ensure_writable_dir
from symnav.policy import WEIGHTS_OPTIONS, GlobalPolicy, make_policy, weights_sha256
from symnav.policy.learned import NetworkPolicy, decide_together
from symnav.task import task_field
from symnav.world import episodes, load_scene

DDOF = 1


@dataclass
class EvalConfig:
    """What an evaluation run is; two runs with equal configs may share an output folder."""

    policy: str
    scenes: str
    seeds: int = 5
    steps: int = task_field("episode_steps")  # T
    checkpoint: str | None = None
    deterministic: bool = False
    early: bool = False  # the policy also decides when its goal is reached, blocked or unreachable
    batch: int = 1  # episodes one worker steps in lockstep, a learned network's decisions in one forward pass
    options: dict[str, Any] = field(default_factory=dict)  # the policy's own settings (make_policy's options)
    agent: AgentConfig = field(default_factory=AgentConfig)


def episode_seed(seed: int, index: int) -> int:
    """The simulator's seed for episode ``index`` of run ``seed`` (independent streams per pair)."""
    return int(np.random.SeedSequence([seed, index]).generate_state(1)[0])


def replay(
    cfg: EvalConfig, seed: int, index: int, policy: GlobalPolicy | None = None
) -> tuple[Explorer, EpisodeRecord]:
    """Episode ``index`` of run ``seed`` exactly as the evaluation runs it (deterministic), through ``policy``
    when given (e.g. a wrapper of the configured policy that records its inputs); returns the finished explorer
    (its maps, seen grid) and the episode record."""
    with _one_torch_thread():
        run = start_episode(cfg, seed, index, policy or _make_policy(cfg))
        return run.explorer, run.finish()


def start_episode(cfg: EvalConfig, seed: int, index: int, policy: GlobalPolicy) -> EpisodeRun:
    """Episode ``index`` of run ``seed`` at its start, with ``policy``: its simulator and the policy's draws seeded
    from the pair, as every evaluation runs it."""
    episode = episodes(cfg.scenes)[index]
    explorer = Explorer(load_scene(episode.scene), episode, cfg.agent, episode_seed(seed, index))
    return EpisodeRun(explorer, policy, np.random.default_rng([seed, index, 1]), cfg.steps)


def _make_policy(cfg: EvalConfig) -> GlobalPolicy:
    return make_policy(
        cfg.policy, checkpoint=cfg.checkpoint, deterministic=cfg.deterministic or None, early=cfg.early or None,
        **cfg.options,
    )


@contextmanager
def _one_torch_thread() -> Iterator[None]:
    """Run an episode on one torch thread: a decision is one small forward pass, and episodes run in parallel as
    processes. Two threads beside other work made that pass 3-6 times slower here (the outputs are the same)."""
    previous = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        yield
    finally:
        torch.set_num_threads(previous)


def run_group(cfg_dict: dict, keys: list[tuple[int, int]]) -> list[dict]:
    """The records of episodes ``keys`` (seed, index), stepped in lockstep in this process: at each step every
    episode's context, then one forward pass for the decisions of a learned network
    (:func:`~symnav.policy.learned.decide_together`; alone, an episode runs exactly as :func:`replay` runs it),
    then every episode's step. An episode that raises gives a failure record (``"failed": true``, its error and
    traceback) instead, and the others go on, so that one bad episode never ends the evaluation; a batched forward
    that raises fails the episodes deciding in it."""
    cfg = from_dict(EvalConfig, cfg_dict)
    split = episodes(cfg.scenes)
    records: dict[tuple[int, int], dict] = {}
    runs: dict[tuple[int, int], EpisodeRun] = {}

    def fail(key: tuple[int, int], err: Exception) -> None:
        episode = split[key[1]]
        records[key] = {
            "scene": episode.scene, "start": list(episode.start), "seed": key[0], "index": key[1], "failed": True,
            "error": f"{type(err).__name__}: {err}", "traceback": traceback.format_exc(),
        }  # fmt: skip
        runs.pop(key, None)

    with _one_torch_thread():
        first: GlobalPolicy | None = None
        for seed, index in keys:
            try:
                policy = first.for_another_episode() if isinstance(first, NetworkPolicy) else _make_policy(cfg)
                first = first or policy
                run = start_episode(cfg, seed, index, policy)
                if run.done:
                    records[seed, index] = _record(cfg, (seed, index), run)
                else:
                    runs[seed, index] = run
            except Exception as err:  # recorded in failed.jsonl and counted in the summary, never dropped
                fail((seed, index), err)
        while runs:
            contexts = {}
            for key, run in list(runs.items()):
                try:
                    contexts[key] = run.context()
                except Exception as err:
                    fail(key, err)
            together = [k for k in contexts if runs[k].deciding and isinstance(runs[k].policy, NetworkPolicy)]
            decided = {}
            try:
                if together:
                    goals = decide_together([runs[k].policy for k in together], [contexts[k] for k in together])
                    decided = dict(zip(together, goals, strict=True))
            except Exception as err:
                for key in together:
                    fail(key, err)
            for key in [k for k in contexts if k in runs]:
                try:
                    runs[key].step(contexts[key], decided.get(key))
                    if runs[key].done:
                        records[key] = _record(cfg, key, runs.pop(key))
                except Exception as err:
                    fail(key, err)
    return [records[key] for key in keys]


def _record(cfg: EvalConfig, key: tuple[int, int], run: EpisodeRun) -> dict:
    """The record of finished episode ``key`` (seed, index)."""
    explorer, record = run.explorer, run.record()
    return {
        "scene": explorer.episode.scene,
        "start": list(explorer.episode.start),
        "seed": key[0],
        "index": key[1],
        "area_seen_m2": [[s, round(a, 4)] for s, a in record.area_seen_m2],
        "final_area_m2": round(record.final_area_m2, 4),
        **coverage_fields(explorer.scene, record.final_area_m2, cfg.agent.sim),
        "final_pose_error_m": record.pose_error_m,
    }


def _run_job(job: tuple[dict, list[tuple[int, int]]]) -> list[dict]:
    return run_group(*job)


def _over_seeds(records: list[dict], seeds: int, key: str) -> dict:
    """Each seed's mean of ``key`` over its records (None for a seed without any), and their mean and std."""
    values = [[r[key] for r in records if r["seed"] == s] for s in range(seeds)]
    per_seed = [float(np.mean(v)) if v else None for v in values]
    means = [m for m in per_seed if m is not None]
    return {
        "per_seed_mean": per_seed,
        "mean": float(np.mean(means)) if means else None,
        "std": float(np.std(means, ddof=DDOF)) if len(means) > DDOF else 0.0,
    }


def summarise(records: list[dict], seeds: int, failed: int = 0) -> dict:
    """Mean and std over the seeds of each seed's mean final area, and under ``coverage`` of its mean coverage
    ratio, over the finished ``records`` (with their coverage fields); ``failed`` episodes are counted, and a seed
    without a finished episode has a mean of None and is left out."""
    return {**_over_seeds(records, seeds, "final_area_m2"), "ddof": DDOF, "episodes": len(records),
            "failed": failed, "coverage": _over_seeds(records, seeds, "final_coverage")}


def completed(result: dict) -> dict:
    """An evaluation's results (``results.json``, or a record of a benchmark's) with the coverage ratio in every
    episode record and in the summary, computed from the floors where it was written without."""
    if "coverage" in result["summary"]:
        return result
    config = result["config"]
    records = with_coverage(result["episodes"], from_dict(AgentConfig, config["agent"]).sim)
    seeds = config["seeds"]
    return {**result, "episodes": records, "summary": summarise(records, seeds, result["summary"].get("failed", 0))}


def eval_identity(cfg: EvalConfig) -> dict:
    """What makes two evaluations the same: the config, and for a policy with weights the SHA-256 of its weights
    (what an evaluation writes as its ``config.json``)."""
    cfg_dict = to_dict(cfg)
    digest = weights_sha256(cfg.policy, cfg.checkpoint, cfg.options)
    return cfg_dict if digest is None else {**cfg_dict, "weights_sha256": digest}


def comparable(identity: dict) -> dict:
    """An identity (a ``config.json``) normalised for comparing: the defaults of settings added since it was
    written (:func:`_with_defaults`), and no folder of the weights where their SHA-256 says what they are
    (:func:`_same_weights_anywhere`). Two evaluations are the same when these are equal."""
    return _same_weights_anywhere(_with_defaults(identity))


def _same_weights_anywhere(identity: dict) -> dict:
    """An identity without the checkpoint's folder, nor the folder of the option that names the policy's weights
    (:data:`~symnav.policy.WEIGHTS_OPTIONS`), where the weights' SHA-256 says what they are: the same weights moved
    to another folder (shipped into the checkpoint layout) resume the same evaluation."""
    if not identity.get("weights_sha256"):
        return identity
    option = WEIGHTS_OPTIONS.get(identity.get("policy"))
    options = {key: value for key, value in identity.get("options", {}).items() if key != option}
    return {**identity, "checkpoint": None, "options": options}


def _with_defaults(stored: dict) -> dict:
    """A stored identity with the defaults of settings added since it was written (a new setting's default keeps
    the behaviour from before it existed), so that the same evaluation still resumes; unchanged if it does not
    read as an :class:`EvalConfig`."""
    extra = {key: stored[key] for key in ("weights_sha256", "shard") if key in stored}
    try:
        config = to_dict(from_dict(EvalConfig, {k: v for k, v in stored.items() if k not in extra}))
    except SymnavError:
        return stored
    return {**config, **extra}


def parse_shard(text: str) -> tuple[int, int]:
    """``"K/N"`` as ``(K, N)``: the K-th (from 0) of N disjoint parts of an evaluation's episodes."""
    try:
        k, n = (int(v) for v in text.split("/"))
    except ValueError:
        raise SymnavError(
            f"shard '{text}' is not K/N; give the part's number and the number of parts, e.g. 0/4."
        ) from None
    if not (n >= 1 and 0 <= k < n):
        raise SymnavError(f"shard '{text}' is not one of N parts numbered 0 to N-1; give K/N with 0 <= K < N.")
    return k, n


def shard_groups(
    seeds: int, count: int, shard: tuple[int, int] = (0, 1), batch: int = 1
) -> list[list[tuple[int, int]]]:
    """The (seed, episode index) pairs of shard ``(k, n)`` in their lockstep groups: the evaluation's order cut
    into groups of ``batch`` consecutive pairs, and every n-th group from the k-th, so that the parts are
    disjoint, cover it, share its slow and fast episodes alike, and batch every episode with the same others as
    an unsharded run does."""
    pairs = [(s, i) for s in range(seeds) for i in range(count)]
    k, n = shard
    return [pairs[a : a + batch] for a in range(0, len(pairs), batch)][k::n]


def evaluate(
    cfg: EvalConfig,
    out: str | Path,
    workers: int | None = None,
    progress: bool = True,
    shard: tuple[int, int] = (0, 1),
) -> dict:
    """Run (or finish) the evaluation ``cfg`` into ``out`` and return the results; with ``shard`` (k, n) only its
    k-th of n parts (:func:`shard_groups`; :func:`merge` joins the parts' folders)."""
    if cfg.seeds <= 0:
        raise SymnavError(f"seeds = {cfg.seeds} is not a positive number of runs; give 1 or more.")
    if cfg.batch <= 0:
        raise SymnavError(f"batch = {cfg.batch} is not a positive number of episodes; give 1 (no batching) or more.")
    split = episodes(cfg.scenes)
    _make_policy(cfg)  # fail early
    out = ensure_writable_dir(out)
    cfg_dict = to_dict(cfg)
    wanted = eval_identity(cfg)
    if shard != (0, 1):
        wanted = {**wanted, "shard": list(shard)}
    config_path, log_path = out / "config.json", out / "episodes.jsonl"
    if config_path.exists():
        stored, expected = comparable(json.loads(config_path.read_text())), comparable(wanted)
        if stored != expected:
            what = ("an evaluation of other weights of this policy (retrained since?)"
                    if {**stored, "weights_sha256": None} == {**expected, "weights_sha256": None}
                    else "a different evaluation (its config.json differs)")
            raise SymnavError(f"output folder '{out}' holds {what}; choose another output folder or delete that one.")
    else:
        atomic_write_json(config_path, wanted)
    done = {(r["seed"], r["index"]): r for r in read_log(log_path)}
    failed: dict[tuple[int, int], dict] = {}
    groups = shard_groups(cfg.seeds, len(split), shard, cfg.batch)
    keys = [key for group in groups for key in group]
    # a group is run whole again when any of its episodes is missing, so that each batches with the same others
    jobs = [(cfg_dict, group) for group in groups if any(key not in done for key in group)]
    workers = max(1, min(workers or os.cpu_count() or 1, len(jobs) or 1))
    bar = tqdm(total=len(keys), initial=len(done), disable=not progress, unit="ep",
               desc=f"{cfg.policy} on {cfg.scenes}")
    with log_path.open("a") as log, bar:
        finished = run_jobs(_run_job, jobs, workers)
        for record in (r for group in finished for r in group if (r["seed"], r["index"]) not in done):
            key = (record["seed"], record["index"])
            if record.get("failed"):
                with (out / "failed.jsonl").open("a") as failures:
                    append_record(failures, record)
                failed[key] = record
            else:
                append_record(log, record)
                done[key] = record
            bar.update()
            if done:
                bar.set_postfix(area=f"{np.mean([r['final_area_m2'] for r in done.values()]):.1f}", failed=len(failed))
    records = [done[key] for key in keys if key in done]
    failures = [{k: failed[key][k] for k in ("scene", "start", "seed", "index", "error")} for key in keys
                if key in failed]
    return _write_results(out, wanted, records, failures, cfg.seeds)


def _write_results(out: Path, identity: dict, records: list[dict], failures: list[dict], seeds: int) -> dict:
    records = with_coverage(records, from_dict(AgentConfig, identity["agent"]).sim)
    results = {"config": identity, "complete": not failures, "episodes": records, "failed": failures,
               "summary": summarise(records, seeds, failed=len(failures))}
    atomic_write_json(out / "results.json", results)
    return results


def merge(out: str | Path, folders: list[str | Path]) -> dict:
    """Join the folders of all N shards of one evaluation into ``out``: the ``results.json`` (and
    ``config.json``) one unsharded run writes, bit for bit. Refused unless the folders are the parts 0 .. N-1 of the
    same evaluation, each once and complete."""
    parts: dict[int, dict] = {}
    base, count = None, None
    for folder in map(Path, folders):
        try:
            results = json.loads((folder / "results.json").read_text())
        except (OSError, ValueError):
            raise SymnavError(
                f"'{folder}' holds no finished evaluation (results.json); finish that shard first."
            ) from None
        identity = dict(results["config"])
        k, n = identity.pop("shard", [0, 1])
        if base is None:
            base, count = identity, n
        if identity != base or n != count:
            raise SymnavError(f"'{folder}' is a shard of another evaluation than '{folders[0]}'; merge the shards "
                              "of one evaluation only.")
        if k in parts:
            raise SymnavError(f"'{folder}' is shard {k}/{n} again; give each shard's folder once.")
        if not results["complete"]:
            raise SymnavError(f"shard '{folder}' has failed episodes; run it again to retry them, then merge.")
        parts[k] = results
    missing = sorted(set(range(count)) - set(parts))
    if missing:
        raise SymnavError(f"the shards {', '.join(f'{k}/{count}' for k in missing)} are missing; merge all {count}.")
    seeds = base["seeds"]
    split = episodes(base["scenes"])
    found = {(r["seed"], r["index"]): r for part in parts.values() for r in part["episodes"]}
    records = [found[key] for group in shard_groups(seeds, len(split)) for key in group]
    out = ensure_writable_dir(out)
    atomic_write_json(out / "config.json", base)
    return _write_results(out, base, records, [], seeds)
