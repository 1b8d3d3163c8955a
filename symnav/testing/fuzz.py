"""Fuzzing the whole agent stack on generated floors, with hypothesis (docs/reliability.md,
"Reliability").

:func:`cases` is the hypothesis strategy of one episode (:class:`FuzzCase`): a floor (:func:`floors`), a start
(:func:`starts`), a global policy (every registered one, the learned ones with their shipped weights, plus
:class:`AwkwardGoals`, which gives the navigator the goals a policy should never give), noise on or off, a pose
mode, a mapper map size (small maps put the agent off the map's edge within a few metres) and a length. Every
choice is a hypothesis draw (pixel noise and a maze's corridors come from a drawn seed), so a failing case shrinks
to a small floor, a short episode and the first of each list of choices. :func:`run_case` runs the episode
through :class:`~symnav.env.Explorer` and checks the issue's properties after every step: no exception, the area
seen never decreases, the true and estimated poses stay finite, the true agent's disk overlaps no obstacle, the
step count is exact.

Floors (:class:`Floor`, built by :func:`build_floor`):

- ROS map_server rasters written by :func:`~symnav.world.rosmap.save_rosmap` and read back by
  :func:`~symnav.world.rosmap.load_rosmap` at 2.5, 5 or 10 cm per pixel: rooms with speckle noise (occupied and
  unknown pixels), one-pixel walls with one-pixel gaps, unknown (grey) regions, huge open halls, mazes of narrow
  corridors and floors of several disconnected parts;
- procedural buildings at the edges of their parameters: each family alone, the smallest and largest area bands,
  the thinnest and thickest walls, no margin.

Profiles: ``ci`` (the test suite's slice: derandomized, no example database, so CI is reproducible) and
``campaign`` (scripts/fuzz.py, :func:`campaign`); both without a deadline (an episode takes what it takes).
"""

from __future__ import annotations

import collections
import math
import tempfile
import time
import traceback
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import ClassVar

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import seed as hypothesis_seed
from hypothesis import strategies as st
from scipy import ndimage

from symnav.env import AgentConfig, Explorer, run_episode
from symnav.errors import SymnavError
from symnav.io import atomic_write_bytes, atomic_write_json, ensure_writable_dir
from symnav.mapping import MapperConfig
from symnav.mapping.pose import POSE_MODES
from symnav.planning import NavStatus
from symnav.policy import LEARNED, POLICIES, make_policy
from symnav.policy.base import Cell, DecisionContext, GlobalPolicy
from symnav.sim import SimConfig
from symnav.sim.collision import clearance
from symnav.sim.motion import compose, relative
from symnav.task import TASK
from symnav.world import Episode, Scene, load_rosmap
from symnav.world.procedural import SMALL, LayoutPreset, generate_scene
from symnav.world.rosmap import save_rosmap

RASTERS = ("speckle", "thin", "unknown", "hall", "maze", "islands")
FLOORS = (*RASTERS, "procedural")
STARTS = ("uniform", "wall", "corner")
# odd sizes of 1, 2 and 4 windows: the smallest still holds the whole local window the learned policies need
MAP_SIZES = tuple(k * TASK.window + 1 for k in (1, 2, 4))
RESOLUTIONS = (0.05, 0.025, 0.1)
AWKWARD = "awkward-goals"
# the order hypothesis shrinks toward: the simplest policy first, the networks last
POLICY_CHOICES = ("random", *sorted(set(POLICIES) - set(LEARNED) - {"random"}), AWKWARD, *sorted(LEARNED))
FAMILIES = ("corridor", "flat", "open_office", "l_shaped")
AREA_BANDS = ((30.0, 36.0), (140.0, 150.0), (560.0, 600.0))
INTERIOR_WALLS = ((0.10, 0.10), (0.15, 0.15), (0.10, 0.15))

settings.register_profile("ci", derandomize=True, database=None, deadline=None, max_examples=10, print_blob=True,
                          suppress_health_check=[HealthCheck.too_slow])  # fmt: skip
