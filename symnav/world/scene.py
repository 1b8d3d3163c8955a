"""Scenes and episodes: the 2-D worlds every later stage runs on (docs/design.md, "World").

A :class:`Scene` is a boolean obstacle grid at ``res`` metres per cell (5 cm), with obstacles read as vertical
prisms from the floor to :data:`WALL_HEIGHT_M`; every cell that is neither free floor nor obstacle in the source
(outside the building, unknown cells of a ROS map) is an obstacle too. Its ``navigable`` mask holds the cells
where the agent's disk fits, restricted to the largest connected free region, where episodes start.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage

from symnav.errors import SymnavError

CELL_M = 0.05
AGENT_RADIUS_M = 0.18
WALL_HEIGHT_M = 2.5


def agent_fits(obstacle: np.ndarray, res: float = CELL_M, radius: float = AGENT_RADIUS_M) -> np.ndarray:
    """Cells where the agent's disk (centred on the cell centre) overlaps no obstacle square. The disk meets the
    square at cell offset (di, dj) when the square's nearest point is within ``radius``:
    ``(max(|di| - 1/2, 0)^2 + max(|dj| - 1/2, 0)^2) res^2 <= radius^2`` (cells outside the grid are solid)."""
    reach = int(np.ceil(radius / res + 0.5))
    gap = np.maximum(np.abs(np.arange(-reach, reach + 1)) - 0.5, 0.0) * res
    disk = gap[:, None] ** 2 + gap[None, :] ** 2 <= radius**2
    return ~ndimage.binary_dilation(obstacle, disk, border_value=1)


def navigable_mask(obstacle: np.ndarray, res: float = CELL_M, radius: float = AGENT_RADIUS_M) -> np.ndarray:
    """The largest 4-connected region of :func:`agent_fits`."""
    free = agent_fits(obstacle, res, radius)
    labels, n = ndimage.label(free)
    if n == 0:
        return free
    sizes = np.bincount(labels.ravel())
    sizes[0] = 0
    return labels == int(np.argmax(sizes))


@dataclass(frozen=True, eq=False)
class Scene:
    """One floor: ``obstacle[i, j]`` is True where cell (row i, column j) is solid.

    Metric frame: the point (x, y) metres lies in cell (i, j) = (floor(y / res), floor(x / res)).
    """

    name: str
    source: str
    obstacle: np.ndarray
    res: float = CELL_M
    navigable: np.ndarray = field(init=False, repr=False)
    origin: tuple[float, float] = (0.0, 0.0)  # source-frame (x, y) metres of the grid corner, for reference

    def __post_init__(self) -> None:
        obstacle = np.ascontiguousarray(self.obstacle, dtype=bool)
        object.__setattr__(self, "obstacle", obstacle)
        object.__setattr__(self, "navigable", navigable_mask(obstacle, self.res))
        if not self.navigable.any():
            raise SymnavError(
                f"scene '{self.name}' has no navigable area (no free region fits the agent's "
                f"{AGENT_RADIUS_M} m radius); check that free space is white/free in the map."
            )

    @property
    def shape(self) -> tuple[int, int]:
        return self.obstacle.shape  # type: ignore[return-value]

    @property
    def navigable_area_m2(self) -> float:
        return float(self.navigable.sum()) * self.res**2

    def cell_of(self, x: float, y: float) -> tuple[int, int]:
        return int(np.floor(y / self.res)), int(np.floor(x / self.res))

    def is_navigable(self, x: float, y: float) -> bool:
        i, j = self.cell_of(x, y)
        h, w = self.shape
        return 0 <= i < h and 0 <= j < w and bool(self.navigable[i, j])

    def sample_start(self, rng: np.random.Generator) -> tuple[float, float, float]:
        """A start pose (x, y, theta) uniform over the navigable cells' centres and over headings."""
        cells = np.flatnonzero(self.navigable)
        i, j = np.unravel_index(cells[rng.integers(len(cells))], self.shape)
        theta = float(rng.uniform(-np.pi, np.pi))
        return (float((j + 0.5) * self.res), float((i + 0.5) * self.res), theta)


@dataclass(frozen=True)
class Episode:
    """One exploration episode: a scene spec and a start pose (x, y metres, theta radians) in its frame."""

    scene: str
    start: tuple[float, float, float]

    def to_json(self) -> dict:
        return {"scene": self.scene, "start": [round(v, 6) for v in self.start]}

    @staticmethod
    def from_json(obj: dict) -> Episode:
        x, y, theta = obj["start"]
        return Episode(scene=str(obj["scene"]), start=(float(x), float(y), float(theta)))
