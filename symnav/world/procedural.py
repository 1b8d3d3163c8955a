"""Seeded procedural buildings at 5 cm: rooms, corridors, doors and furniture (docs/design.md, "World").

The procedural scenes stand in for Gibson, the paper's training domain (Sec. 5), with an unlimited, download-free
supply of floor plans. A :class:`LayoutPreset` fixes the band of navigable area and the mix of families:

- ``corridor``: wings of rooms off a corridor (single- or double-loaded), several wings joined by a spine;
- ``flat``: wings of a day zone (living room, kitchen, dining room), a hallway and a night zone (bedrooms, baths);
- ``open_office``: an open floor of desk clusters and columns, with strips of enclosed rooms along its sides;
- ``l_shaped``: two wings at a right angle whose corridors meet at the corner.

Plans are built from cell rectangles (:mod:`symnav.world.floorplan`): interior walls of 0.10-0.15 m, an exterior
wall of 0.20 m, solid outside. Doors are at least :data:`MIN_DOOR_M` wide, so the 0.18 m-radius agent passes every
one; door links form a connected graph over the rooms. Furniture (:mod:`symnav.world.furniture`) that would cut a
navigable pocket off the rest is removed, so the navigable area is one region. A plan whose navigable area misses
the preset's band is rebuilt at a corrected size. The result depends only on (preset, seed), and is shown in a
random one of the grid's eight orientations.
"""

from __future__ import annotations

import math
import zlib
from collections.abc import Callable
from dataclasses import dataclass, replace
from functools import partial
from types import MappingProxyType

import numpy as np
from scipy import ndimage

from symnav.errors import SymnavError
from symnav.world.floorplan import Furniture, Rect, Room, cells, render, shared_wall, transform_grid
from symnav.world.furniture import furnish
from symnav.world.scene import CELL_M, Scene, agent_fits

MIN_DOOR_M = 0.8
_JAMB_M = 0.1
_CIRCULATION = frozenset({"corridor", "hall", "open"})
_SOCIAL = frozenset({"living", "living kitchen", "kitchen", "dining"})


@dataclass(frozen=True)
class LayoutPreset:
    """A band of navigable area (m2) and the families drawn, with weights; ``purpose`` picks the room kinds
    (``office``: offices, meeting rooms; ``home``: bedrooms, living rooms) of the families that serve both
    (a flat is always a home, an open-plan office an office)."""

    name: str
    navigable_m2: tuple[float, float]
    families: tuple[tuple[str, float], ...]
    purpose: str
    interior_wall_m: tuple[float, float] = (0.10, 0.15)
    exterior_wall_m: float = 0.20
    margin_m: float = 0.2
    navigable_per_floor: float = 0.7  # first guess of navigable / interior floor area, corrected per attempt
    max_attempts: int = 6


SMALL = LayoutPreset(
    name="small",
    navigable_m2=(30.0, 150.0),
    families=(("corridor", 0.3), ("flat", 0.3), ("open_office", 0.2), ("l_shaped", 0.2)),
    purpose="office",
)
LARGE = LayoutPreset(
    name="large",
    navigable_m2=(150.0, 600.0),
    families=(("corridor", 0.25), ("flat", 0.35), ("open_office", 0.1), ("l_shaped", 0.3)),
    purpose="home",
)
PRESETS: MappingProxyType[str, LayoutPreset] = MappingProxyType({p.name: p for p in (SMALL, LARGE)})


@dataclass(frozen=True)
class Layout:
    """A generated floor plan: the obstacle grid and the parts it was drawn from, in that grid's cells."""

    family: str
    obstacle: np.ndarray
    rooms: tuple[Room, ...]
    doors: tuple[Rect, ...]
    furniture: tuple[Furniture, ...]


