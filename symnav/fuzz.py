"""Fuzzing the whole agent stack on generated floors (issue 19, requirement 2; README.md, "Reliability").

A :class:`FuzzCase` is drawn from one seed (:func:`draw_case`): a floor, a start, a global policy (every registered
one, the learned ones with their shipped weights, plus :class:`AwkwardGoals`, which drives the navigator with the
goals a policy should never give), noise on or off, a pose mode and a mapper map size (small maps put the agent
off the map's edge within a few metres). :func:`run_case` runs the episode through :class:`~symnav.env.Explorer`
and checks after every step that the area seen never decreases, the true and estimated poses stay finite, the
true agent's disk overlaps no obstacle and the step count is exact; any exception is a failure too.

Floors (:func:`draw_floor`):

- ROS map_server rasters written by :func:`~symnav.world.rosmap.save_rosmap` and read back by
  :func:`~symnav.world.rosmap.load_rosmap` at 2.5, 5 or 10 cm per pixel: rooms with speckle noise (occupied and
  unknown pixels), one-pixel walls with one-pixel gaps, unknown (grey) regions, huge open halls, mazes of narrow
  corridors and floors of several disconnected parts;
- procedural buildings at the edges of their parameters: each family alone, the smallest and largest area bands,
  the thinnest and thickest walls, no margin.

Starts are uniform, next to a wall, or in a corner (the navigable cells with the most solid cells around them).
"""

from __future__ import annotations

import json
import math
import tempfile
import time
import traceback
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import ClassVar

import numpy as np
from scipy import ndimage

from symnav.env import AgentConfig, Explorer, run_episode
from symnav.errors import SymnavError
from symnav.mapping import MapperConfig
from symnav.planning import NavStatus
from symnav.policy import POLICIES, make_policy
from symnav.policy.base import Cell, DecisionContext, GlobalPolicy
from symnav.sim import SimConfig
from symnav.sim.collision import clearance
from symnav.sim.motion import compose, relative
from symnav.world import Episode, Scene, load_rosmap
from symnav.world.procedural import SMALL, LayoutPreset, generate_scene
from symnav.world.rosmap import save_rosmap

RASTERS = ("speckle", "thin", "unknown", "hall", "maze", "islands")
FLOORS = (*RASTERS, "procedural")
STARTS = ("uniform", "wall", "corner")
POSE_MODES = ("oracle", "odometry", "scanmatch")
MAP_SIZES = (961, 481, 241)  # >= 240: the learned policies need the whole 240 x 240 local window
AWKWARD = "awkward-goals"
FAMILIES = ("corridor", "flat", "open_office", "l_shaped")


@dataclass(frozen=True)
class FuzzCase:
    """One generated episode; everything follows from ``seed`` (:func:`draw_case`)."""

    seed: int
    floor: str
    start: str
    policy: str
    noise: bool
    pose_mode: str
    map_size: int
    steps: int


@dataclass(frozen=True)
class CaseResult:
    case: FuzzCase
    ok: bool
    seconds: float
    failure: str = ""  # the property broken or the exception, one line
    traceback: str = ""
    steps_done: int = 0
    refused: str = ""  # the SymnavError of a floor its generator or loader refused (no episode ran)
    off_map_steps: int = 0  # steps the pose estimate spent off the mapper's map (NavStatus.off_map)
    unreachable_steps: int = 0  # steps whose goal the navigator found unreachable


