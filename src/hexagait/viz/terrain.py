"""Figure of a terrain evaluation: each gait's success, and how far it got, against difficulty."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from hexagait.viz.style import save_figure, subplots

if TYPE_CHECKING:
    from hexagait.analysis.terrain import TerrainTable

_STYLES = ("-", "--", "-.", ":")
_MARKERS = ("o", "s", "^", "D", "v", "P")


def plot_terrain_table(result: TerrainTable, path: str | Path) -> Path:
    """One column a kind of ground: success rate (top) and mean distance walked (bottom)
    of each gait against the level, flat ground at level 0."""
    kinds = result["kinds"]
    figure, axes = subplots(
        2, len(kinds), figsize=(2.6 * len(kinds), 5.2), sharey="row", squeeze=False
    )
    rows = result["rows"]
    flat = {r["gait"]: r for r in rows if r["kind"] == "flat"}
    for column, kind in enumerate(kinds):
        for k, gait in enumerate(result["gaits"]):
            mine = [flat[gait]] + [r for r in rows if r["kind"] == kind and r["gait"] == gait]
            levels = [r["difficulty"] for r in mine]
            style = {
                "linestyle": _STYLES[k % len(_STYLES)],
                "marker": _MARKERS[k % len(_MARKERS)],
                "markersize": 7 - (k % 3),
                "label": gait,
            }
            axes[0, column].plot(levels, [r["success_rate"] for r in mine], **style)
            distance = [np.mean([w["x_m"] for w in r["walks"]]) for r in mine]
            axes[1, column].plot(levels, distance, **style)
        axes[0, column].set_title(kind)
        axes[0, column].set_ylim(-0.03, 1.03)
        axes[1, column].axhline(result["success_distance_m"], color="0.5", lw=0.8)
        axes[1, column].set_xlabel("difficulty")
        for ax in axes[:, column]:
            ax.grid(alpha=0.3)
    axes[0, 0].set_ylabel("success rate")
    axes[1, 0].set_ylabel("mean distance (m)")
    handles, labels = axes[0, 0].get_legend_handles_labels()
    figure.tight_layout(rect=(0, 0, 1, 0.93))
    figure.legend(
        handles, labels, loc="upper center", ncol=3, fontsize=8, bbox_to_anchor=(0.5, 0.0)
    )
    figure.suptitle(
        f"Success over {result['seeds']} draws a level: {result['success_distance_m']:g} m "
        f"along +x in {result['transitions']} transitions without a fall",
        fontsize=10,
    )
    return save_figure(figure, path)


def write_terrain_study(result: TerrainTable, out: str | Path) -> tuple[str, list[Path]]:
    """Write a terrain table into ``out`` as ``terrain.json``, the markdown table
    ``terrain.md`` and the figure ``terrain.png``; the table's text and the paths."""
    from hexagait.analysis.terrain import save_terrain_table
    from hexagait.atomic import atomic_write_text
    from hexagait.viz.text import describe_terrain_table

    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    table = "\n".join(describe_terrain_table(result)) + "\n"
    written = [save_terrain_table(result, folder / "terrain.json")]
    written.append(atomic_write_text(folder / "terrain.md", table))
    written.append(plot_terrain_table(result, folder / "terrain.png"))
    return table, written