class _Plan:
    """Working state while a family builds a plan: rooms, door links between them, pre-placed furniture."""

    def __init__(self, rng: np.random.Generator, wall: int, purpose: str) -> None:
        self.rng = rng
        self.wall = wall
        self.office = purpose == "office"
        self.rooms: list[Room] = []
        self.links: list[tuple[int, int]] = []
        self.furniture: list[Furniture] = []

    def draw(self, lo_m: float, hi_m: float) -> int:
        """A length drawn uniformly in [lo, hi] metres, in cells."""
        return cells(self.rng.uniform(lo_m, hi_m))

    def room(self, rect: Rect, kind: str) -> int:
        self.rooms.append(Room(rect, kind))
        return len(self.rooms) - 1

    def link(self, a: int, b: int) -> None:
        """Ask for a door between rooms ``a`` and ``b`` (ignored unless one fits)."""
        if self.door_fits(a, b):
            self.links.append((a, b))

    def door_fits(self, a: int, b: int) -> bool:
        """Rooms ``a`` and ``b`` share a wall long enough for the narrowest door and its jambs."""
        wall = shared_wall(self.rooms[a].rect, self.rooms[b].rect, self.wall)
        return wall is not None and wall[3] - wall[2] >= cells(MIN_DOOR_M + 2 * _JAMB_M)

    def lengths(self, total: int, lo_m: float, hi_m: float) -> list[int]:
        """Lengths in [lo, hi] m for all but the last of a row of rooms filling ``total`` cells with walls
        between (the last takes the rest, at least ``lo``), for :meth:`Rect.strips`."""
        out: list[int] = []
        rest = total
        while rest > cells(hi_m):
            length = self.draw(lo_m, hi_m)
            if rest - length - self.wall < cells(lo_m):
                break
            out.append(length)
            rest -= length + self.wall
        return out


# -------------------------------------------------------------------------------------------- room fillers
# A filler turns a strip (a rectangle whose long side runs along ``axis``) into rooms and returns their indices.
Filler = Callable[[_Plan, Rect, int], list[int]]


def _row(plan: _Plan, strip: Rect, axis: int, lo_m: float = 2.6, hi_m: float = 4.5) -> list[int]:
    """Rooms side by side along ``axis`` (offices, bedrooms), named later by :func:`_name_rooms`."""
    pieces = strip.strips(axis, plan.lengths(strip.length(axis), lo_m, hi_m), plan.wall)
    return [plan.room(r, "room") for r in pieces]


def _partition(plan: _Plan, rect: Rect, max_side_m: float, max_area_m2: float, leaves: list[Rect]) -> None:
    """Binary space partition of ``rect`` into rooms of at most ~``max_side_m`` a side and ~``max_area_m2``."""
    rng = plan.rng
    axis = 0 if rect.h >= rect.w else 1
    side, min_side = rect.length(axis), cells(2.6)
    small_enough = side < cells(max_side_m * rng.uniform(0.8, 1.2)) and rect.area_m2 < max_area_m2
    if small_enough or side < 2 * min_side + plan.wall:
        leaves.append(rect)
        return
    at = int(np.clip(int(side * rng.uniform(0.35, 0.65)), min_side, side - min_side - plan.wall))
    for half in rect.split(axis, at, plan.wall):
        _partition(plan, half, max_side_m, max_area_m2, leaves)


_DAY_KINDS = ("living", "kitchen", "dining")


def _day_zone(plan: _Plan, strip: Rect, axis: int, kinds: tuple[str, ...] = _DAY_KINDS) -> list[int]:
    """Large rooms by binary space partition, named ``kinds`` from the largest down (the rest named later);
    a zone too small to cut is one open-plan living room with a kitchen."""
    leaves: list[Rect] = []
    _partition(plan, strip, 8.0, 40.0, leaves)
    if len(leaves) == 1:
        return [plan.room(leaves[0], "living kitchen" if kinds[0] == "living" else kinds[0])]
    leaves.sort(key=lambda r: -r.area_m2)
    return [plan.room(r, kinds[k] if k < len(kinds) else "room") for k, r in enumerate(leaves)]


# ----------------------------------------------------------------------------------------- wings, families


Side = tuple[int, Filler]  # the depth (cells) of a strip of rooms across a corridor, and how to fill it


def _wing(plan: _Plan, rect: Rect, axis: int, corridor: int, before: Side | None, after: Side | None,
          kind: str) -> int | None:
    """A corridor of ``corridor`` cells running along ``axis`` through ``rect``, with rooms before and after it.

    Across the axis ``rect`` is cut into [before | corridor | after] (a side of None is left out, a corridor of 0
    cells too); the last strip takes the remaining depth. Rooms that touch the corridor open onto it; the
    corridor's room index is returned (None without one).
    """
    parts = [p for p in (before, (corridor, None) if corridor else None, after) if p is not None]
    strips = rect.strips(1 - axis, [depth for depth, _ in parts[:-1]], plan.wall)
    hall, rooms = None, []
    for strip, (_, fill) in zip(strips, parts, strict=True):
        if fill is None:
            hall = plan.room(strip, kind)
        else:
            rooms += fill(plan, strip, axis)
    if hall is not None:
        for r in rooms:
            plan.link(r, hall)
    return hall


