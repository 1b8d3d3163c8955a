"""The report's figures as PNG bytes: coverage curves (the paper's ablation figure), paths of two methods on the
same episodes (its path figure) and sample layouts of each domain (its dataset figure); and the caption of the
critic's similarity heat maps."""

from __future__ import annotations

import io

import numpy as np
from matplotlib.figure import Figure

from symnav.eval.figures import crop_box, draw_map
from symnav.world.scene import Scene

SOLID_RANGE = 0.01  # a similarity matrix spanning less than this shows as one colour on the 0-1 scale


def heatmap_caption(similarity: np.ndarray) -> str:
    """The caption of a critic's K x K rotation cosine-similarity heat map
    (:func:`symnav.eval.invariance.save_heatmap`): says why a map is a solid colour, where it is one."""
    similarity = np.asarray(similarity)
    lo, hi = float(similarity.min()), float(similarity.max())
    if hi - lo < SOLID_RANGE:
        return (f"A solid colour because the similarity is {lo:.3f} or more at every pair of rotations (at most "
                f"{hi:.3f}): the critic's features barely change when the state is rotated.")
    return f"The similarity ranges from {lo:.2f} to {hi:.2f} over the pairs of rotations (colour scale 0 to 1)."


def png_bytes(fig: Figure) -> bytes:
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png")
    return buffer.getvalue()


def coverage_curves(series: dict[str, np.ndarray], steps: np.ndarray, title: str) -> bytes:
    """Area seen against step: ``series[label]`` is (runs, len(steps)), each row one run's mean over the split's
    episodes; the line is the mean over runs and the band one standard deviation (ddof 1) either side."""
    fig = Figure(figsize=(6.4, 4.2), dpi=110)
    ax = fig.add_subplot()
    for k, (label, runs) in enumerate(series.items()):
        mean = runs.mean(axis=0)
        std = runs.std(axis=0, ddof=1) if len(runs) > 1 else np.zeros_like(mean)
        ax.plot(steps, mean, color=f"C{k}", lw=1.6, label=f"{label} ({mean[-1]:.1f} m2)")
        ax.fill_between(steps, mean - std, mean + std, color=f"C{k}", alpha=0.2, lw=0)
    ax.set_xlabel("step")
    ax.set_ylabel("area seen (m2)")
    ax.set_title(title, fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    return png_bytes(fig)


def path_grid(rows: list[list[tuple[str, Scene, np.ndarray, np.ndarray, float]]]) -> bytes:
    """A grid of explored maps: ``rows[i][j] = (title, scene, seen, true_path_xy, area_m2)``, one row per episode
    and one column per method, the area written in the corner; each row as tall as its floor's aspect needs."""
    boxes = [crop_box(np.logical_or.reduce([seen for _, _, seen, _, _ in row]) | row[0][1].navigable, margin=10)
             for row in rows]
    heights = [(b[0].stop - b[0].start) / (b[1].stop - b[1].start) for b in boxes]
    fig = Figure(figsize=(4.2 * len(rows[0]), sum(4.2 * h + 0.4 for h in heights)), dpi=90, layout="constrained")
    axes = fig.subplots(len(rows), len(rows[0]), squeeze=False, gridspec_kw={"height_ratios": heights})
    for axes_row, row, box in zip(axes, rows, boxes, strict=True):
        for ax, (title, scene, seen, path, area) in zip(axes_row, row, strict=True):
            res = scene.res
            extent = (box[1].start * res, box[1].stop * res, box[0].start * res, box[0].stop * res)
            ax.imshow(draw_map(scene.obstacle, seen, path, res)[box], origin="lower", extent=extent,
                      interpolation="nearest")
            ax.plot(path[0, 0], path[0, 1], "o", color="#1a9641", markersize=5)
            ax.text(0.02, 0.97, f"{area:.1f} m2", transform=ax.transAxes, va="top", fontsize=11,
                    bbox={"facecolor": "white", "alpha": 0.8, "lw": 0})
            ax.set_title(title, fontsize=9)
            ax.set_xticks([])
            ax.set_yticks([])
    return png_bytes(fig)


def layouts(domains: dict[str, list[Scene]]) -> bytes:
    """Sample floor plans of every domain side by side (a row per domain), at one metric scale per row."""
    columns = max(len(scenes) for scenes in domains.values())
    fig = Figure(figsize=(3.2 * columns, 3.4 * len(domains)), dpi=90)
    axes = fig.subplots(len(domains), columns, squeeze=False)
    for axes_row, (domain, scenes) in zip(axes, domains.items(), strict=True):
        for k, ax in enumerate(axes_row):
            ax.set_xticks([])
            ax.set_yticks([])
            if k >= len(scenes):
                ax.axis("off")
                continue
            scene = scenes[k]
            box = crop_box(scene.navigable, margin=6)
            shade = np.where(scene.navigable[box], 1.0, np.where(scene.obstacle[box], 0.35, 0.8))
            ax.imshow(shade, origin="lower", cmap="gray", vmin=0.0, vmax=1.0, interpolation="nearest")
            ax.set_title(f"{scene.name}\n{scene.navigable_area_m2:.0f} m2", fontsize=8)
        axes_row[0].set_ylabel(domain, fontsize=10)
    fig.tight_layout()
    return png_bytes(fig)