settings.register_profile("campaign", derandomize=False, database=None, deadline=None, max_examples=500,
                          print_blob=True, suppress_health_check=[HealthCheck.too_slow])  # fmt: skip


@dataclass(frozen=True)
class Floor:
    """A generated floor: its ``kind`` (one of :data:`FLOORS`) and the drawn ``params`` :func:`build_floor` reads."""

    kind: str
    params: dict = field(default_factory=dict)


@dataclass(frozen=True)
class Start:
    """A start: anywhere navigable, next to a wall or in a corner (``kind``), the candidate cell at fraction ``at``
    of their raster order, facing ``heading``."""

    kind: str
    at: float
    heading: float


@dataclass(frozen=True)
class FuzzCase:
    """One generated episode; ``seed`` seeds the explorer (noise) and the policy."""

    floor: Floor
    start: Start
    policy: str
    noise: bool
    pose_mode: str
    map_size: int
    steps: int
    seed: int

    def to_json(self) -> dict:
        return asdict(self)

    @staticmethod
    def from_json(obj: dict) -> FuzzCase:
        return FuzzCase(**{**obj, "floor": Floor(**obj["floor"]), "start": Start(**obj["start"])})


@dataclass(frozen=True)
class Outcome:
    """What a case that held its properties did."""

    steps_done: int = 0
    refused: str = ""  # the SymnavError of a floor its generator or loader refused (no episode ran)
    off_map_steps: int = 0  # steps the pose estimate spent off the mapper's map (NavStatus.off_map)
    unreachable_steps: int = 0  # steps whose goal the navigator found unreachable


# ------------------------------------------------------------------------------------------------ strategies

_FRACTION = st.floats(0.0, 1.0)
# inner walls: (axis, where, door position, door width in m)
_INNER_WALLS = st.lists(st.tuples(st.integers(0, 1), _FRACTION, _FRACTION, st.floats(0.8, 1.2)), max_size=4)


@st.composite
def floors(draw: st.DrawFn, kinds: tuple[str, ...] = FLOORS) -> Floor:
    """A :class:`Floor` of one of ``kinds``; every parameter shrinks toward the plainest floor of its kind."""
    kind = draw(st.sampled_from(kinds))
    if kind == "procedural":
        return Floor(kind, {
            "family": draw(st.sampled_from(FAMILIES)), "area_band": draw(st.sampled_from(AREA_BANDS)),
            "interior_wall_m": draw(st.sampled_from(INTERIOR_WALLS)),
            "exterior_wall_m": draw(st.sampled_from((0.2, 0.1, 0.4))), "margin_m": draw(st.sampled_from((0.2, 0.0))),
            "purpose": draw(st.sampled_from(("office", "home"))), "edge": draw(st.booleans()),
            "seed": draw(st.integers(0, 2**31 - 1)),
        })  # fmt: skip
    p: dict = {"res": draw(st.sampled_from(RESOLUTIONS))}
    if kind == "maze":
        p |= {"cells": draw(st.integers(3, 8)), "corridor_m": draw(st.floats(0.45, 0.9)),
              "wall_m": draw(st.floats(0.05, 0.2)), "seed": draw(st.integers(0, 2**32 - 1))}  # fmt: skip
        return Floor(kind, p)
    if kind == "hall":  # 30-70 m a side: larger than the mapper's 48 m map
        side = st.floats(30.0, 70.0)
        p |= {"size_m": draw(st.tuples(side, side)), "inner": draw(_INNER_WALLS),
              "pillars": draw(st.lists(st.tuples(_FRACTION, _FRACTION), max_size=30))}  # fmt: skip
        return Floor(kind, p)
    side = st.floats(4.0, 16.0)
    p |= {"size_m": draw(st.tuples(side, side)), "inner": draw(_INNER_WALLS)}
    if kind == "speckle":  # (occupied and unknown pixel rates, their seed); None, the plainest floor: rooms alone
        noise = st.tuples(st.floats(0.0, 0.01), st.floats(0.0, 0.01), st.integers(0, 2**32 - 1))
        p["speckle"] = draw(st.none() | noise)
    elif kind == "thin":  # one-pixel gaps (too narrow for the agent, open to the camera), stray one-pixel walls
        strays = st.lists(st.tuples(_FRACTION, _FRACTION, _FRACTION, st.booleans()), max_size=10)
        p |= {"gaps": draw(st.lists(_FRACTION, max_size=40)), "strays": draw(strays)}
    elif kind == "unknown":
        p |= {"grey": draw(st.lists(st.tuples(_FRACTION, _FRACTION, _FRACTION, _FRACTION), min_size=1, max_size=4))}
    elif kind == "islands":  # 2-4 floors side by side, parted by grey (unknown, so solid) bands
        p |= {"band_m": draw(st.floats(0.05, 1.0)), "parts": draw(st.lists(_INNER_WALLS, min_size=1, max_size=3))}
    return Floor(kind, p)


