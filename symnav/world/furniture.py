"""Furniture of the procedural floor plans: a catalogue of real sizes per room kind and its placement.

In the 2-D maps the paper's scenes reduce to (geometry cut between about 0.2 and 1.1 m; docs/background.md, "Real
indoor maps"), tables, beds, desks, shelves and counters are solid blocks. Each room gets its kind's pieces by
rejection sampling: a piece backs onto a wall (or stands in the middle for tables), keeps :data:`GAP_M` from other
pieces, and stays out of the zone in front of each door so that every door remains usable.
"""

from __future__ import annotations

from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

from symnav.world.floorplan import Furniture, Rect, Room, cells

GAP_M = 0.6  # free space kept between two pieces
TABLE_GAP_M = 0.9  # free space kept all around a free-standing table
DOOR_ZONE_DEPTH_M = 0.9  # kept clear in front of every door
_TRIES = 12


@dataclass(frozen=True)
class Item:
    """A furniture type: ``length`` runs along the wall it backs onto, ``depth`` away from it.

    ``placement``: ``wall`` (long side on a wall), ``head`` (short side on a wall, e.g. a bed) or ``centre``
    (free-standing in the middle, long side along the room's long side). ``flank_m`` adds a square piece of
    that size on each side at the wall end (night stands beside a bed). ``chance``: probability it is wanted.
    """

    name: str
    length_m: tuple[float, float]
    depth_m: tuple[float, float]
    placement: str = "wall"
    chance: float = 1.0
    flank_m: float = 0.0


_DESK = Item("desk", (1.2, 1.6), (0.7, 0.8))
_SHELF = Item("shelf", (0.8, 1.8), (0.35, 0.45), chance=0.6)
_CABINET = Item("cabinet", (0.8, 1.2), (0.45, 0.6), chance=0.4)
_SOFA = Item("sofa", (1.8, 2.4), (0.85, 0.95))
_TV = Item("tv unit", (1.4, 2.0), (0.4, 0.5))
_COUNTER = Item("counter", (2.0, 3.6), (0.6, 0.65))
_FRIDGE = Item("fridge", (0.6, 0.75), (0.65, 0.75))
_KITCHEN_TABLE = Item("dining table", (1.2, 1.6), (0.8, 0.9), "centre", chance=0.7)

FURNITURE: MappingProxyType[str, tuple[Item, ...]] = MappingProxyType({
    "office": (_DESK, Item("desk", (1.2, 1.6), (0.7, 0.8), chance=0.5), _SHELF, _CABINET),
    "meeting": (Item("meeting table", (1.8, 3.6), (0.9, 1.2), "centre"), Item("credenza", (1.2, 2.0), (0.45, 0.5))),
    "kitchen": (_COUNTER, _FRIDGE, _KITCHEN_TABLE),
    "living": (_SOFA, _TV, Item("coffee table", (1.0, 1.2), (0.5, 0.6), "centre", chance=0.8),
               Item("armchair", (0.8, 0.9), (0.8, 0.9), chance=0.5), _SHELF),
    "living kitchen": (_SOFA, _COUNTER, _FRIDGE, _TV, _KITCHEN_TABLE),
    "dining": (Item("dining table", (1.6, 2.2), (0.9, 1.0), "centre"), Item("sideboard", (1.2, 1.8), (0.45, 0.5))),
    "bedroom": (Item("bed", (0.9, 1.8), (2.0, 2.1), "head", flank_m=0.45), Item("wardrobe", (1.0, 2.2), (0.6, 0.62)),
                Item("desk", (1.0, 1.2), (0.55, 0.6), chance=0.4)),
    "bath": (Item("bathtub", (1.6, 1.75), (0.7, 0.8), chance=0.6), Item("sink", (0.5, 0.7), (0.45, 0.5)),
             Item("toilet", (0.38, 0.42), (0.65, 0.72), "head")),
    "storage": (_SHELF, _SHELF, _CABINET),
    "study": (_DESK, _SHELF, _SHELF),
    "open": (_SHELF, _CABINET, Item("printer", (0.6, 0.8), (0.5, 0.6), chance=0.5)),
    "corridor": (),
    "hall": (),
})


