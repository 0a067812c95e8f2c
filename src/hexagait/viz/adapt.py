"""The adaptation figure: walking speed against transitions after a leg fails."""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path
from typing import Any

import matplotlib
import numpy as np

from hexagait.viz.style import save_figure, subplots


def plot_adaptation(rows: list[dict[str, Any]], path: str | Path) -> Path:
    """Per fault: the damaged robot's speed over the last transitions against transitions
    after the fault (mean over seeds, range shaded), and learning from scratch on one robot."""
    by_fault: dict[str, list[dict[str, Any]]] = defaultdict(list)
    for row in rows:
        by_fault[row["fault"]].append(row)
    figure, axes = subplots(figsize=(9, 4.8))
    colors = matplotlib.colormaps["tab10"]
    for i, (fault, group) in enumerate(by_fault.items()):
        tripod = group[0]["healthy_tripod_m_s"]
        speeds = np.array([r["speeds_m_s"] for r in group]) / tripod
        t = np.arange(1, speeds.shape[1] + 1)
        axes.plot(t, speeds.mean(axis=0), color=colors(i), label=f"{fault} ({len(group)} seeds)")
        axes.fill_between(t, speeds.min(axis=0), speeds.max(axis=0), color=colors(i), alpha=0.15)
        scratch = np.array([[v for _, v in r["scratch"]] for r in group]) / tripod
        ticks = [s for s, _ in group[0]["scratch"]]
        axes.plot(ticks, scratch.mean(axis=0), color=colors(i), linestyle=":", marker="o", ms=3)
    axes.plot([], [], color="0.4", linestyle=":", marker="o", ms=3, label="from scratch, one robot")
    axes.set_xlabel("transitions after the fault (0.4 s each)")
    axes.set_ylabel("speed over the last 40 / healthy tripod")
    axes.set_title("Walking again after a leg fails, under unknown physics")
    axes.grid(alpha=0.3)
    axes.legend(fontsize=8, loc="upper left")
    return save_figure(figure, path)
