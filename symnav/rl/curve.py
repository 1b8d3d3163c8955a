"""The training curve: the mean final area of every episode round, as ``curve.csv`` and ``curve.png``."""

from __future__ import annotations

import csv
import io
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from symnav.io import atomic_write_bytes

CSV, PNG = "curve.csv", "curve.png"


def write_curve(curve: list[list[float]], title: str, *folders: Path) -> None:
    """``curve`` rows ``[steps, mean area of the round's episodes (m2), wall seconds]`` into each of ``folders``
    (the plot is drawn once)."""
    text = io.StringIO()
    rows = csv.writer(text, lineterminator="\n")
    rows.writerow(["steps", "mean_episode_area_m2", "wall_s"])
    rows.writerows([int(s), f"{a:.4f}", f"{w:.2f}"] for s, a, w in curve)
    png = io.BytesIO()
    _plot(curve, title).savefig(png, format="png")
    for folder in folders:
        atomic_write_bytes(folder / CSV, text.getvalue().encode())
        atomic_write_bytes(folder / PNG, png.getvalue())


def _plot(curve: list[list[float]], title: str) -> Figure:
    """Each round's mean area, and its running mean over 10 rounds."""
    fig = Figure(figsize=(6, 3.6), dpi=110)
    ax = fig.add_subplot()
    if curve:
        steps, area = np.array([row[0] for row in curve]), np.array([row[1] for row in curve])
        ax.plot(steps, area, color="0.7", lw=0.8, label="episode round")
        k = min(10, len(area))
        ax.plot(steps[k - 1:], np.convolve(area, np.ones(k) / k, mode="valid"), color="C0", lw=1.8,
                label=f"running mean of {k}")
        ax.legend(loc="lower right", fontsize=8)
    ax.set_xlabel("environment steps")
    ax.set_ylabel("area seen at T=1000 (m2)")
    ax.set_title(title, fontsize=10)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig
