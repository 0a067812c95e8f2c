"""Figures of steering: a path planned and walked, and the gait library's walks."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib
import numpy as np

from hexagait.env import HexapodGaitEnv
from hexagait.robot.command import WalkCommand
from hexagait.sim.playback import Playback
from hexagait.steering.follow import (
    STANDING,
    PathWalk,
    Policy,
    follow_path,
    load_path,
    playback_env,
    save_path_walk,
)
from hexagait.viz.style import save_figure, subplots
from hexagait.viz.video import Recorder


def _label(command: WalkCommand) -> str:
    turn = f", turn {command.yaw:+.2f}" if command.yaw else ""
    return f"walking {command.heading_deg:+.0f} deg{turn} (body frame)"


def walk_path(
    path: str,
    out: Path,
    gaits: dict[str, Policy] | None = None,
    max_transitions: int = 600,
    playback: Playback | None = None,
    video: bool = False,
) -> tuple[PathWalk, list[Path]]:
    """Follow a preset or a CSV path (``hexagait follow``) at the paper's pace from s0, or
    played back at servo speed (``playback``) from standing; write ``out/path.json``,
    ``out/path.png`` and with ``video`` ``out/path.mp4``. Returns the walk and the files."""
    if max_transitions < 1:
        raise ValueError(f"max_transitions must be at least 1, got {max_transitions}")
    waypoints = load_path(path)
    if playback is None:
        env, start, pace = HexapodGaitEnv(), 0, "paper's pace"
    else:
        env, start, pace = playback_env(playback), STANDING, "servo speed"
    recorder = Recorder(env.simulator) if video else None
    try:
        walk = follow_path(
            env,
            waypoints,
            gaits=gaits,
            max_transitions=max_transitions,
            start_state=start,
            on_step=None if recorder is None else lambda _, c: recorder.capture(_label(c)),
        )
    finally:
        env.close()
    out.mkdir(parents=True, exist_ok=True)
    written = [save_path_walk(walk, out / "path.json")]
    title = f"{path}, {pace} ({walk.transition_s:.3f} s a transition)"
    written.append(plot_path(waypoints, [("walked", walk.x, walk.y)], out / "path.png", title))
    if recorder is not None:
        recorder.save(out / "path.mp4")
        written.append(out / "path.mp4")
    return walk, written


def plot_path(
    path_m: np.ndarray,
    walks: Sequence[tuple[str, np.ndarray, np.ndarray]],
    out: str | Path,
    title: str = "",
) -> Path:
    """The planned path and each walk's body-centre track (label, x, y), to scale."""
    figure, ax = subplots(figsize=(5.5, 5.0))
    ax.plot(path_m[:, 0], path_m[:, 1], color="0.6", lw=6, alpha=0.5, label="planned")
    ax.plot(path_m[[0, -1], 0], path_m[[0, -1], 1], "k+", ms=10)
    for label, x, y in walks:
        ax.plot(x, y, lw=1.2, label=label)
        ax.plot(x[-1], y[-1], "o", ms=4)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.grid(alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    if title:
        ax.set_title(title, fontsize=10)
    return save_figure(figure, out)


def plot_library(tracks: Sequence[tuple[str, np.ndarray, np.ndarray]], out: str | Path) -> Path:
    """Every library gait's body-centre track from the origin, to scale."""
    figure, ax = subplots(figsize=(6.0, 6.0))
    colours = matplotlib.colormaps[
        "tab20"
    ]  # twelve gaits: more colours than the default cycle's ten
    for i, (label, x, y) in enumerate(tracks):
        ax.plot(x, y, lw=1.2, label=label, color=colours(2 * i % 20 + i // 10))
        ax.annotate(label, (x[-1], y[-1]), fontsize=7)
    ax.plot([0], [0], "k+", ms=10)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title("gait library: 120 transitions from s0, open loop", fontsize=10)
    ax.grid(alpha=0.3)
    return save_figure(figure, out)
