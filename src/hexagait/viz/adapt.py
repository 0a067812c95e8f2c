"""The adaptation figure: how long each damaged robot took, and how well it walks after."""

from __future__ import annotations

import warnings
from collections import defaultdict
from pathlib import Path
from typing import Any

import matplotlib
import numpy as np

from hexagait.facts import STRAIGHT_DRIFT_DEG
from hexagait.viz.style import save_figure, subplots


def plot_adaptation(rows: list[dict[str, Any]], path: str | Path) -> Path:
    """Three panels, a colour a fault. Left: the damaged robot's speed over the last
    transitions against transitions after the fault (mean over the seeds still adapting,
    range shaded, a dot where a seed stopped early), and learning from scratch on one
    robot. Middle: each seed's transitions spent adapting against its gait's speed as the
    planner measures one (from s0), beside learning from scratch at the whole budget.
    Right: each seed's heading drift over its walk (its last stride's mean heading)."""
    by_fault: dict[str, list[dict[str, Any]]] = defaultdict(list)
    for row in rows:
        by_fault[row["fault"]].append(row)
    figure, (curves, outcome, drift) = subplots(1, 3, figsize=(16, 4.8), width_ratios=(3, 2, 1.2))
    colors = matplotlib.colormaps["tab10"]
    for i, (fault, group) in enumerate(by_fault.items()):
        tripod = group[0]["healthy_tripod_m_s"]
        _plot_curves(curves, group, tripod, colors(i), f"{fault} ({len(group)} seeds)")
        spent = [r["transitions"] if "transitions" in r else len(r["speeds_m_s"]) for r in group]
        outcome.plot(
            spent, [r["from_s0_speed_m_s"] / tripod for r in group], "o", color=colors(i), ms=5
        )
        outcome.plot(
            [r["scratch"][-1][0] for r in group],
            [r["scratch"][-1][1] / tripod for r in group],
            "o",
            mfc="none",
            color=colors(i),
            ms=5,
        )
        drift.plot(
            [i] * len(group), [r["heading_drift_deg"] for r in group], "o", color=colors(i), ms=5
        )
    drift.axhspan(-STRAIGHT_DRIFT_DEG, STRAIGHT_DRIFT_DEG, color="0.85", zorder=0)
    drift.set_xticks(range(len(by_fault)), [f.replace(",", "+") for f in by_fault])
    drift.tick_params(axis="x", labelrotation=45, labelsize=7)
    drift.set_xlim(-0.5, len(by_fault) - 0.5)
    most_deg = max([2 * STRAIGHT_DRIFT_DEG] + [abs(r["heading_drift_deg"]) + 1 for r in rows])
    drift.set_ylim(-most_deg, most_deg)  # every robot shown, however far it turned
    drift.set_ylabel("heading drift over the walk, deg", labelpad=0)
    drift.set_title(f"Heading (within {STRAIGHT_DRIFT_DEG:g} deg shaded)")
    curves.plot(
        [], [], color="0.4", linestyle=":", marker="o", ms=3, label="from scratch, one robot"
    )
    curves.set_xlabel("transitions after the fault (0.4 s each)")
    curves.set_ylabel("speed over the last 40 / healthy tripod")
    curves.set_ylim(-0.1, 0.7)
    curves.set_title("Walking again after a leg fails, under unknown physics")
    curves.legend(fontsize=7, loc="upper right", ncol=2)
    outcome.plot([], [], "o", color="0.4", ms=5, label="adapted: its gait from s0")
    outcome.plot([], [], "o", color="0.4", mfc="none", ms=5, label="learning from scratch")
    outcome.set_xlabel("transitions spent")
    outcome.set_ylabel("speed along +x / healthy tripod")
    outcome.set_ylim(-0.05, 0.7)
    outcome.set_title("Robot time against the gait found")
    outcome.legend(fontsize=7, loc="center right")
    for axes in (curves, outcome):
        axes.grid(alpha=0.3)
    return save_figure(figure, path)


def _plot_curves(
    axes: Any, group: list[dict[str, Any]], tripod: float, color: Any, label: str
) -> None:
    """One fault's speed curves: the mean of the seeds still adapting, their range, a dot
    where a seed stopped early, and learning from scratch (dotted)."""
    ends = [len(r["speeds_m_s"]) for r in group]
    longest = max(ends)
    speeds = np.full((len(group), longest), np.nan)  # NaN after a seed stopped adapting
    for row, r in zip(speeds, group, strict=True):
        row[: len(r["speeds_m_s"])] = np.asarray(r["speeds_m_s"]) / tripod
    t = np.arange(1, longest + 1)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # columns where every seed stopped
        mean, low, high = (f(speeds, axis=0) for f in (np.nanmean, np.nanmin, np.nanmax))
    axes.plot(t, mean, color=color, label=label)
    axes.fill_between(t, low, high, color=color, alpha=0.15)
    stops = [
        (n, speeds[k, n - 1])
        for k, (n, r) in enumerate(zip(ends, group, strict=True))
        if n < r.get("budget", longest)
    ]
    if stops:
        axes.plot(*zip(*stops, strict=True), "o", color=color, ms=4)
    scratch = np.array([[v for _, v in r["scratch"]] for r in group]) / tripod
    ticks = [s for s, _ in group[0]["scratch"]]
    axes.plot(ticks, scratch.mean(axis=0), color=color, linestyle=":", marker="o", ms=3)
