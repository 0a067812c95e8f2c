"""Figure of a robustness evaluation: each gait's success against each physics factor."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from hexagait.viz.style import plt, save_figure

_BINS = 5
_STYLES = ("-", "--", "-.", ":")
_MARKERS = ("o", "s", "^", "D")
_LABELS = {
    "friction": "friction scale",
    "mass": "body mass scale",
    "strength": "servo strength scale",
    "latency_s": "latency (s)",
    "sensor_noise_n": "touch noise (N, 1 sd)",
}


def plot_robustness(result: dict[str, Any], path: str | Path) -> Path:
    """One panel a factor: success rate of each gait in five bins across its documented range."""
    factors = list(result["factors"])
    figure, axes = plt.subplots(1, len(factors), figsize=(3.2 * len(factors), 3.2), sharey=True)
    for ax, name in zip(np.atleast_1d(axes), factors, strict=True):
        values = np.asarray(result["factors"][name])
        span = result["ranges"][name]
        edges = np.linspace(span["low"], span["high"], _BINS + 1)
        which = np.clip(np.digitize(values, edges) - 1, 0, _BINS - 1)
        centres = 0.5 * (edges[:-1] + edges[1:])
        for k, gait in enumerate(result["gaits"]):
            success = np.asarray(gait["success"], dtype=float)
            rates = [
                success[which == b].mean() if np.any(which == b) else np.nan for b in range(_BINS)
            ]
            ax.plot(  # styles and sizes differ so that gaits on the same line all show
                centres,
                rates,
                linestyle=_STYLES[k % len(_STYLES)],
                marker=_MARKERS[k % len(_MARKERS)],
                markersize=9 - 1.5 * (k % 4),
                label=f"{gait['gait']} ({gait['success_rate']:.1%})",
            )
        ax.set_xlabel(_LABELS.get(name, name))
        ax.set_ylim(-0.03, 1.03)
        ax.grid(alpha=0.3)
    first = np.atleast_1d(axes)[0]
    first.set_ylabel("success rate")
    handles, labels = first.get_legend_handles_labels()
    figure.tight_layout(rect=(0, 0, 1, 0.92))  # room for the title above
    figure.legend(  # below the panels; saving with a tight box makes room for it
        handles, labels, loc="upper center", ncol=2, fontsize=8, bbox_to_anchor=(0.5, 0.0)
    )
    figure.suptitle(
        f"Success over {result['variations']} physics variations "
        f"(no fall, {result['success']['speed_ratio']:g} of nominal speed, "
        f"heading within {result['success']['heading_drift_deg']:g} deg)",
        fontsize=10,
    )
    return save_figure(figure, path)
