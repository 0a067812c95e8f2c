"""Figure of the reward surface (the paper's Fig. 4)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from hexagait.reward.surface import INPUT_UNITS, RewardSurface
from hexagait.viz.style import plt, save_figure


def plot_reward_surface(surface: RewardSurface, path: str | Path, title: str = "") -> Path:
    """A 3-D surface beside a contour map of the same grid."""
    figure = plt.figure(figsize=(11, 4.6))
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
