"""Shared figure set-up: figures drawn without pyplot, saved atomically.

A figure is a ``matplotlib.figure.Figure`` of its own, which renders to a file
through the format's own canvas (Agg for PNG): hexagait never picks or changes
matplotlib's backend, so a user's interactive session keeps theirs.
"""

from __future__ import annotations

import io
from pathlib import Path
from typing import Any

from matplotlib.figure import Figure

from hexagait.atomic import atomic_write


def new_figure(**kwargs: Any) -> Figure:
    """An empty figure (``figsize=...``), held by no GUI and no pyplot state."""
    return Figure(**kwargs)


def subplots(*args: Any, figsize: tuple[float, float], **kwargs: Any) -> tuple[Figure, Any]:
    """A figure and its axes, as ``pyplot.subplots`` gives them, without pyplot."""
    figure = Figure(figsize=figsize)
    return figure, figure.subplots(*args, **kwargs)


def save_figure(figure: Figure, path: str | Path) -> Path:
    """Save a figure atomically in the format its suffix names (.png, .svg, .pdf)."""
    target = Path(path)
    fmt = target.suffix.lstrip(".").lower() or "png"
    buffer = io.BytesIO()
    figure.savefig(buffer, format=fmt, dpi=150, bbox_inches="tight")
    atomic_write(target, lambda handle: handle.write(buffer.getvalue()))
    return target
