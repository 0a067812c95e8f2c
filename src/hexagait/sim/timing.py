"""When a move reaches each of its waypoints: the substeps a leg move is spread over."""

from __future__ import annotations

import numpy as np


def interpolation_matrix(
    n_waypoints: int, n_substeps: int, reached: np.ndarray | None = None
) -> np.ndarray:
    """Weights (K, W) that spread W waypoints over K substeps, ending on the last: evenly,
    or waypoint ``w`` at the share ``reached[w]`` of the move's time (0 first, 1 last)."""
    if reached is None:
        position = np.arange(1, n_substeps + 1) / n_substeps * (n_waypoints - 1)
    else:
        shares = np.arange(1, n_substeps + 1) / n_substeps
        position = np.interp(shares, reached, np.arange(n_waypoints, dtype=float))
    lower = np.minimum(np.floor(position).astype(int), n_waypoints - 2)
    upper_weight = position - lower
    weights = np.zeros((n_substeps, n_waypoints))
    weights[np.arange(n_substeps), lower] = 1.0 - upper_weight
    weights[np.arange(n_substeps), lower + 1] = upper_weight
    return weights


def servo_timing(waypoints_rad: np.ndarray) -> np.ndarray:
    """Share of a move's time at which each waypoint is reached, (..., W), so that the
    largest joint of every segment runs at one speed (evenly where nothing moves).

    ``waypoints_rad`` has shape (..., W, J).
    """
    segment = np.abs(np.diff(waypoints_rad, axis=-2)).max(axis=-1)  # (..., W-1)
    elapsed = np.concatenate([np.zeros((*segment.shape[:-1], 1)), np.cumsum(segment, -1)], -1)
    total = elapsed[..., -1:]
    even = np.broadcast_to(np.linspace(0.0, 1.0, waypoints_rad.shape[-2]), elapsed.shape)
    return np.where(total > 0, elapsed / np.where(total > 0, total, 1.0), even)
