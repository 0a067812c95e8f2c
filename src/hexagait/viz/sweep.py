"""Figure of a sweep: speed ratio and iterations to converge per configuration, over seeds."""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path

import numpy as np

from hexagait.viz.style import save_figure, subplots


def plot_sweep(rows: list[dict[str, object]], path: str | Path) -> Path:
    """Bars: the mean over seeds, whiskers: the spread (min to max), per configuration."""
    groups: dict[str, list[dict[str, object]]] = defaultdict(list)
    for row in rows:
        if row["status"] == "done":
            groups[str(row["configuration"])].append(row)
    labels = list(groups)
    figure, axes = subplots(1, 3, figsize=(max(11, 3.0 * len(labels)), 4.2))
    for panel, key, ylabel in (
        (axes[0], "speed_ratio", "learned / healthy tripod speed"),
        (axes[1], "converged_at", "iterations to converge"),
        (axes[2], "explored_pairs", "state-action pairs explored"),
    ):
        means, lows, highs = [], [], []
        for label in labels:
            values = np.array([float(r[key]) for r in groups[label] if r.get(key, "") != ""])
            mean = values.mean() if len(values) else np.nan
            means.append(mean)
            # Clipped at 0: the mean of equal seeds can miss their value by an ulp.
            lows.append(max(mean - values.min(), 0.0) if len(values) else 0.0)
            highs.append(max(values.max() - mean, 0.0) if len(values) else 0.0)
        positions = np.arange(len(labels))
        panel.bar(positions, means, yerr=[lows, highs], capsize=4, color="tab:blue")
        panel.set_xticks(positions, labels, rotation=30, ha="right", fontsize=8)
        panel.set_ylabel(ylabel)
        panel.grid(axis="y", alpha=0.3)
    axes[0].axhline(1.0, color="tab:orange", linestyle="--", linewidth=1)
    seeds = max((len(g) for g in groups.values()), default=0)
    figure.suptitle(f"Sweep: mean over up to {seeds} seeds, whiskers min to max")
    figure.subplots_adjust(wspace=0.4, bottom=0.3)
    return save_figure(figure, path)
