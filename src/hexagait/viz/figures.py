"""The figures of a run: Q values and explored pairs (the paper's Fig. 7), the evaluated
trajectory (Fig. 8), the gait diagram, the learning curve and the gait cycle's footprints."""

from __future__ import annotations

from pathlib import Path

import matplotlib
import numpy as np
from matplotlib.axes import Axes
from matplotlib.colors import LogNorm, Normalize
from matplotlib.figure import Figure
from matplotlib.patches import Polygon, Rectangle

from hexagait.facts import SLIP_THRESHOLD_M
from hexagait.robot.footholds import foot_targets_m
from hexagait.robot.geometry import DEFAULT_GEOMETRY, HexapodGeometry
from hexagait.robot.legs import LEGS, LegState
from hexagait.states import N_STATES, parse_state, state_legs_table, state_string, support_polygon
from hexagait.viz.style import new_figure, save_figure, subplots

UNEXPLORED_RGBA = (0.86, 0.86, 0.86, 1.0)
"""Allowed pairs never tried: light grey."""
MASKED_RGBA = (1.0, 1.0, 1.0, 1.0)
"""Pairs the state-action space leaves out: white."""
_PIXELS_PER_INCH = 150  # save_figure's dpi
_PANEL_IN = 1.5 * N_STATES / _PIXELS_PER_INCH  # at least one pixel a pair, with room


Q_COLORMAP = "viridis"
"""No grey or white in it: an explored pair never looks like an unexplored or masked one."""


def q_value_norm(q: np.ndarray, visits: np.ndarray) -> Normalize:
    """A colour scale from the explored values only: their 1st to 99th percentile."""
    explored = q[visits > 0]
    if not len(explored):
        return Normalize(-1.0, 1.0)
    low, high = np.percentile(explored, [1, 99])
    return Normalize(low, max(high, low + 1e-6))


