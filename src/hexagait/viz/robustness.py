"""Figure of a robustness evaluation: each gait's success against each physics factor."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from hexagait.viz.style import save_figure, subplots

if TYPE_CHECKING:
    from hexagait.analysis.robustness import GaitRobustness, Robustness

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


MAX_LINES = 8
"""Gaits a figure draws as lines; with more, their styles repeat, and it is a grid of
colours instead (a row a gait)."""


def _edges(result: Robustness, name: str) -> np.ndarray:
    """The bins' edges across a factor's documented range."""
    span = result["ranges"][name]
    return np.linspace(span["low"], span["high"], _BINS + 1)


def _bin_rates(result: Robustness, name: str, gait: GaitRobustness) -> list[float]:
    """A gait's success rate in each bin of a factor (NaN where no draw fell in it)."""
    values = np.asarray(result["factors"][name])
    which = np.clip(np.digitize(values, _edges(result, name)) - 1, 0, _BINS - 1)
    success = np.asarray(gait["success"], dtype=float)
    return [success[which == b].mean() if np.any(which == b) else np.nan for b in range(_BINS)]


def _title(result: Robustness) -> str:
    return (
        f"Success over {result['variations']} physics variations "
        f"(no fall, {result['success']['speed_ratio']:g} of nominal speed, "
        f"heading within {result['success']['heading_drift_deg']:g} deg)"
    )


def plot_robustness(result: Robustness, path: str | Path) -> Path:
    """One panel a factor: success rate of each gait in five bins across its documented
    range; over ``MAX_LINES`` gaits, the same rates as a grid of colours."""
    if len(result["gaits"]) > MAX_LINES:
        return _plot_grid(result, path)
    factors = list(result["factors"])
    figure, axes = subplots(1, len(factors), figsize=(3.2 * len(factors), 3.2), sharey=True)
    for ax, name in zip(np.atleast_1d(axes), factors, strict=True):
        edges = _edges(result, name)
        centres = 0.5 * (edges[:-1] + edges[1:])
        for k, gait in enumerate(result["gaits"]):
            rates = _bin_rates(result, name, gait)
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
    figure.suptitle(_title(result), fontsize=10)
    return save_figure(figure, path)


def _short_names(names: list[str]) -> list[str]:
    """The gaits' names without their run folders, where those are not what tells them
    apart."""
    short = [name.split(" (", 1)[0] if name.endswith(")") else name for name in names]
    return short if len(set(short)) == len(short) else names


def _plot_grid(result: Robustness, path: str | Path) -> Path:
    """A row a gait: its success rate in each factor's bins (low to high), and overall."""
    factors = list(result["factors"])
    gaits = result["gaits"]
    rates = np.array(
        [
            [*(r for name in factors for r in _bin_rates(result, name, gait)), gait["success_rate"]]
            for gait in gaits
        ]
    )
    columns = rates.shape[1]
    figure, axes = subplots(figsize=(0.32 * columns + 5.5, 0.28 * len(gaits) + 1.8))
    image = axes.imshow(rates, vmin=0.0, vmax=1.0, cmap="RdYlGn", aspect="auto")
    axes.set_yticks(range(len(gaits)), _short_names([g["gait"] for g in gaits]), fontsize=7)
    centres = [_BINS * k + (_BINS - 1) / 2 for k in range(len(factors))]
    span = [result["ranges"][n] for n in factors]
    axes.set_xticks(
        [*centres, columns - 1],
        [
            *(
                f"{_LABELS.get(n, n)}\n{r['low']:g} to {r['high']:g}"
                for n, r in zip(factors, span, strict=True)
            ),
            "all",
        ],
        fontsize=7,
    )
    axes.xaxis.tick_top()
    for k in range(1, len(factors) + 1):  # a white gap between factors, and before "all"
        axes.axvline(_BINS * k - 0.5, color="white", linewidth=3)
    for row, rate in enumerate(rates[:, -1]):
        axes.text(columns - 1, row, f"{rate:.0%}", ha="center", va="center", fontsize=6)
    figure.colorbar(image, ax=axes, fraction=0.02, pad=0.01, label="success rate")
    axes.set_title(_title(result) + "; each factor in five bins, low to high", fontsize=9)
    return save_figure(figure, path)
