"""The figures of a run: Q values and explored pairs (the paper's Fig. 7), the evaluated
trajectory (Fig. 8), the gait diagram, the learning curve and the gait cycle's footprints."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.colors import LogNorm
from matplotlib.patches import Polygon, Rectangle

from hexagait.robot.footholds import foot_targets_m
from hexagait.robot.geometry import DEFAULT_GEOMETRY, HexapodGeometry
from hexagait.robot.legs import LEGS, LegState
from hexagait.states import N_STATES, parse_state, state_legs_table, state_string, support_polygon
from hexagait.viz.style import plt, save_figure


def plot_q_table(q: np.ndarray, visits: np.ndarray, path: str | Path) -> Path:
    """Q(s, a) beside the visit counts N(s, a), 729 x 729 each; disallowed pairs blank."""
    figure, (left, right) = plt.subplots(1, 2, figsize=(13, 5.6))
    shown = np.where(np.isfinite(q), q, np.nan)
    limit = np.nanmax(np.abs(shown)) or 1.0
    image = left.imshow(shown, cmap="coolwarm", vmin=-limit, vmax=limit, interpolation="nearest")
    figure.colorbar(image, ax=left, label="Q(s, a)")
    left.set_title("Q values")
    counts = np.where(visits > 0, visits, np.nan)
    norm = LogNorm(vmin=1, vmax=max(2, int(visits.max())))
    image = right.imshow(counts, cmap="viridis", norm=norm, interpolation="nearest")
    figure.colorbar(image, ax=right, label="visits N(s, a) (log scale)")
    explored = int((visits > 0).sum())
    right.set_title(f"explored pairs: {explored:,} of {N_STATES * N_STATES:,}")
    for axes in (left, right):
        axes.set_xlabel("action: target state index (Eq. 1)")
        axes.set_ylabel("state index (Eq. 1)")
    return save_figure(figure, path)


def tripod_label(evaluation: dict) -> str:
    """How figures name the reference: with broken legs it is the healthy robot's tripod."""
    return "scripted tripod, healthy robot" if evaluation.get("faults") else "scripted tripod"


def plot_trajectory(evaluation: dict, path: str | Path, every: int = 8) -> Path:
    """x-y path of the learned policy and of the scripted tripod, with heading marks."""
    figure, axes = plt.subplots(figsize=(9, 4.2))
    faults = evaluation.get("faults") or []
    walks = (  # the tripod dashed over a wider learned line: both show where they coincide
        (
            "learned",
            "learned greedy policy" + (f" ({', '.join(faults)})" if faults else ""),
            "tab:blue",
            "-",
            3.0,
        ),
        ("tripod", tripod_label(evaluation), "tab:orange", "--", 1.4),
    )
    for key, label, color, style, width in walks:
        track = evaluation[key]["trajectory"]
        x, y, yaw = (np.array(track[k]) for k in ("x", "y", "yaw_deg"))
        axes.plot(x, y, color=color, label=label, linewidth=width, linestyle=style)
        marks = slice(0, None, every)
        axes.quiver(
            x[marks],
            y[marks],
            np.cos(np.radians(yaw[marks])),
            np.sin(np.radians(yaw[marks])),
            color=color,
            scale=40,
            width=0.003,
            alpha=0.8,
        )
    axes.set_xlabel("x (m), the walking direction")
    axes.set_ylabel("y (m)")
    axes.set_aspect("equal", adjustable="datalim")
    axes.grid(alpha=0.3)
    axes.legend(loc="upper left")
    axes.set_title(
        f"Evaluated trajectories from s0, {evaluation['learned']['transitions']} transitions"
    )
    return save_figure(figure, path)