def q_table_rgba(q: np.ndarray, visits: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """The Q panel's pixels (729, 729, 4): explored pairs by value, the rest kept apart.

    Explored pairs take the colour of their value; allowed pairs
    never tried are grey (their Q is only the initial value); pairs outside
    the space are white.
    """
    rgba = matplotlib.colormaps[Q_COLORMAP](q_value_norm(q, visits)(np.where(visits > 0, q, 0.0)))
    rgba[mask & (visits == 0)] = UNEXPLORED_RGBA
    rgba[~mask] = MASKED_RGBA
    return rgba


def plot_q_table(
    q: np.ndarray,
    visits: np.ndarray,
    mask: np.ndarray,
    path: str | Path,
    cycle_pairs: list[tuple[int, int]] | None = None,
) -> Path:
    """Q(s, a) and visits N(s, a) at one pixel a pair or more, and the greedy value by state.

    ``cycle_pairs`` (the learned cycle's state and action pairs) are circled
    on both tables and marked on the value curve.
    """
    figure = new_figure(figsize=(2 * _PANEL_IN + 2.5, _PANEL_IN + 3.2))
    grid = figure.add_gridspec(2, 2, height_ratios=[_PANEL_IN, 2.2], hspace=0.25, wspace=0.28)
    left, right = figure.add_subplot(grid[0, 0]), figure.add_subplot(grid[0, 1])
    _draw_q_values(figure, left, q, visits, mask)
    _draw_visits(figure, right, visits, mask)
    pairs = np.array(cycle_pairs or [], dtype=int).reshape(-1, 2)
    for axes in (left, right):
        _label_pair_table(axes, pairs)
    _draw_greedy_values(figure.add_subplot(grid[1, :]), q, visits, mask, pairs)
    return save_figure(figure, path)


def _draw_q_values(
    figure: Figure, axes: Axes, q: np.ndarray, visits: np.ndarray, mask: np.ndarray
) -> None:
    """The Q panel: explored values coloured, with their scale and a legend for the rest.

    The legend names the grey and white pixels, which the colour bar cannot.
    """
    axes.imshow(q_table_rgba(q, visits, mask), interpolation="nearest")
    colours = matplotlib.cm.ScalarMappable(q_value_norm(q, visits), Q_COLORMAP)
    figure.colorbar(colours, ax=axes, label="Q(s, a) of explored pairs", fraction=0.04)
    axes.legend(
        handles=[
            Rectangle((0, 0), 1, 1, color=UNEXPLORED_RGBA, label="allowed, never tried"),
            Rectangle(
                (0, 0), 1, 1, facecolor=MASKED_RGBA, edgecolor="0.5", label="not in the space"
            ),
        ],
        loc="lower left",
        fontsize=8,
        framealpha=0.9,
    )
    axes.set_title("Q values (the paper's Fig. 7)")


def _draw_visits(figure: Figure, axes: Axes, visits: np.ndarray, mask: np.ndarray) -> None:
    """The visits panel: N(s, a) on a log scale (pairs never tried left blank), and how
    many of the allowed pairs were explored."""
    counts = np.where(visits > 0, visits, np.nan)
    norm = LogNorm(vmin=1, vmax=max(2, int(visits.max())))
    image = axes.imshow(counts, cmap="plasma", norm=norm, interpolation="nearest")
    figure.colorbar(image, ax=axes, label="visits N(s, a) (log scale)", fraction=0.04)
    explored = int((visits > 0).sum())
    axes.set_title(
        f"explored pairs: {explored:,} of {int(mask.sum()):,} allowed "
        f"({N_STATES * N_STATES:,} in all)"
    )


def _label_pair_table(axes: Axes, pairs: np.ndarray) -> None:
    """A state-action table's axis labels, and the learned cycle's ``pairs`` (K, 2)
    circled on it."""
    axes.set_xlabel("action: target state index (Eq. 1)")
    axes.set_ylabel("state index (Eq. 1)")
    if len(pairs):
        axes.scatter(
            pairs[:, 1],
            pairs[:, 0],
            s=90,
            facecolors="none",
            edgecolors="black",
            linewidths=1.4,
            label="learned cycle",
        )


def _draw_greedy_values(
    axes: Axes, q: np.ndarray, visits: np.ndarray, mask: np.ndarray, pairs: np.ndarray
) -> None:
    """The greedy value max_a Q(s, a) of each visited state, the cycle's states marked
    and named.

    Only allowed actions count, and states never visited are left out: their
    value is only the initial one.
    """
    values = np.where(visits.any(axis=1), np.where(mask, q, -np.inf).max(axis=1), np.nan)
    axes.plot(
        np.arange(N_STATES),
        values,
        ".",
        markersize=2.5,
        color="tab:blue",
        label="max_a Q(s, a), states visited",
    )
    if len(pairs):
        axes.plot(
            pairs[:, 0],
            values[pairs[:, 0]],
            "o",
            markersize=8,
            markerfacecolor="none",
            markeredgecolor="black",
            label="learned cycle's states",
        )
        for state in pairs[:, 0]:
            axes.annotate(
                state_string(int(state)),
                (state, values[state]),
                textcoords="offset points",
                xytext=(4, 6),
                fontsize=8,
            )
    axes.set_xlim(-5, N_STATES + 5)
    axes.set_xlabel("state index (Eq. 1)")
    axes.set_ylabel("greedy value")
    axes.grid(alpha=0.3)
    axes.legend(loc="lower right", fontsize=8)


def cycle_pairs(evaluation: dict) -> list[tuple[int, int]]:
    """The learned cycle's (state, commanded action) pairs, read from the evaluated walk."""
    learned = evaluation["learned"]
    walk = learned["trajectory"]
    states = ["LLLLLL", *walk["sensed"][:-1]]  # the state each command was given in
    commanded = dict(zip(states, walk["commanded"], strict=True))
    return [(parse_state(s), parse_state(commanded[s])) for s in learned["cycle"] if s in commanded]


def tripod_label(evaluation: dict) -> str:
    """How figures name the reference: with broken legs it is the healthy robot's tripod."""
    return "scripted tripod, healthy robot" if evaluation.get("faults") else "scripted tripod"


def plot_trajectory(evaluation: dict, path: str | Path, every: int = 8) -> Path:
    """x-y path of the learned policy and of the scripted tripod, with heading marks."""
    figure, axes = subplots(figsize=(9, 4.2))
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
    sensed: list[str],
    transition_s: float,
    path: str | Path,
    title: str = "Gait diagram",
    slip_m: list[list[float]] | None = None,
) -> Path:
    """Stance bars per leg over time (legs top to bottom in the standard order).

    With ``slip_m`` (per transition and leg), a transition in which a foot
    slips more than ``SLIP_THRESHOLD_M`` along the ground is marked red and
    hatched on that leg's row.
    """
    legs = np.array(
        [[ch != "L" for ch in s] for s in sensed]
    )  # (T, 6) stance at each transition end
    figure, axes = subplots(figsize=(10, 3.2))
    for row in range(len(LEGS)):
        band = (len(LEGS) - 1 - row - 0.35, 0.7)
        axes.broken_barh(_stance_spans(legs[:, row], transition_s), band, color="tab:green")
        if slip_m is not None:
            axes.broken_barh(
                _slip_spans(slip_m[: len(sensed)], row, transition_s),
                band,
                facecolor="tab:red",
                edgecolor="darkred",
                hatch="///",
                alpha=0.8,
            )
    if slip_m is not None:
        _gait_legend(axes)
    axes.set_yticks(range(len(LEGS)), list(reversed(LEGS)))
    axes.set_xlabel("time (s)")
    axes.set_ylabel("leg")
    axes.set_xlim(0, len(sensed) * transition_s)
    axes.set_title(f"{title} (bars: stance)", loc="left" if slip_m is not None else "center")
    axes.grid(axis="x", alpha=0.3)
    return save_figure(figure, path)