def _comb(plan: _Plan, area_m2: float, wing_depth: int, build_wing: Callable[[int, Rect], int | None],
          spine_kind: str, notch: float = 0.0) -> Rect:
    """Wings of ``wing_depth`` cells stacked along rows, their corridors running along columns from a spine
    corridor at the low-column end that joins them (one wing needs no spine). With a ``notch``, the upper half
    of at least two wings is shorter by that fraction, which makes the outline an L."""
    rng = plan.rng
    depth_m = wing_depth * CELL_M
    n = max(2 if notch else 1, math.ceil(area_m2 / (depth_m * rng.uniform(15.0, 24.0))))
    short = n // 2 if notch else 0
    spine = plan.draw(1.2, 1.8) if n > 1 else 0
    length = cells(max(area_m2 / (n * depth_m * (1.0 - notch * short / n)), 6.0))
    inside = Rect(0, 0, n * wing_depth + (n - 1) * plan.wall, length + (spine + plan.wall if n > 1 else 0))
    body, spine_room = inside, None
    if n > 1:
        spine_rect, body = inside.split(1, spine, plan.wall)
        spine_room = plan.room(spine_rect, spine_kind)
    for k, band in enumerate(body.strips(0, [wing_depth] * (n - 1), plan.wall)):
        if k >= n - short:
            band = Rect(band.i0, band.j0, band.i1, band.j0 + int(band.w * (1.0 - notch)))
        hall = build_wing(k, band)
        if spine_room is not None and hall is not None:
            plan.link(hall, spine_room)
    return inside


def _corridor(plan: _Plan, area_m2: float, notch: float = 0.0) -> Rect:
    """Offices (or bedrooms, and a day zone in the first wing of a home) off one or more corridors; an L-shaped
    comb with a ``notch``."""
    corridor = plan.draw(1.3, 1.9) if plan.office else plan.draw(1.1, 1.5)
    room = plan.draw(3.0, 4.8) if plan.office else plan.draw(3.0, 4.2)
    row: Filler = partial(_row, hi_m=4.8 if plan.office else 4.5)
    double = area_m2 > 55 and plan.rng.random() < 0.75
    kind = "corridor" if plan.office else "hall"

    def wing(k: int, band: Rect) -> int | None:
        first = row if plan.office or k > 0 else _day_zone
        return _wing(plan, band, 1, corridor, (room, first) if double else None, (0, row), kind)

    depth = corridor + (room + plan.wall) * (2 if double else 1)
    return _comb(plan, area_m2, depth, wing, kind, notch)


def _flat(plan: _Plan, area_m2: float) -> Rect:
    """Day zone, hallway (above ~55 m2) and night zone; larger homes repeat the wing off a spine hallway."""
    hall = plan.draw(1.1, 1.4) if area_m2 > 55 else 0
    day, night = plan.draw(3.6, 6.0), plan.draw(3.2, 4.6)
    second_day = partial(_day_zone, kinds=("living", "dining", "study"))

    def wing(k: int, band: Rect) -> int | None:
        return _wing(plan, band, 1, hall, (day, _day_zone if k == 0 else second_day), (0, _row), "hall")

    depth = day + hall + night + plan.wall * (2 if hall else 1)
    return _comb(plan, area_m2, depth, wing, "hall")


def _open_office(plan: _Plan, area_m2: float) -> Rect:
    """An open floor of desk clusters with strips of enclosed rooms along one or both long sides."""
    rng = plan.rng
    aspect = rng.uniform(1.2, 2.0)
    depth_m = max(math.sqrt(area_m2 / aspect), 5.5)
    inside = Rect(0, 0, cells(depth_m), cells(max(area_m2 / depth_m, depth_m)))
    open_rect, strips = inside, []
    if depth_m >= 8.0:
        strip, open_rect = open_rect.split(0, plan.draw(2.8, 4.0), plan.wall)
        strips.append(strip)
    if depth_m >= 16.0:
        open_rect, strip = open_rect.split(0, open_rect.h - plan.draw(2.8, 4.0) - plan.wall, plan.wall)
        strips.append(strip)
    enclosed = [r for strip in strips for r in _row(plan, strip, 1, 2.6, 5.0)]
    hall = plan.room(open_rect, "open")
    for r in enclosed:
        plan.link(r, hall)
    _desk_clusters(plan, hall)
    return inside


