"""Floor-plan primitives in grid cells: rectangles, rooms, furniture, shared walls, rendering to obstacles.

The procedural generator (:mod:`symnav.world.procedural`) builds every plan from half-open cell rectangles on
the 5 cm grid: rooms are free rectangles separated by walls of a whole number of cells, doors are rectangles cut
through a wall, furniture is rectangles set back to solid.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from symnav.world.scene import CELL_M


def cells(metres: float) -> int:
    """A length in metres as a whole number of 5 cm cells."""
    return int(round(metres / CELL_M))


@dataclass(frozen=True)
class Rect:
    """Half-open cell rectangle: rows ``i0 .. i1 - 1``, columns ``j0 .. j1 - 1``."""

    i0: int
    j0: int
    i1: int
    j1: int

    @property
    def h(self) -> int:
        return self.i1 - self.i0

    @property
    def w(self) -> int:
        return self.j1 - self.j0

    def length(self, axis: int) -> int:
        """Extent along ``axis`` (0 = rows)."""
        return self.h if axis == 0 else self.w

    @property
    def area_m2(self) -> float:
        return self.h * self.w * CELL_M**2

    @property
    def slices(self) -> tuple[slice, slice]:
        return slice(max(self.i0, 0), max(self.i1, 0)), slice(max(self.j0, 0), max(self.j1, 0))

    @property
    def centre_cell(self) -> tuple[int, int]:
        return (self.i0 + self.i1) // 2, (self.j0 + self.j1) // 2

    def grown(self, d: int) -> Rect:
        return Rect(self.i0 - d, self.j0 - d, self.i1 + d, self.j1 + d)

    def shifted(self, di: int, dj: int) -> Rect:
        return Rect(self.i0 + di, self.j0 + dj, self.i1 + di, self.j1 + dj)

    def inside(self, other: Rect) -> bool:
        return other.i0 <= self.i0 and other.j0 <= self.j0 and self.i1 <= other.i1 and self.j1 <= other.j1

    def disjoint(self, other: Rect) -> bool:
        return self.i1 <= other.i0 or other.i1 <= self.i0 or self.j1 <= other.j0 or other.j1 <= self.j0

    def split(self, axis: int, at: int, wall: int) -> tuple[Rect, Rect]:
        """Cut at offset ``at`` along ``axis``, leaving a wall of ``wall`` cells between the two halves."""
        if axis == 0:
            return (Rect(self.i0, self.j0, self.i0 + at, self.j1),
                    Rect(self.i0 + at + wall, self.j0, self.i1, self.j1))
        return (Rect(self.i0, self.j0, self.i1, self.j0 + at),
                Rect(self.i0, self.j0 + at + wall, self.i1, self.j1))

    def strips(self, axis: int, lengths: list[int], wall: int) -> list[Rect]:
        """Consecutive pieces along ``axis`` with walls between: ``lengths`` give all but the last, which takes
        the rest."""
        pieces, rest = [], self
        for length in lengths:
            piece, rest = rest.split(axis, length, wall)
            pieces.append(piece)
        return [*pieces, rest]

    def transformed(self, shape: tuple[int, int], k: int) -> Rect:
        """This rectangle under the grid symmetry ``k`` of a grid of ``shape`` (bit 0: transpose, bit 1: flip
        rows, bit 2: flip columns), as :func:`transform_grid` applies it."""
        h, w = shape
        r = self
        if k & 1:
            r, (h, w) = Rect(r.j0, r.i0, r.j1, r.i1), (w, h)
        if k & 2:
            r = Rect(h - r.i1, r.j0, h - r.i0, r.j1)
        if k & 4:
            r = Rect(r.i0, w - r.j1, r.i1, w - r.j0)
        return r


def transform_grid(grid: np.ndarray, k: int) -> np.ndarray:
    """``grid`` under the symmetry ``k`` of :meth:`Rect.transformed`."""
    if k & 1:
        grid = grid.T
    if k & 2:
        grid = grid[::-1]
    if k & 4:
        grid = grid[:, ::-1]
    return np.ascontiguousarray(grid)


@dataclass(frozen=True)
class Room:
    rect: Rect
    kind: str


@dataclass(frozen=True)
class Furniture:
    name: str
    rect: Rect
    room: int


def shared_wall(a: Rect, b: Rect, wall: int) -> tuple[int, int, int, int] | None:
    """The wall between rooms ``a`` and ``b`` as ``(axis, start, low, high)``, or None if they are not neighbours.

    ``axis`` is 0 when one room lies above the other (the wall runs along columns), ``start`` is the wall's first
    row (or column) and ``[low, high)`` the overlap of the two rooms along the wall.
    """
    for axis, (a0, a1, b0, b1, lo, hi) in enumerate((
        (a.i0, a.i1, b.i0, b.i1, max(a.j0, b.j0), min(a.j1, b.j1)),
        (a.j0, a.j1, b.j0, b.j1, max(a.i0, b.i0), min(a.i1, b.i1)),
    )):
        if hi <= lo:
            continue
        if b0 - a1 == wall:
            return axis, a1, lo, hi
        if a0 - b1 == wall:
            return axis, b1, lo, hi
    return None


def render(shape: tuple[int, int], rooms: list[Room], doors: list[Rect], furniture: list[Furniture]) -> np.ndarray:
    """The obstacle grid: solid everywhere but rooms and doors, furniture solid again."""
    obstacle = np.ones(shape, dtype=bool)
    for room in rooms:
        obstacle[room.rect.slices] = False
    for door in doors:
        obstacle[door.slices] = False
    for piece in furniture:
        obstacle[piece.rect.slices] = True
    return obstacle