def starts() -> st.SearchStrategy[Start]:
    return st.builds(Start, st.sampled_from(STARTS), _FRACTION, st.floats(-math.pi, math.pi))


@st.composite
def cases(
    draw: st.DrawFn,
    max_steps: int = 300,
    floor_kinds: tuple[str, ...] = FLOORS,
    policies: tuple[str, ...] = POLICY_CHOICES,
    pose_modes: tuple[str, ...] = POSE_MODES,
    noise: tuple[bool, ...] = (False, True),
) -> FuzzCase:
    """A :class:`FuzzCase` of 1 to ``max_steps`` steps, its choices drawn from the tuples given (pass one to pin
    a choice)."""
    return FuzzCase(
        floor=draw(floors(floor_kinds)), start=draw(starts()), policy=draw(st.sampled_from(policies)),
        noise=draw(st.sampled_from(noise)), pose_mode=draw(st.sampled_from(pose_modes)),
        map_size=draw(st.sampled_from(MAP_SIZES)),
        steps=draw(st.integers(1, max_steps)), seed=draw(st.integers(0, 2**31 - 1)),
    )  # fmt: skip


# ---------------------------------------------------------------------------------------------------------- floors


def _rooms(h: int, w: int, wall: int, inner, res: float) -> np.ndarray:
    """Occupied pixels of an ``h`` x ``w`` floor: an outer wall and the ``inner`` walls (axis, where and door as
    fractions of their free range, door width in m) of ``wall`` pixels."""
    occupied = np.zeros((h, w), bool)
    occupied[:wall], occupied[-wall:], occupied[:, :wall], occupied[:, -wall:] = True, True, True, True
    for axis, where, gap, door_m in inner:
        door = max(int(round(door_m / res)), 1)
        n, length = (h, w) if axis == 0 else (w, h)
        at = n // 5 + int(where * max(n - 2 * (n // 5) - wall, 0))  # in the middle three fifths
        start = wall + int(gap * max(length - door - 2 * wall, 0))
        line = np.ones(length, bool)
        line[start : start + door] = False
        if axis == 0:
            occupied[at : at + wall] |= line
        else:
            occupied[:, at : at + wall] |= line[:, None]
    return occupied


def _maze(rng: np.random.Generator, cells: int, corridor: int, wall: int) -> np.ndarray:
    """Occupied pixels of a perfect maze (randomised depth-first search) of ``cells`` x ``cells`` corridors of
    ``corridor`` pixels between walls of ``wall`` pixels."""
    pitch = corridor + wall
    size = cells * pitch + wall
    occupied = np.ones((size, size), bool)
    seen, stack = np.zeros((cells, cells), bool), [(0, 0)]
    seen[0, 0] = True
    while stack:
        r, c = stack[-1]
        y, x = wall + r * pitch, wall + c * pitch
        occupied[y : y + corridor, x : x + corridor] = False
        nexts = [(r + dr, c + dc) for dr, dc in ((0, 1), (1, 0), (0, -1), (-1, 0))
                 if 0 <= r + dr < cells and 0 <= c + dc < cells and not seen[r + dr, c + dc]]  # fmt: skip
        if not nexts:
            stack.pop()
            continue
        r2, c2 = nexts[int(rng.integers(len(nexts)))]
        y0, x0 = wall + min(r, r2) * pitch, wall + min(c, c2) * pitch
        occupied[y0 : y0 + corridor + (pitch if r2 != r else 0), x0 : x0 + corridor + (pitch if c2 != c else 0)] = False
        seen[r2, c2] = True
        stack.append((r2, c2))
    return occupied


