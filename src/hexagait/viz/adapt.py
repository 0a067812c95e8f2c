"""The adaptation figure: walking speed against transitions after a leg fails."""

from __future__ import annotations

import warnings
from collections import defaultdict
from pathlib import Path
from typing import Any

import matplotlib
import numpy as np

from hexagait.viz.style import save_figure, subplots


def plot_adaptation(rows: list[dict[str, Any]], path: str | Path) -> Path:
    """Per fault: the damaged robot's speed over the last transitions against transitions
    after the fault (mean over the seeds still adapting, range shaded, a dot where a seed
    stopped early), and learning from scratch on one robot."""
    by_fault: dict[str, list[dict[str, Any]]] = defaultdict(list)
    for row in rows:
        by_fault[row["fault"]].append(row)
    figure, axes = subplots(figsize=(9, 4.8))
    colors = matplotlib.colormaps["tab10"]
    for i, (fault, group) in enumerate(by_fault.items()):
        tripod = group[0]["healthy_tripod_m_s"]
        longest = max(len(r["speeds_m_s"]) for r in group)
        speeds = np.full((len(group), longest), np.nan)  # NaN after a seed stopped adapting
        for row, r in zip(speeds, group, strict=True):
            row[: len(r["speeds_m_s"])] = np.asarray(r["speeds_m_s"]) / tripod
        t = np.arange(1, longest + 1)
        with np.errstate(all="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)  # columns where every seed stopped
            mean, low, high = (f(speeds, axis=0) for f in (np.nanmean, np.nanmin, np.nanmax))
        axes.plot(t, mean, color=colors(i), label=f"{fault} ({len(group)} seeds)")
        axes.fill_between(t, low, high, color=colors(i), alpha=0.15)
        ends = [len(r["speeds_m_s"]) for r in group]
        stops = [
            (n, speeds[k, n - 1])
            for k, (n, r) in enumerate(zip(ends, group, strict=True))
            if n < r.get("budget", longest)
        ]
        if stops:
            axes.plot(*zip(*stops, strict=True), "o", color=colors(i), ms=4)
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