def door_zones(room: Rect, doors: list[Rect]) -> list[Rect]:
    """The part of ``room`` in front of each door cut through one of its walls."""
    depth, side = cells(DOOR_ZONE_DEPTH_M), cells(0.15)
    zones = []
    for d in doors:
        in_row_wall = room.j0 <= d.j0 and d.j1 <= room.j1
        in_column_wall = room.i0 <= d.i0 and d.i1 <= room.i1
        if in_row_wall and d.i1 == room.i0:
            zones.append(Rect(room.i0, d.j0 - side, room.i0 + depth, d.j1 + side))
        elif in_row_wall and d.i0 == room.i1:
            zones.append(Rect(room.i1 - depth, d.j0 - side, room.i1, d.j1 + side))
        elif in_column_wall and d.j1 == room.j0:
            zones.append(Rect(d.i0 - side, room.j0, d.i1 + side, room.j0 + depth))
        elif in_column_wall and d.j0 == room.j1:
            zones.append(Rect(d.i0 - side, room.j1 - depth, d.i1 + side, room.j1))
    return zones


def _candidate(rng: np.random.Generator, room: Rect, item: Item, length: int, depth: int) -> list[Rect]:
    """The rectangles (the piece, then its flanks) of one random placement of ``item`` in ``room``."""
    if item.placement == "centre":
        h, w = (length, depth) if room.h >= room.w else (depth, length)
        jitter = cells(0.2)
        i = room.i0 + (room.h - h) // 2 + int(rng.integers(-jitter, jitter + 1))
        j = room.j0 + (room.w - w) // 2 + int(rng.integers(-jitter, jitter + 1))
        return [Rect(i, j, i + h, j + w)]
    along, away = (depth, length) if item.placement == "head" else (length, depth)
    flank = cells(item.flank_m)
    side = int(rng.integers(4))  # the wall: 0 low rows, 1 high rows, 2 low columns, 3 high columns
    wall_length = room.w if side < 2 else room.h
    span = wall_length - along - 2 * flank
    if span < 0:
        return []
    s = (room.j0 if side < 2 else room.i0) + flank + int(rng.integers(span + 1))
    if side < 2:
        i = room.i0 if side == 0 else room.i1 - away
        fi = room.i0 if side == 0 else room.i1 - flank
        pieces = [Rect(i, s, i + away, s + along), Rect(fi, s - flank, fi + flank, s),
                  Rect(fi, s + along, fi + flank, s + along + flank)]
    else:
        j = room.j0 if side == 2 else room.j1 - away
        fj = room.j0 if side == 2 else room.j1 - flank
        pieces = [Rect(s, j, s + along, j + away), Rect(s - flank, fj, s, fj + flank),
                  Rect(s + along, fj, s + along + flank, fj + flank)]
    return pieces if flank else pieces[:1]


def _local(rect: Rect, room: Rect) -> tuple[slice, slice]:
    """``rect`` as slices of an array covering ``room``, clipped to it."""
    return (slice(max(rect.i0 - room.i0, 0), max(min(rect.i1, room.i1) - room.i0, 0)),
            slice(max(rect.j0 - room.j0, 0), max(min(rect.j1, room.j1) - room.j0, 0)))


def furnish(rng: np.random.Generator, rooms: list[Room], doors: list[Rect], placed: list[Furniture]) -> list[Furniture]:
    """``placed`` plus each room's catalogue pieces, clear of the door zones and of every other piece."""
    out = list(placed)
    for index, room in enumerate(rooms):
        r = room.rect
        taken = np.zeros((r.h, r.w), dtype=bool)
        for zone in door_zones(r, doors):
            taken[_local(zone, r)] = True
        for piece in placed:
            if piece.room == index:
                taken[_local(piece.rect.grown(cells(GAP_M)), r)] = True
        for item in FURNITURE[room.kind]:
            if rng.random() >= item.chance:
                continue
            length, depth = cells(rng.uniform(*item.length_m)), cells(rng.uniform(*item.depth_m))
            keep = cells(TABLE_GAP_M if item.placement == "centre" else GAP_M)
            for _ in range(_TRIES):
                pieces = _candidate(rng, r, item, length, depth)
                if not pieces or not all(p.inside(r) for p in pieces):
                    continue
                if item.placement == "centre" and not pieces[0].grown(keep).inside(r):
                    continue
                if any(taken[_local(p.grown(keep), r)].any() for p in pieces):
                    continue
                for k, p in enumerate(pieces):
                    out.append(Furniture(item.name if k == 0 else "night stand", p, index))
                    taken[_local(p, r)] = True
                break
    return out