def _pick(fraction: float, n: int) -> int:
    """The index at ``fraction`` of ``n`` items."""
    return min(int(fraction * n), n - 1)


def raster(floor: Floor) -> tuple[np.ndarray, np.ndarray, float]:
    """(free, occupied, m per pixel) of the ROS raster ``floor``; the rest is unknown."""
    p, kind = floor.params, floor.kind
    res = p["res"]

    def px(metres: float) -> int:
        return max(int(round(metres / res)), 1)

    if kind == "maze":
        occupied = _maze(np.random.default_rng(p["seed"]), p["cells"], px(p["corridor_m"]), px(p["wall_m"]))
        return ~occupied, occupied, res
    if kind == "hall":
        occupied = _rooms(px(p["size_m"][0]), px(p["size_m"][1]), px(0.2), p["inner"], res)
        for fi, fj in p["pillars"]:
            i, j = _pick(fi, occupied.shape[0]), _pick(fj, occupied.shape[1])
            occupied[i : i + px(0.4), j : j + px(0.4)] = True
        return ~occupied, occupied, res
    h, w = px(p["size_m"][0]), px(p["size_m"][1])
    occupied = _rooms(h, w, 1 if kind == "thin" else px(0.15), p["inner"], res)
    unknown = np.zeros_like(occupied)
    if kind == "speckle" and p["speckle"] is not None:
        occupied_p, unknown_p, seed = p["speckle"]
        rng = np.random.default_rng(seed)
        occupied |= rng.random(occupied.shape) < occupied_p
        unknown |= rng.random(occupied.shape) < unknown_p
    elif kind == "thin":
        walls = np.argwhere(occupied)
        for f in p["gaps"]:
            occupied[tuple(walls[_pick(f, len(walls))])] = False
        for fi, fj, fn, horizontal in p["strays"]:
            i, j, n = _pick(fi, h), _pick(fj, w), 3 + int(fn * max(max(h, w) // 2 - 3, 0))
            if horizontal:
                occupied[i, j : j + n] = True
            else:
                occupied[i : i + n, j] = True
    elif kind == "unknown":
        for fi, fj, fh, fw in p["grey"]:
            i, j = _pick(fi, h), _pick(fj, w)
            unknown[i : i + 5 + int(fh * max(h - 5, 0)), j : j + 5 + int(fw * max(w - 5, 0))] = True
    elif kind == "islands":
        band = np.ones((h, px(p["band_m"])), bool)
        pieces, grey = [occupied], [unknown]
        for inner in p["parts"]:
            pieces += [band, _rooms(h, w, px(0.15), inner, res)]
            grey += [band, np.zeros((h, w), bool)]
        occupied, unknown = np.concatenate(pieces, axis=1), np.concatenate(grey, axis=1)
    return ~occupied & ~unknown, occupied & ~unknown, res


def build_floor(floor: Floor) -> Scene:
    """The scene of ``floor``: rasters through a ROS map written to a temporary folder, procedural buildings from
    a preset at an edge of the generator's parameters (or the ``small`` preset, ``edge`` False)."""
    p = floor.params
    if floor.kind == "procedural":
        preset = LayoutPreset(
            name=f"fuzz-{p['family']}", navigable_m2=tuple(p["area_band"]), families=((p["family"], 1.0),),
            purpose=p["purpose"], interior_wall_m=tuple(p["interior_wall_m"]), exterior_wall_m=p["exterior_wall_m"],
            margin_m=p["margin_m"],
        )  # fmt: skip
        return generate_scene(preset if p["edge"] else SMALL, p["seed"])
    free, occupied, res = raster(floor)
    with tempfile.TemporaryDirectory(prefix="symnav-fuzz-") as folder:
        return load_rosmap(save_rosmap(folder, free, occupied, res, name=floor.kind))


def place_start(scene: Scene, start: Start) -> tuple[float, float, float]:
    """The pose of ``start`` on ``scene``: a navigable cell, one next to a wall, or one of the corners (the
    navigable cells with the most solid cells around them: ``score`` counts them in 5 x 5, 1/25 each)."""
    blocked = ndimage.uniform_filter((~scene.navigable).astype(float), size=5, mode="constant", cval=1.0)
    score = np.where(scene.navigable, blocked, -1.0)
    cells = {"uniform": np.argwhere(scene.navigable), "wall": np.argwhere(score > 0.5 / 25),
             "corner": np.argwhere(score >= score.max() - 1e-9)}[start.kind]  # fmt: skip
    if len(cells) == 0:  # a floor with no wall near its navigable cells
        cells = np.argwhere(scene.navigable)
    i, j = cells[_pick(start.at, len(cells))]
    return float((j + 0.5) * scene.res), float((i + 0.5) * scene.res), float(start.heading)


# ------------------------------------------------------------------------------------------------- awkward goals


@dataclass(eq=False)
class AwkwardGoals(GlobalPolicy):
    """Goals no sane policy gives, to drive the navigator directly: cells off the map (clamped by the navigator),
    inside mapped walls, in unexplored space, and in floor regions the start cannot reach (``unreachable``: map
    cells of the other navigable parts). A new one at every decision and whenever the navigator reports one
    reached, blocked or unreachable."""

    name: ClassVar[str] = AWKWARD
    unreachable: tuple[Cell, ...] = ()

    def decide(self, ctx: DecisionContext) -> Cell:
        m = ctx.map_size
        kind = int(self.rng.integers(4))
        if kind == 1 and ctx.obstacle.any():
            cells = np.argwhere(ctx.obstacle)
        elif kind == 2 and not ctx.explored.all():
            cells = np.argwhere(~ctx.explored)
        elif kind == 3 and self.unreachable:
            cells = np.array(self.unreachable)
        else:  # off the map: beyond any edge, far or near
            far = int(self.rng.choice([1, 10, 10 * m]))
            return int(self.rng.integers(-far, m + far)), int(self.rng.choice([-far, m - 1 + far]))
        i, j = cells[int(self.rng.integers(len(cells)))]
        return int(i), int(j)

    def retarget(self, ctx: DecisionContext, status: NavStatus) -> Cell | None:
        if status.goal_reached or status.goal_blocked or status.goal_unreachable:
            return self.decide(ctx)
        return None


def _unreachable_cells(scene: Scene, start: tuple[float, float, float], cfg: MapperConfig, n: int = 50) -> list[Cell]:
    """Up to ``n`` map cells (the mapper's frame) of free floor outside the start's connected free region."""
    labels, _ = ndimage.label(~scene.obstacle)
    here = labels[scene.cell_of(start[0], start[1])]
    others = np.argwhere((labels > 0) & (labels != here))
    cells = []
    for i, j in others[:: max(len(others) // n, 1)][:n]:
        floor_xy = np.array([(j + 0.5) * scene.res, (i + 0.5) * scene.res, 0.0])
        x, y, _ = compose(cfg.start_pose(), relative(np.asarray(start), floor_xy))
        cells.append((int(math.floor(y / cfg.res)), int(math.floor(x / cfg.res))))
    return cells


# ------------------------------------------------------------------------------------------------------ running


class PropertyBroken(AssertionError):
    """One of the checked properties does not hold."""


def _check_step(explorer: Explorer, expected_steps: int, last_area: float) -> float:
    if explorer.steps != expected_steps:
        raise PropertyBroken(f"step count {explorer.steps} after {expected_steps} steps")
    area = explorer.area_seen_m2()
    if area < last_area:
        raise PropertyBroken(f"area seen fell from {last_area} to {area} m2 at step {expected_steps}")
    true, estimate = explorer.sim.pose, explorer.mapper.pose
    if not (np.isfinite(true).all() and np.isfinite(estimate).all()):
        raise PropertyBroken(f"pose not finite at step {expected_steps}: true {true}, estimate {estimate}")
    radius, scene = explorer.cfg.sim.agent_radius_m, explorer.scene
    gap = clearance(scene.obstacle, scene.res, float(true[0]), float(true[1]), radius)
    if gap < radius - 1e-9:
        raise PropertyBroken(f"the true agent overlaps an obstacle at step {expected_steps} (clearance {gap:.4f} m)")
    return area


def run_case(case: FuzzCase) -> Outcome:
    """Run ``case``, checking the properties after every step; a broken one raises :class:`PropertyBroken`, and
    any exception of the stack propagates (both are findings). A floor refused in one sentence is no finding."""
    try:
        scene = build_floor(case.floor)
    except SymnavError as err:
        return Outcome(refused=str(err))
    start = place_start(scene, case.start)
    base = AgentConfig()
    cfg = replace(base, sim=SimConfig(noise=case.noise),
                  mapper=replace(base.mapper, pose_mode=case.pose_mode, map_size=case.map_size))  # fmt: skip
    if case.policy == AWKWARD:
        policy: GlobalPolicy = AwkwardGoals(unreachable=tuple(_unreachable_cells(scene, start, cfg.mapper)))
    else:
        policy = make_policy(case.policy)
    explorer = Explorer(scene, Episode(scene=scene.name, start=start), cfg, case.seed)
    done, off_map, unreachable, area = 0, 0, 0, 0.0

    def check(e: Explorer) -> None:
        nonlocal done, off_map, unreachable, area
        done += 1
        off_map += e.status.off_map
        unreachable += e.status.goal_unreachable
        area = _check_step(e, done, area)

    record = run_episode(explorer, policy, np.random.default_rng([case.seed, 20]), case.steps, on_step=check)
    if done != case.steps or len(record.true_path) != case.steps + 1 or record.area_seen_m2[-1][0] != case.steps:
        raise PropertyBroken(f"ran {done} steps of {case.steps}")
    return Outcome(done, "", off_map, unreachable)


# ----------------------------------------------------------------------------------------------------- campaign


def _leaves(err: BaseException) -> list[BaseException]:
    """The failures in hypothesis' report: one exception, or each of a group's (several distinct bugs)."""
    inner = getattr(err, "exceptions", None)
    return [leaf for e in inner for leaf in _leaves(e)] if inner else [err]


def campaign(examples: int, first_seed: int, out: str | Path, max_steps: int = 300, minutes: float = math.inf,
             batch: int = 4) -> dict:  # fmt: skip
    """Run up to ``examples`` hypothesis examples of :func:`cases` under the ``campaign`` profile, in runs of
    ``batch`` until ``minutes`` have passed. Run ``r`` has hypothesis seed ``first_seed + r`` and pins the policy
    to ``POLICY_CHOICES[r % 12]`` and the floor kind to ``FLOORS[r % 7]`` (all 84 pairs in 84 runs): hypothesis
    draws a choice toward its first and last options (in 50 free examples it drew ``random`` 20 times and never
    the awkward goals), so the stratified runs give every policy and floor its share. Each distinct
    failure, shrunk, goes to ``out/failures/N/``: ``case.json`` (``scripts/fuzz.py --replay`` reruns it),
    ``error.txt`` (hypothesis' report and the traceback) and ``floor/`` (the floor as a ROS map). Returns the
    summary, also written to ``out/summary.json``; examples and steps count the shrinking runs too."""
    out = ensure_writable_dir(out)
    t0, tally = time.perf_counter(), collections.Counter()
    mix: dict[str, collections.Counter] = {key: collections.Counter() for key in ("floor", "policy", "pose_mode")}
    raised: dict[int, tuple[BaseException, FuzzCase, str]] = {}  # by id: keeps each exception alive
    first: dict = {}
    failures: list[dict] = []

    def body(case: FuzzCase) -> None:
        tally["examples"] += 1
        tally["noise on"] += case.noise
        for key, counter in mix.items():
            counter[case.floor.kind if key == "floor" else getattr(case, key)] += 1
        try:
            outcome = run_case(case)
        except Exception as err:
            tally["failing examples"] += 1
            first.setdefault("examples", tally["examples"])
            first.setdefault("s", round(time.perf_counter() - t0, 1))
            raised[id(err)] = (err, case, traceback.format_exc())
            raise
        tally["steps"] += outcome.steps_done
        tally["refused floors"] += bool(outcome.refused)
        tally["cases off the map"] += bool(outcome.off_map_steps)
        tally["cases with unreachable goals"] += bool(outcome.unreachable_steps)

    run = 0
    while tally["examples"] < examples and time.perf_counter() - t0 < 60.0 * minutes:
        test = settings(settings.get_profile("campaign"), max_examples=min(batch, examples - tally["examples"]))(
            hypothesis_seed(first_seed + run)(given(cases(max_steps, (FLOORS[run % len(FLOORS)],),
                                                          (POLICY_CHOICES[run % len(POLICY_CHOICES)],)))(body))
        )
        run += 1
        try:
            test()
        except Exception as err:  # hypothesis' report: the shrunk failures
            for leaf in _leaves(err):
                _record(leaf, raised.get(id(leaf)), failures, Path(out), round(time.perf_counter() - t0, 1))
        raised.clear()
    summary = {
        "examples": tally["examples"], "hypothesis_runs": run, "first_seed": first_seed,
        "wall_s": round(time.perf_counter() - t0, 1), "first_failure_after_examples": first.get("examples"),
        "first_failure_after_s": first.get("s"), "failed": len(failures), "failures": failures,
        **{k: tally[k] for k in ("failing examples", "steps", "refused floors", "cases off the map",
                                 "cases with unreachable goals", "noise on")},
        **{f"by_{key}": dict(counter.most_common()) for key, counter in mix.items()},
    }  # fmt: skip
    atomic_write_json(Path(out) / "summary.json", summary)
    return summary


def _record(err: BaseException, raised: tuple | None, failures: list[dict], out: Path, now_s: float) -> None:
    """Write a shrunk failure to ``out/failures/N/``, unless one with the same message and origin came first."""
    message = f"{type(err).__name__}: {err}".splitlines()[0] if str(err) else type(err).__name__
    origin = traceback.extract_tb(err.__traceback__)[-1] if err.__traceback__ else None
    key = f"{message} @ {origin.filename}:{origin.lineno}" if origin else message
    if any(f["key"] == key for f in failures):
        return
    folder = ensure_writable_dir(out / "failures" / str(len(failures)))
    notes = "\n".join(getattr(err, "__notes__", []))
    entry = {"key": key, "failure": message, "folder": str(folder), "shrunk_after_s": now_s, "case": None}
    if raised is not None:
        _, case, tb = raised
        entry["case"] = case.to_json()
        atomic_write_json(folder / "case.json", case.to_json())
        try:
            scene = build_floor(case.floor)
            save_rosmap(folder / "floor", scene.navigable, scene.obstacle, scene.res, name="floor")
        except Exception as floor_err:  # noqa: BLE001 - the floor itself may be the failure
            notes += f"\n(floor not written: {type(floor_err).__name__}: {floor_err})"
    else:  # hypothesis' own error (a flaky failure, a health check)
        tb = "".join(traceback.format_exception(type(err), err, err.__traceback__))
    atomic_write_bytes(folder / "error.txt", f"{notes}\n\n{tb}".encode())
    failures.append(entry)
