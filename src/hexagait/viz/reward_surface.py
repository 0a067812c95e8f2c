"""Figure of the reward surface (the paper's Fig. 4)."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np

from hexagait.atomic import atomic_write_text
from hexagait.reward.rule_reward import RuleEvaluator
from hexagait.reward.surface import INPUT_UNITS, RewardSurface, reward_surface, surface_csv
from hexagait.viz.style import new_figure, save_figure


def plot_reward_surface(surface: RewardSurface, path: str | Path, title: str = "") -> Path:
    """A 3-D surface beside a contour map of the same grid."""
    figure = new_figure(figsize=(11, 4.6))
    grid_x, grid_y = np.meshgrid(surface.x, surface.y)
    x_label = f"{surface.x_name} ({INPUT_UNITS.get(surface.x_name, '')})"
    y_label = f"{surface.y_name} ({INPUT_UNITS.get(surface.y_name, '')})"
    axes3d = figure.add_subplot(1, 2, 1, projection="3d")
    axes3d.plot_surface(
        grid_x, grid_y, surface.values, cmap="viridis", linewidth=0, antialiased=True
    )
    axes3d.set_xlabel(x_label)
    axes3d.set_ylabel(y_label)
    axes3d.set_zlabel("reward")
    axes3d.view_init(elev=28, azim=-135)
    axes = figure.add_subplot(1, 2, 2)
    mesh = axes.pcolormesh(grid_x, grid_y, surface.values, cmap="viridis", shading="auto")
    axes.contour(grid_x, grid_y, surface.values, levels=10, colors="white", linewidths=0.6)
    axes.set_xlabel(x_label)
    axes.set_ylabel(y_label)
    figure.colorbar(mesh, ax=axes, label="reward")
    held = ", ".join(f"{k} = {v:g}" for k, v in surface.fixed.items())
    figure.suptitle(title or f"Reward over {surface.x_name} and {surface.y_name} ({held})")
    return save_figure(figure, path)


FIGURE_SUFFIXES = (".png", ".svg", ".pdf")


def write_reward_surface(
    rules: RuleEvaluator,
    out: str | Path,
    x_name: str = "forward",
    y_name: str = "tilt",
    fixed: Mapping[str, float] | None = None,
    points: int = 61,
    csv_path: str | Path | None = None,
) -> RewardSurface:
    """The reward surface of ``rules`` drawn to ``out`` (and its grid as CSV to ``csv_path``)."""
    out = Path(out)
    if points < 2:
        raise ValueError(f"points must be at least 2, got {points}")
    if out.suffix.lower() not in FIGURE_SUFFIXES:
        raise ValueError(f"out must end in {', '.join(FIGURE_SUFFIXES)}, got {out.name}")
    surface = reward_surface(rules, x_name, y_name, fixed, points)
    out.parent.mkdir(parents=True, exist_ok=True)
    plot_reward_surface(surface, out)
    if csv_path is not None:
        atomic_write_text(csv_path, surface_csv(surface))
    return surface