def plot_gait_diagram(
    sensed: list[str], transition_s: float, path: str | Path, title: str = "Gait diagram"
) -> Path:
    """Stance bars per leg over time (legs top to bottom in the standard order)."""
    legs = np.array(
        [[ch != "L" for ch in s] for s in sensed]
    )  # (T, 6) stance at each transition end
    figure, axes = plt.subplots(figsize=(10, 3.2))
    for row in range(len(LEGS)):
        # Stance during a transition: on the ground at both of its ends.
        previous = np.concatenate([[False], legs[:-1, row]])
        spans = [
            (t * transition_s, transition_s)
            for t in range(len(sensed))
            if legs[t, row] and previous[t]
        ]
        axes.broken_barh(spans, (len(LEGS) - 1 - row - 0.35, 0.7), color="tab:green")
    axes.set_yticks(range(len(LEGS)), list(reversed(LEGS)))
    axes.set_xlabel("time (s)")
    axes.set_ylabel("leg")
    axes.set_xlim(0, len(sensed) * transition_s)
    axes.set_title(f"{title} (bars: stance)")
    axes.grid(axis="x", alpha=0.3)
    return save_figure(figure, path)


METRICS_COLUMNS = ("iteration", "mean_reward", "greedy_speed_m_s", "max_abs_dq", "explored_pairs")
"""The metrics.csv columns the learning curve draws."""


def plot_learning_curve(
    metrics: dict[str, np.ndarray],
    path: str | Path,
    tripod_speed_m_s: float | None = None,
    converged_at: int | None = None,
    tripod_name: str = "scripted tripod",
) -> Path:
    """Mean reward, greedy gait speed and max |dQ| against iterations."""
    figure, axes = plt.subplots(3, 1, figsize=(9, 7.5), sharex=True)
    it = metrics["iteration"]
    axes[0].plot(it, metrics["mean_reward"], color="tab:blue")
    axes[0].set_ylabel("mean reward")
    axes[1].plot(it, metrics["greedy_speed_m_s"], color="tab:green", label="greedy gait")
    if tripod_speed_m_s is not None:
        axes[1].axhline(tripod_speed_m_s, color="tab:orange", linestyle="--", label=tripod_name)
    axes[1].set_ylabel("speed (m/s)")
    axes[1].legend(loc="lower right")
    axes[2].semilogy(it, np.maximum(metrics["max_abs_dq"], 1e-12), color="tab:red")
    axes[2].set_ylabel("max |dQ| per window")
    axes[2].set_xlabel("iterations (robot transitions)")
    for a in axes:
        a.grid(alpha=0.3)
        if converged_at is not None:
            a.axvline(converged_at, color="grey", linestyle=":")
    axes[0].set_title(
        "Learning curve" + (f" (converged at {converged_at:,})" if converged_at else "")
    )
    return save_figure(figure, path)


def plot_cycle_footprints(
    cycle: list[str], path: str | Path, geometry: HexapodGeometry = DEFAULT_GEOMETRY
) -> Path:
    """One top view per state of the cycle: body, feet (stance filled) and support polygon."""
    count = max(1, len(cycle))
    figure, axes = plt.subplots(1, count, figsize=(2.6 * count, 3.2), squeeze=False)
    targets = foot_targets_m(geometry)
    for panel, name in zip(axes[0], cycle or ["LLLLLL"], strict=False):
        state = parse_state(name)
        legs = state_legs_table()[state]
        panel.add_patch(
            Rectangle(
                (-geometry.body_length_m / 2, -geometry.body_width_m / 2),
                geometry.body_length_m,
                geometry.body_width_m,
                color="0.85",
            )
        )
        polygon = support_polygon(state, geometry)
        if len(polygon) >= 3:
            panel.add_patch(
                Polygon(polygon, closed=True, fill=False, edgecolor="tab:green", linewidth=1.5)
            )
        for leg, leg_state in enumerate(legs):
            foot = targets[leg, leg_state, :2]
            stance = leg_state != LegState.LIFTED
            panel.plot(
                foot[0],
                foot[1],
                "o",
                markersize=9,
                color="tab:blue",
                markerfacecolor="tab:blue" if stance else "white",
            )
            panel.annotate(
                LEGS[leg], foot, textcoords="offset points", xytext=(0, 7), fontsize=7, ha="center"
            )
        panel.set_title(state_string(state), fontsize=10, family="monospace")
        panel.set_aspect("equal")
        panel.set_xlim(-0.35, 0.35)
        panel.set_ylim(-0.35, 0.35)
        panel.set_xlabel("x (m)")
        panel.tick_params(labelsize=7)
    axes[0][0].set_ylabel("y (m)")
    figure.suptitle("Learned gait cycle: feet (filled: on the ground) and support polygon")
    return save_figure(figure, path)