def _desk_clusters(plan: _Plan, room: int) -> None:
    """Back-to-back desk clusters on a grid with aisles, and columns at a structural spacing between them."""
    rng = plan.rng
    area = plan.rooms[room].rect
    desk_w, desk_d = plan.draw(1.2, 1.6), plan.draw(0.7, 0.8)
    aisle, margin = plan.draw(1.4, 1.9), plan.draw(1.0, 1.4)
    along = max(area.h, area.w) - 2 * margin  # clusters run along the floor's long side
    per_side = int(np.clip(along // desk_w, 1, rng.integers(2, 5)))
    ch, cw = (2 * desk_d, per_side * desk_w) if area.w >= area.h else (per_side * desk_w, 2 * desk_d)
    rows = max(0, (area.h - 2 * margin + aisle) // (ch + aisle))
    cols = max(0, (area.w - 2 * margin + aisle) // (cw + aisle))
    oi = area.i0 + (area.h - rows * (ch + aisle) + aisle) // 2
    oj = area.j0 + (area.w - cols * (cw + aisle) + aisle) // 2
    for a in range(rows):
        for b in range(cols):
            if rng.random() >= 0.12:
                i, j = oi + a * (ch + aisle), oj + b * (cw + aisle)
                plan.furniture.append(Furniture("desk cluster", Rect(i, j, i + ch, j + cw), room))
    spacing, size = plan.draw(5.5, 7.5), cells(0.4)
    if rng.random() < 0.6:
        for i in range(area.i0 + spacing // 2, area.i1 - margin, spacing):
            for j in range(area.j0 + spacing // 2, area.j1 - margin, spacing):
                column = Rect(i, j, i + size, j + size)
                if all(column.grown(cells(0.6)).disjoint(f.rect) for f in plan.furniture):
                    plan.furniture.append(Furniture("column", column, room))


def _l_shaped(plan: _Plan, area_m2: float) -> Rect:
    """Wing A along columns (rooms, then its corridor) and wing B along rows above it (rooms on one or both
    sides of a corridor that meets wing A's corridor); the corner opposite is outside. Above ~220 m2, an
    L-shaped comb of wings instead (:func:`_comb`), as two wings would grow long and thin."""
    rng = plan.rng
    if area_m2 > 220:
        return _corridor(plan, area_m2, notch=rng.uniform(0.35, 0.6))
    corridor = plan.draw(1.3, 1.8) if plan.office else plan.draw(1.1, 1.5)
    room = plan.draw(3.0, 4.5)
    double_b = area_m2 > 70
    depth_a = room + plan.wall + corridor
    width_b = corridor + (room + plan.wall) * (2 if double_b else 1)
    length_a = cells(max(width_b * CELL_M + 3.0, math.sqrt(area_m2 * rng.uniform(0.9, 1.6))))
    length_b = cells(max((area_m2 - length_a * depth_a * CELL_M**2) / (width_b * CELL_M), 3.0))
    inside = Rect(0, 0, depth_a + plan.wall + length_b, length_a)
    arm_a = Rect(0, 0, depth_a, length_a)
    arm_b = Rect(depth_a + plan.wall, 0, inside.i1, width_b)
    first = _row if plan.office else _day_zone
    kind = "corridor" if plan.office else "hall"
    hall_a = _wing(plan, arm_a, 1, corridor, (room, first), None, kind)
    hall_b = _wing(plan, arm_b, 0, corridor, (room, _row) if double_b else None, (0, _row), kind)
    if hall_a is not None and hall_b is not None:  # always: both wings have a corridor
        plan.link(hall_a, hall_b)
    return inside


FAMILIES: MappingProxyType[str, Callable[[_Plan, float], Rect]] = MappingProxyType({
    "corridor": _corridor,
    "flat": _flat,
    "open_office": _open_office,
    "l_shaped": _l_shaped,
})
_FAMILY_PURPOSE = MappingProxyType({"flat": "home", "open_office": "office"})


# ----------------------------------------------------------------------------------- naming, doors, assembly


def _name_rooms(plan: _Plan) -> None:
    """Give the rooms still called ``room`` their kinds: storage when tiny; in offices a bathroom and a kitchen
    per ~150 m2, meeting rooms among the large; in homes a bathroom per three rooms (the smallest), a living room
    and kitchen if the plan has none, the rest bedrooms and a few studies."""
    rng = plan.rng
    unnamed = sorted((k for k, r in enumerate(plan.rooms) if r.kind == "room"),
                     key=lambda k: plan.rooms[k].rect.area_m2)
    kinds: dict[int, str] = {k: "storage" for k in unnamed if plan.rooms[k].rect.area_m2 < 5.5}
    rest = [k for k in unnamed if k not in kinds]
    present = {r.kind for r in plan.rooms}
    if plan.office:
        floor_m2 = sum(r.rect.area_m2 for r in plan.rooms)
        service = max(1, round(floor_m2 / 150)) if len(rest) >= 4 else 0
        kinds.update({k: "bath" for k in rest[:service]})
        for n, k in enumerate(int(k) for k in rng.permutation(rest[service:])):
            big = plan.rooms[k].rect.area_m2 > 16 and rng.random() < 0.4
            kinds[k] = "kitchen" if n < service else "meeting" if big else "office"
    else:
        baths = max(1, len(rest) // 3) if len(rest) >= 2 else 0
        kinds.update({k: "bath" for k in rest[:baths]})
        others = rest[baths:]
        for kind in ("living", "kitchen"):
            if not present & {kind, "living kitchen"} and others:
                kinds[others.pop()] = kind
        kinds.update({k: "study" if rng.random() < 0.2 else "bedroom" for k in others})
    for k, kind in kinds.items():
        plan.rooms[k] = replace(plan.rooms[k], kind=kind)


def _complete_links(plan: _Plan) -> bool:
    """Add door links until every room is reachable (a room joins through a neighbour, circulation and living
    spaces first), then a few more between adjacent rooms for loops; False if some room has no neighbour."""
    rng = plan.rng
    n = len(plan.rooms)
    group = list(range(n))

    def root(k: int) -> int:
        while group[k] != k:
            group[k] = group[group[k]]
            k = group[k]
        return k

    for a, b in plan.links:
        group[root(a)] = root(b)
    pairs = [(a, b) for a in range(n) for b in range(a + 1, n) if plan.door_fits(a, b)]
    hub_kinds = _CIRCULATION | _SOCIAL
    while len({root(k) for k in range(n)}) > 1:
        open_pairs = [(a, b) for a, b in pairs if root(a) != root(b)]
        if not open_pairs:
            return False
        preferred = [p for p in open_pairs if {plan.rooms[p[0]].kind, plan.rooms[p[1]].kind} & hub_kinds]
        a, b = (preferred or open_pairs)[int(rng.integers(len(preferred or open_pairs)))]
        plan.link(a, b)
        group[root(a)] = root(b)
    linked = {frozenset(p) for p in plan.links}
    for a, b in pairs:
        social = plan.rooms[a].kind in _SOCIAL and plan.rooms[b].kind in _SOCIAL
        if frozenset((a, b)) not in linked and rng.random() < (0.5 if social else 0.05):
            plan.link(a, b)
    return True


def _door(plan: _Plan, a: int, b: int) -> Rect:
    """The door between linked rooms ``a`` and ``b``: wide openings between corridors and between living spaces,
    ordinary doors mostly near a corner as in real plans."""
    wall = shared_wall(plan.rooms[a].rect, plan.rooms[b].rect, plan.wall)
    assert wall is not None, "a link joins rooms that share a wall"
    axis, start, lo, hi = wall
    kinds = {plan.rooms[a].kind, plan.rooms[b].kind}
    width_m = (1.0, 1.8) if kinds <= _CIRCULATION else (0.9, 1.4) if kinds <= _CIRCULATION | _SOCIAL else (0.8, 0.95)
    jamb = cells(_JAMB_M)
    width = min(plan.draw(*width_m), hi - lo - 2 * jamb)
    slack = hi - lo - 2 * jamb - width
    if plan.rng.random() < 0.3:
        s = lo + jamb + slack // 2
    else:
        offset = int(plan.rng.integers(0, min(slack, cells(0.3)) + 1))
        s = lo + jamb + (offset if plan.rng.random() < 0.5 else slack - offset)
    if axis == 0:
        return Rect(start, s, start + plan.wall, s + width)
    return Rect(s, start, s + width, start + plan.wall)


def _regions(obstacle: np.ndarray) -> tuple[np.ndarray, int]:
    """Labels of the 4-connected regions where the agent fits (the Scene's navigable mask is the largest)."""
    return ndimage.label(agent_fits(obstacle))


def _connected(shape: tuple[int, int], plan: _Plan, doors: list[Rect]) -> tuple[np.ndarray, float]:
    """The obstacle grid and its navigable m2 once furniture next to any navigable pocket cut off from the
    main region is removed (rooms are convex and doors fit the agent, so walls and doors alone are one region)."""
    reach = cells(0.5)
    while True:
        obstacle = render(shape, plan.rooms, doors, plan.furniture)
        labels, n = _regions(obstacle)
        if n <= 1:
            return obstacle, float((labels > 0).sum()) * CELL_M**2
        main = int(np.argmax(np.bincount(labels.ravel())[1:])) + 1
        pocket = (labels > 0) & (labels != main)
        plan.furniture = [f for f in plan.furniture if not pocket[f.rect.grown(reach).slices].any()]


def _build(preset: LayoutPreset, family: str, floor_m2: float, rng: np.random.Generator) -> tuple[Layout, float] | None:
    """One plan of ``family`` with about ``floor_m2`` of interior floor and its navigable m2; None if its rooms
    cannot all be connected."""
    purpose = _FAMILY_PURPOSE.get(family, preset.purpose)
    plan = _Plan(rng, cells(rng.uniform(*preset.interior_wall_m)), purpose)
    inside = FAMILIES[family](plan, floor_m2)
    _name_rooms(plan)
    if not _complete_links(plan):
        return None
    offset = cells(preset.margin_m) + cells(preset.exterior_wall_m)
    plan.rooms = [replace(r, rect=r.rect.shifted(offset, offset)) for r in plan.rooms]
    plan.furniture = [replace(f, rect=f.rect.shifted(offset, offset)) for f in plan.furniture]
    shape = (inside.h + 2 * offset, inside.w + 2 * offset)
    doors = [_door(plan, a, b) for a, b in plan.links]
    plan.furniture = furnish(rng, plan.rooms, doors, plan.furniture)
    obstacle, navigable_m2 = _connected(shape, plan, doors)
    k = int(rng.integers(8))
    layout = Layout(
        family=family,
        obstacle=transform_grid(obstacle, k),
        rooms=tuple(Room(r.rect.transformed(shape, k), r.kind) for r in plan.rooms),
        doors=tuple(d.transformed(shape, k) for d in doors),
        furniture=tuple(Furniture(f.name, f.rect.transformed(shape, k), f.room) for f in plan.furniture),
    )
    return layout, navigable_m2


def preset_named(name: str) -> LayoutPreset:
    if name not in PRESETS:
        raise SymnavError(f"procedural preset '{name}' does not exist; use one of: {', '.join(PRESETS)}.")
    return PRESETS[name]


def generate_layout(preset: LayoutPreset | str, seed: int) -> Layout:
    """The plan of ``preset`` for ``seed``: one navigable region whose area lies in the preset's band."""
    preset = preset_named(preset) if isinstance(preset, str) else preset
    rng = np.random.default_rng([zlib.crc32(preset.name.encode()), int(seed)])
    weights = np.array([w for _, w in preset.families])
    family = preset.families[int(rng.choice(len(weights), p=weights / weights.sum()))][0]
    lo, hi = preset.navigable_m2
    target = rng.uniform(lo + 0.05 * (hi - lo), hi - 0.05 * (hi - lo))
    floor_m2 = target / preset.navigable_per_floor
    best: tuple[float, Layout] | None = None
    for _ in range(preset.max_attempts):
        built = _build(preset, family, floor_m2, rng)
        if built is None:
            continue
        layout, navigable_m2 = built
        if lo <= navigable_m2 <= hi:
            return layout
        miss = abs(math.log(navigable_m2 / target))
        if best is None or miss < best[0]:
            best = (miss, layout)
        floor_m2 *= target / navigable_m2
    if best is None:
        raise RuntimeError(f"no connected {family} plan for preset {preset.name!r}, seed {seed}")
    return best[1]


def generate_scene(preset: LayoutPreset | str, seed: int) -> Scene:
    """The scene ``procedural:<preset>:<seed>``."""
    preset = preset_named(preset) if isinstance(preset, str) else preset
    layout = generate_layout(preset, seed)
    return Scene(name=f"procedural:{preset.name}:{int(seed)}", source="procedural", obstacle=layout.obstacle)
