"""Pictures of an episode: the ground truth beside the agent's own map (``map.png``) and a GIF of the episode.

Both are drawn by one :class:`EpisodeFigure` on one crop of the scene frame: the agent's map is built in the map
frame (the start pose, heading 0; docs/architecture.md, "Mapping"), so it is carried into the scene frame by the true
start pose (:func:`map_to_scene`) and the two panels line up cell for cell up to the pose estimate's drift. Colours:
free cells white (in the agent's map: not mapped yet), obstacles grey, cells seen (the paper's metric) blue, seen
obstacles black, the path red, its start a green dot and its end an orange cross; every figure carries that legend
(a figure of the agent's map alone, as ``symnav replay`` draws it, carries :data:`MAP_LEGEND`: explored, not seen).
:func:`draw_map` (an RGB raster of the same colours with the path burnt in) serves the report's path figures.
"""

from __future__ import annotations

import textwrap
from dataclasses import dataclass
from pathlib import Path

import imageio.v3 as iio
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from symnav.io import atomic_write

FREE = np.array([255, 255, 255], np.uint8)
SOLID = np.array([110, 110, 110], np.uint8)
SEEN_FREE = np.array([158, 202, 225], np.uint8)
SEEN_SOLID = np.array([20, 20, 20], np.uint8)
PATH = np.array([215, 25, 28], np.uint8)
START, END = "#1a9641", "#fdae61"
CHARS_PER_INCH = 13  # characters of a 9-point title per inch of panel, to wrap titles onto narrow panels
STACK_ASPECT = 2.0  # a crop this many times wider than tall stacks the panels one above the other
LEGEND_4_COLUMNS_INCHES = 8.0  # the legend's width in four columns at 8 points

Box = tuple[slice, slice]


def crop_box(mask: np.ndarray, margin: int = 10) -> Box:
    """The bounding box of ``mask`` grown by ``margin`` cells, clipped to the grid."""
    rows, cols = np.nonzero(mask)
    if rows.size == 0:
        return slice(0, mask.shape[0]), slice(0, mask.shape[1])
    h, w = mask.shape
    return (
        slice(max(rows.min() - margin, 0), min(rows.max() + margin + 1, h)),
        slice(max(cols.min() - margin, 0), min(cols.max() + margin + 1, w)),
    )


def path_cells(path_xy: np.ndarray, res: float) -> tuple[np.ndarray, np.ndarray]:
    """Rows and columns of the cells a polyline of (x, y) metres passes through (sampled every half cell)."""
    if len(path_xy) < 2:
        pts = np.asarray(path_xy, dtype=float).reshape(-1, 2)
    else:
        seg = np.diff(path_xy, axis=0)
        n = np.maximum(np.ceil(np.hypot(seg[:, 0], seg[:, 1]) / (0.5 * res)).astype(int), 1)
        pts = np.concatenate(
            [path_xy[i] + np.outer(np.arange(k) / k, seg[i]) for i, k in enumerate(n)] + [path_xy[-1:]]
        )
    return np.floor(pts[:, 1] / res).astype(int), np.floor(pts[:, 0] / res).astype(int)


def cells_image(solid: np.ndarray, seen: np.ndarray) -> np.ndarray:
    """RGB image (rows = y) of a solid/seen grid in the legend's colours."""
    img = np.where(solid[..., None], SOLID, FREE)
    img[seen & ~solid] = SEEN_FREE
    img[seen & solid] = SEEN_SOLID
    return img


def draw_map(solid: np.ndarray, seen: np.ndarray, path_xy: np.ndarray, res: float) -> np.ndarray:
    """RGB image (rows = y) of a solid/seen grid with a path drawn over it."""
    img = cells_image(solid, seen)
    rows, cols = path_cells(np.asarray(path_xy)[:, :2], res)
    inside = (rows >= 0) & (rows < solid.shape[0]) & (cols >= 0) & (cols < solid.shape[1])
    img[rows[inside], cols[inside]] = PATH
    return img


def _rotation(theta: float) -> np.ndarray:
    return np.array([[np.cos(theta), -np.sin(theta)], [np.sin(theta), np.cos(theta)]])


def map_to_scene(xy: np.ndarray, start: np.ndarray, map_start: np.ndarray) -> np.ndarray:
    """Map-frame points (N, 2) in the scene frame: the map frame is the scene frame moved to the true start pose
    ``start`` (x, y, theta), whose map-frame pose is ``map_start`` (x, y, 0)."""
    return (np.asarray(xy)[:, :2] - map_start[:2]) @ _rotation(start[2]).T + start[:2]


def map_grid_in_scene(grid: np.ndarray, box: Box, res: float, start: np.ndarray, map_start: np.ndarray) -> np.ndarray:
    """The map-frame bool ``grid`` looked up at the centre of every scene cell of ``box`` (nearest cell; False
    outside the map): the agent's map in the frame of the ground truth."""
    rows, cols = np.mgrid[box[0], box[1]]
    scene_xy = np.stack([(cols + 0.5) * res, (rows + 0.5) * res], axis=-1).reshape(-1, 2)
    map_xy = (scene_xy - start[:2]) @ _rotation(start[2]) + map_start[:2]  # inverse of map_to_scene
    i, j = np.floor(map_xy[:, 1] / res).astype(int), np.floor(map_xy[:, 0] / res).astype(int)
    inside = (i >= 0) & (i < grid.shape[0]) & (j >= 0) & (j < grid.shape[1])
    out = np.zeros(len(scene_xy), dtype=bool)
    out[inside] = grid[i[inside], j[inside]]
    return out.reshape(rows.shape)


