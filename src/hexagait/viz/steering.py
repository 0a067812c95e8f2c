"""Figures of steering: a path planned and walked, and the gait library's walks."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from hexagait.viz.style import plt, save_figure


def plot_path(
    path_m: np.ndarray,
    walks: Sequence[tuple[str, np.ndarray, np.ndarray]],
    out: str | Path,
    title: str = "",
) -> Path:
    """The planned path and each walk's body-centre track (label, x, y), to scale."""
    figure, ax = plt.subplots(figsize=(5.5, 5.0))
    ax.plot(path_m[:, 0], path_m[:, 1], color="0.6", lw=6, alpha=0.5, label="planned")
    ax.plot(path_m[[0, -1], 0], path_m[[0, -1], 1], "k+", ms=10)
    for label, x, y in walks:
        ax.plot(x, y, lw=1.2, label=label)
        ax.plot(x[-1], y[-1], "o", ms=4)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.grid(alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    if title:
        ax.set_title(title, fontsize=10)
    return save_figure(figure, out)


def plot_library(tracks: Sequence[tuple[str, np.ndarray, np.ndarray]], out: str | Path) -> Path:
    """Every library gait's body-centre track from the origin, to scale."""
    figure, ax = plt.subplots(figsize=(6.0, 6.0))
    colours = plt.get_cmap("tab20")  # twelve gaits: more colours than the default cycle's ten
    for i, (label, x, y) in enumerate(tracks):
        ax.plot(x, y, lw=1.2, label=label, color=colours(2 * i % 20 + i // 10))
        ax.annotate(label, (x[-1], y[-1]), fontsize=7)
    ax.plot([0], [0], "k+", ms=10)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title("gait library: 120 transitions from s0, open loop", fontsize=10)
    ax.grid(alpha=0.3)
    return save_figure(figure, out)
