"""Pictures of an episode: the explored map with the trajectory (``map.png``) and a GIF of the episode.

Frames are drawn with NumPy (fast enough for a frame every few steps); the still adds titles with matplotlib.
Colours: solid cells dark grey, free cells white, cells seen (the paper's metric) blue, seen solid cells black,
the true path red, the start a green dot.
"""

from __future__ import annotations

from pathlib import Path

import imageio.v3 as iio
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from symnav.io import atomic_write  # noqa: E402

FREE = np.array([255, 255, 255], np.uint8)
SOLID = np.array([110, 110, 110], np.uint8)
SEEN_FREE = np.array([158, 202, 225], np.uint8)
SEEN_SOLID = np.array([20, 20, 20], np.uint8)
PATH = np.array([215, 25, 28], np.uint8)


def crop_box(mask: np.ndarray, margin: int = 10) -> tuple[slice, slice]:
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


def draw_map(solid: np.ndarray, seen: np.ndarray, path_xy: np.ndarray, res: float) -> np.ndarray:
    """RGB image (rows = y) of a solid/seen grid with a path drawn over it."""
    img = np.where(solid[..., None], SOLID, FREE)
    img[seen & ~solid] = SEEN_FREE
    img[seen & solid] = SEEN_SOLID
    rows, cols = path_cells(np.asarray(path_xy)[:, :2], res)
    inside = (rows >= 0) & (rows < solid.shape[0]) & (cols >= 0) & (cols < solid.shape[1])
    img[rows[inside], cols[inside]] = PATH
    return img


def save_map_png(
    path: Path,
    panels: list[tuple[str, np.ndarray, np.ndarray, np.ndarray, np.ndarray]],
    res: float,
    title: str,
) -> None:
    """Side-by-side panels ``(name, solid, seen, path_xy, crop_mask)``, e.g. the ground truth and the agent's map."""
    fig, axes = plt.subplots(1, len(panels), figsize=(6 * len(panels), 6), dpi=110, squeeze=False)
    for ax, (name, solid, seen, path_xy, crop_mask) in zip(axes[0], panels, strict=True):
        box = crop_box(crop_mask, margin=20)
        img = draw_map(solid, seen, path_xy, res)[box]
        extent = (box[1].start * res, box[1].stop * res, box[0].start * res, box[0].stop * res)
        ax.imshow(img, origin="lower", extent=extent, interpolation="nearest")
        ax.plot(path_xy[0, 0], path_xy[0, 1], "o", color="#1a9641", markersize=6)
        ax.set_title(name)
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
    fig.suptitle(title)
    fig.tight_layout()
    atomic_write(path, lambda p: fig.savefig(p, format="png"))
    plt.close(fig)


def save_gif(path: Path, frames: list[np.ndarray], fps: int = 20) -> None:
    """Frames (rows = y) as a looping GIF, flipped so that y points up as in ``map.png``."""
    atomic_write(path, lambda p: iio.imwrite(p, [f[::-1] for f in frames], extension=".gif",
                                             duration=1000 / fps, loop=0))