@dataclass
class Panel:
    """One map of the figure, already on the figure's crop: ``solid`` and ``seen`` bool (h, w), the path (N, 2)
    in scene-frame metres."""

    name: str
    solid: np.ndarray
    seen: np.ndarray
    path_xy: np.ndarray


def _legend(free: str, solid: str, seen_free: str, seen_solid: str, path: str, start: str, end: str) -> list:
    """The figure's legend: the four cell classes, the path, its start and its end, with these labels."""
    return [
        Patch(facecolor=FREE / 255, edgecolor="0.6", label=free),
        Patch(facecolor=SOLID / 255, edgecolor="0.6", label=solid),
        Patch(facecolor=SEEN_FREE / 255, edgecolor="0.6", label=seen_free),
        Patch(facecolor=SEEN_SOLID / 255, edgecolor="0.6", label=seen_solid),
        Line2D([], [], color=PATH / 255, lw=1.5, label=path),
        Line2D([], [], color=START, marker="o", ls="", markersize=7, label=start),
        Line2D([], [], color=END, marker="X", ls="", markersize=9, markeredgecolor="black", label=end),
    ]


LEGEND = _legend("free (agent: not mapped)", "obstacle", "seen free", "seen obstacle", "path", "start",
                 "end of path (the agent)")
# the agent's map alone (symnav replay): its cells are marked explored on the agent's map, not seen by the camera
MAP_LEGEND = _legend("not mapped", "obstacle", "explored free", "explored obstacle", "estimated path",
                     "start (0, 0)", "end of path")


class EpisodeFigure:
    """Panels side by side (stacked when the crop is wide) over the scene-frame crop ``box``, with the legend and
    a title; :meth:`show` redraws them, so that a video reuses one figure for every frame. ``origin`` is the
    (x, y) in metres of the grid's cell (0, 0) corner (the scene frame's is (0, 0)); ``legend`` the legend's
    entries."""

    def __init__(self, names: list[str], box: Box, res: float, dpi: int = 110,
                 origin: tuple[float, float] = (0.0, 0.0), legend: list | None = None):
        h, w = box[0].stop - box[0].start, box[1].stop - box[1].start
        aspect = w / h
        stacked = aspect > STACK_ASPECT
        panel_w = float(np.clip(4.6 * np.sqrt(aspect), 3.2, 9.0))
        panel_h = float(np.clip(panel_w / aspect, 2.4, 8.0))
        shape = (len(names), 1) if stacked else (1, len(names))
        size = (panel_w + 0.9, len(names) * (panel_h + 0.5) + 1.4) if stacked else \
            (len(names) * (panel_w + 0.9), panel_h + 1.9)
        self.fig = Figure(figsize=size, dpi=dpi, layout="constrained")
        self.fig.get_layout_engine().set(h_pad=0.1)  # inches: keeps a wrapped title clear of the panels' titles
        self.canvas = FigureCanvasAgg(self.fig)
        self.axes = self.fig.subplots(*shape, squeeze=False).ravel()
        extent = (origin[0] + box[1].start * res, origin[0] + box[1].stop * res,
                  origin[1] + box[0].start * res, origin[1] + box[0].stop * res)
        blank = np.zeros((h, w, 3), np.uint8)
        self.images, self.paths, self.starts, self.ends = [], [], [], []
        for ax, name in zip(self.axes, names, strict=True):
            self.images.append(ax.imshow(blank, origin="lower", extent=extent, interpolation="nearest"))
            self.paths.append(ax.plot([], [], color=PATH / 255, lw=1.0)[0])
            self.starts.append(ax.plot([], [], "o", color=START, markersize=6)[0])
            self.ends.append(ax.plot([], [], "X", color=END, markeredgecolor="black", markersize=8)[0])
            ax.set_title(textwrap.fill(name, int(CHARS_PER_INCH * panel_w)), fontsize=9)
            ax.set_xlabel("x (m)")
            ax.set_ylabel("y (m)")
        self.title_width = int(CHARS_PER_INCH * 0.8 * size[0])  # the title's font is larger
        self.title = self.fig.suptitle("")
        ncols = 4 if size[0] >= LEGEND_4_COLUMNS_INCHES else 2  # a narrow figure takes the legend in two columns
        self.fig.legend(handles=LEGEND if legend is None else legend, loc="outside lower center", ncols=ncols,
                        fontsize=8, frameon=False)

    def show(self, panels: list[Panel], title: str) -> None:
        for k, panel in enumerate(panels):
            self.images[k].set_data(cells_image(panel.solid, panel.seen))
            self.paths[k].set_data(panel.path_xy[:, 0], panel.path_xy[:, 1])
            self.starts[k].set_data(panel.path_xy[:1, 0], panel.path_xy[:1, 1])
            self.ends[k].set_data(panel.path_xy[-1:, 0], panel.path_xy[-1:, 1])
        self.title.set_text(textwrap.fill(title, self.title_width))

    def rgb(self) -> np.ndarray:
        """The figure as it is drawn now, RGB (rows from the top)."""
        self.canvas.draw()
        return np.asarray(self.canvas.buffer_rgba())[..., :3].copy()

    def save_png(self, path: Path) -> None:
        atomic_write(path, lambda p: self.fig.savefig(p, format="png"))


def save_gif(path: Path, frames: list[np.ndarray], fps: int = 20) -> None:
    """Frames (RGB, rows from the top, e.g. :meth:`EpisodeFigure.rgb`) as a looping GIF."""
    atomic_write(path, lambda p: iio.imwrite(p, frames, extension=".gif", duration=1000 / fps, loop=0))