def draw_case(seed: int, max_steps: int = 300) -> FuzzCase:
    """The case of ``seed``: floor, start, policy, noise, pose mode and map size uniform over their choices."""
    rng = np.random.default_rng([seed, 19])
    policies = (*sorted(POLICIES), AWKWARD)
    return FuzzCase(
        seed=seed, floor=str(rng.choice(FLOORS)), start=str(rng.choice(STARTS)), policy=str(rng.choice(policies)),
        noise=bool(rng.integers(2)), pose_mode=str(rng.choice(POSE_MODES)), map_size=int(rng.choice(MAP_SIZES)),
        steps=int(rng.integers(max(max_steps // 4, 1), max_steps + 1)),
    )  # fmt: skip


# ---------------------------------------------------------------------------------------------------------- floors


def _rooms(rng: np.random.Generator, h: int, w: int, wall: int, door: int) -> np.ndarray:
    """Occupied pixels of an ``h`` x ``w`` floor: an outer wall and a grid of rooms, each inner wall with a door."""
    occupied = np.zeros((h, w), bool)
    occupied[:wall], occupied[-wall:], occupied[:, :wall], occupied[:, -wall:] = True, True, True, True
    for axis in (0, 1):
        n = h if axis == 0 else w
        for at in sorted(rng.choice(np.arange(n // 5, n - n // 5), size=int(rng.integers(0, 3)), replace=False)):
            gap = int(rng.integers(wall, max(n - door - wall, wall + 1)))
            line = np.ones(w if axis == 0 else h, bool)
            line[gap : gap + door] = False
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


def _raster(kind: str, rng: np.random.Generator, res: float) -> tuple[np.ndarray, np.ndarray]:
    """(free, occupied) pixels of a ROS raster of ``kind`` at ``res`` m per pixel; the rest is unknown."""

    def px(metres: float) -> int:
        return max(int(round(metres / res)), 1)

    if kind == "maze":
        occupied = _maze(rng, int(rng.integers(3, 9)), px(rng.uniform(0.45, 0.9)), px(rng.uniform(0.05, 0.2)))
        return ~occupied, occupied
    if kind == "hall":  # 30-70 m a side: larger than the mapper's 48 m map
        side = rng.uniform(30.0, 70.0, size=2)
        occupied = _rooms(rng, px(side[0]), px(side[1]), px(0.2), px(1.0))
        for _ in range(int(rng.integers(0, 30))):  # pillars
            i, j = rng.integers(0, occupied.shape[0]), rng.integers(0, occupied.shape[1])
            occupied[i : i + px(0.4), j : j + px(0.4)] = True
        return ~occupied, occupied
    h, w = (px(v) for v in rng.uniform(4.0, 16.0, size=2))
    occupied = _rooms(rng, h, w, 1 if kind == "thin" else px(0.15), px(rng.uniform(0.8, 1.2)))
    unknown = np.zeros_like(occupied)
    if kind == "speckle":
        occupied |= rng.random(occupied.shape) < rng.uniform(0.0005, 0.01)
        unknown |= rng.random(occupied.shape) < rng.uniform(0.0005, 0.01)
    elif kind == "thin":  # one-pixel gaps (too narrow for the agent, open to the camera), stray one-pixel walls
        walls = np.argwhere(occupied)
        for i, j in walls[rng.integers(len(walls), size=int(rng.integers(5, 40)))]:
            occupied[i, j] = False
        for _ in range(int(rng.integers(2, 10))):
            i, j, n = rng.integers(0, h), rng.integers(0, w), int(rng.integers(3, max(h, w) // 2))
            if rng.integers(2):
                occupied[i, j : j + n] = True
            else:
                occupied[i : i + n, j] = True
    elif kind == "unknown":
        for _ in range(int(rng.integers(1, 5))):
            i, j = rng.integers(0, h), rng.integers(0, w)
            unknown[i : i + int(rng.integers(5, h)), j : j + int(rng.integers(5, w))] = True
    elif kind == "islands":  # 2-4 floors side by side, parted by grey (unknown, so solid) bands
        band = np.ones((h, px(rng.uniform(0.05, 1.0))), bool)
        pieces, grey = [occupied], [unknown]
        for _ in range(int(rng.integers(1, 4))):
            pieces += [band, _rooms(rng, h, w, px(0.15), px(1.0))]
            grey += [band, np.zeros((h, w), bool)]
        occupied, unknown = np.concatenate(pieces, axis=1), np.concatenate(grey, axis=1)
    return ~occupied & ~unknown, occupied & ~unknown


def _procedural(rng: np.random.Generator) -> Scene:
    """A procedural building at an edge of the generator's parameters."""
    family = str(rng.choice(FAMILIES))
    band = [(30.0, 36.0), (140.0, 150.0), (560.0, 600.0)][int(rng.integers(3))]
    walls = [(0.10, 0.10), (0.15, 0.15), (0.10, 0.15)][int(rng.integers(3))]
    preset = LayoutPreset(
        name=f"fuzz-{family}", navigable_m2=band, families=((family, 1.0),),
        purpose=str(rng.choice(["office", "home"])), interior_wall_m=walls,
        exterior_wall_m=float(rng.choice([0.1, 0.2, 0.4])), margin_m=float(rng.choice([0.0, 0.2])),
    )  # fmt: skip
    return generate_scene(preset if rng.integers(4) else SMALL, int(rng.integers(2**31)))


def draw_floor(kind: str, rng: np.random.Generator) -> Scene:
    """A scene of floor ``kind`` (one of :data:`FLOORS`), rasters through a ROS map written to a temporary folder."""
    if kind == "procedural":
        return _procedural(rng)
    res = float(rng.choice([0.025, 0.05, 0.1]))
    free, occupied = _raster(kind, rng, res)
    with tempfile.TemporaryDirectory(prefix="symnav-fuzz-") as folder:
        return load_rosmap(save_rosmap(folder, free, occupied, res, name=kind))


def draw_start(scene: Scene, kind: str, rng: np.random.Generator) -> tuple[float, float, float]:
    """A start pose: uniform over the navigable cells, or on one next to a wall, or in a corner."""
    if kind == "uniform":
        return scene.sample_start(rng)
    blocked = ndimage.uniform_filter((~scene.navigable).astype(float), size=5, mode="constant", cval=1.0)
    score = np.where(scene.navigable, blocked, -1.0)
    cells = np.argwhere(score > 0) if kind == "wall" else np.argwhere(score >= score.max() - 1e-9)
    if len(cells) == 0:  # a floor with no wall near its navigable cells
        return scene.sample_start(rng)
    i, j = cells[int(rng.integers(len(cells)))]
    return float((j + 0.5) * scene.res), float((i + 0.5) * scene.res), float(rng.uniform(-np.pi, np.pi))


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


def run_case(case: FuzzCase) -> CaseResult:
    """Run ``case`` and check its properties; never raises (an exception is the case's failure)."""
    t0, done, off_map, unreachable = time.perf_counter(), 0, 0, 0
    try:
        rng = np.random.default_rng([case.seed, 20])
        try:
            scene = draw_floor(case.floor, rng)
        except SymnavError as err:  # a floor the generator or the loader refuses, in one sentence: not a crash
            return CaseResult(case, True, time.perf_counter() - t0, refused=str(err))
        start = draw_start(scene, case.start, rng)
        base = AgentConfig()
        cfg = replace(base, sim=SimConfig(noise=case.noise),
                      mapper=replace(base.mapper, pose_mode=case.pose_mode, map_size=case.map_size))  # fmt: skip
        if case.policy == AWKWARD:
            policy: GlobalPolicy = AwkwardGoals(unreachable=tuple(_unreachable_cells(scene, start, cfg.mapper)))
        else:
            policy = make_policy(case.policy)
        explorer = Explorer(scene, Episode(scene=scene.name, start=start), cfg, case.seed)
        area = [0.0]

        def check(e: Explorer) -> None:
            nonlocal done, off_map, unreachable
            done += 1
            off_map += e.status.off_map
            unreachable += e.status.goal_unreachable
            area[0] = _check_step(e, done, area[0])

        record = run_episode(explorer, policy, rng, case.steps, on_step=check)
        if done != case.steps or len(record.true_path) != case.steps + 1 or record.area_seen_m2[-1][0] != case.steps:
            raise PropertyBroken(f"ran {done} steps of {case.steps}")
    except Exception as err:  # the finding: kept with its traceback
        return CaseResult(case, False, time.perf_counter() - t0, f"{type(err).__name__}: {err}",
                          traceback.format_exc(), done)
    return CaseResult(case, True, time.perf_counter() - t0, steps_done=done, off_map_steps=off_map,
                      unreachable_steps=unreachable)


def result_json(result: CaseResult) -> dict:
    return {**asdict(result), "case": asdict(result.case)}


def campaign(seeds: range, max_steps: int, deadline_s: float, out: Path | None = None) -> list[CaseResult]:
    """Run the cases of ``seeds`` in order until ``deadline_s`` seconds have passed; with ``out``, append each
    result to ``out/results.jsonl`` as it finishes."""
    results, t0 = [], time.perf_counter()
    for seed in seeds:
        if time.perf_counter() - t0 > deadline_s:
            break
        result = run_case(draw_case(seed, max_steps))
        results.append(result)
        if out is not None:
            with (out / "results.jsonl").open("a") as log:
                log.write(json.dumps(result_json(result)) + "\n")
    return results