def sensed_feet(trajectory: dict) -> list[str]:
    """The states a walk's feet sensed, from its evaluation record: ``"feet"``, or in an
    evaluation written before walks kept them, ``"sensed"``."""
    return trajectory.get("feet", trajectory["sensed"])


def _stance_spans(stance: np.ndarray, transition_s: float) -> list[tuple[float, float]]:
    """The (start, duration) of each transition one leg spends in stance, from its
    ``stance`` (T,) at each transition's end.

    A leg is in stance during a transition when it is on the ground at both
    of its ends.
    """
    previous = np.concatenate([[False], stance[:-1]])
    return [
        (t * transition_s, transition_s) for t in range(len(stance)) if stance[t] and previous[t]
    ]


def _slip_spans(
    slip_m: list[list[float]], row: int, transition_s: float
) -> list[tuple[float, float]]:
    """The (start, duration) of each transition in which leg ``row``'s foot slides more
    than ``SLIP_THRESHOLD_M``."""
    return [
        (t * transition_s, transition_s)
        for t, step in enumerate(slip_m)
        if step[row] > SLIP_THRESHOLD_M
    ]


def _gait_legend(axes: Axes) -> None:
    """What the green and the red bars mean, above the plot beside the title: inside it
    would hide the last bars."""
    axes.legend(
        handles=[
            Rectangle((0, 0), 1, 1, color="tab:green", label="stance"),
            Rectangle(
                (0, 0),
                1,
                1,
                facecolor="tab:red",
                hatch="///",
                label=f"foot slides > {SLIP_THRESHOLD_M * 1e3:.0f} mm",
            ),
        ],
        loc="lower right",
        bbox_to_anchor=(1.0, 1.0),
        ncol=2,
        fontsize=8,
        frameon=False,
    )


def plot_foot_slip(evaluation: dict, path: str | Path) -> Path:
    """Per leg, how far its foot slides while loaded per cycle: learned gait and tripod."""
    figure, axes = subplots(figsize=(8, 3.6))
    positions = np.arange(len(LEGS))
    walks = (
        ("learned", "learned gait", "tab:blue"),
        ("tripod", tripod_label(evaluation), "tab:orange"),
    )
    for offset, (key, label, color) in zip((-0.2, 0.2), walks, strict=True):
        slip = evaluation[key].get("foot_slip")
        if slip:
            per_cycle_mm = np.array(slip["per_cycle_m"]) * 1e3
            axes.bar(positions + offset, per_cycle_mm, width=0.4, color=color, label=label)
    axes.set_xticks(positions, LEGS)
    axes.set_ylabel("slide while loaded (mm a cycle)")
    axes.set_title(
        f"Foot slip (a transition drags a foot past {SLIP_THRESHOLD_M * 1e3:.0f} mm;\n"
        "planted feet roll a few mm)"
    )
    axes.grid(axis="y", alpha=0.3)
    if axes.get_legend_handles_labels()[0]:
        axes.set_ylim(top=axes.get_ylim()[1] * 1.25)  # room for the legend over the bars
        axes.legend(fontsize=8, ncol=2, loc="upper right")
    else:  # an evaluation.json written before foot slip was measured
        axes.text(
            0.5,
            0.5,
            "no foot slip in evaluation.json: run hexagait evaluate again",
            ha="center",
            transform=axes.transAxes,
        )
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
    figure, axes = subplots(3, 1, figsize=(9, 7.5), sharex=True)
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
    figure, axes = subplots(1, count, figsize=(2.6 * count, 3.2), squeeze=False)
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
