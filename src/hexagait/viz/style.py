"""Shared figure set-up: a non-interactive backend and atomic saving."""

from __future__ import annotations

import io
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # figures are files; no display is assumed

import matplotlib.pyplot as plt

from hexagait.atomic import atomic_write


def save_figure(figure: plt.Figure, path: str | Path) -> Path:
    """Save a figure atomically in the format its suffix names (.png, .svg, .pdf); close it."""
    target = Path(path)
    fmt = target.suffix.lstrip(".").lower() or "png"
    buffer = io.BytesIO()
    figure.savefig(buffer, format=fmt, dpi=150, bbox_inches="tight")
    plt.close(figure)
    atomic_write(target, lambda handle: handle.write(buffer.getvalue()))
    return target
