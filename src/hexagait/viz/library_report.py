"""``LIBRARY/report.html``: the gait library on one self-contained page.

The table of every command's gait (how it was learned, its speed and drift
open loop and held on its heading, at the paper's pace and played back at
servo speed), the library's tracks, each gait's diagram, and the square and
the figure eight walked with the library at servo speed (written under
``LIBRARY/follow/``).
"""

from __future__ import annotations

import base64
import html
from pathlib import Path

from hexagait.atomic import atomic_write_text
from hexagait.facts import HELD_TRANSITIONS
from hexagait.learning.rundir import REPORT_FILE, RunDir
from hexagait.sim.playback import Playback
from hexagait.steering.follow import PATH_PRESETS, PathWalk
from hexagait.steering.library import (
    HeldWalk,
    LibraryRow,
    PlayedWalk,
    library_gaits,
    library_tracks,
    load_library,
)
from hexagait.viz.page import embedded_png, figure_html, gait_diagram_html, html_page
from hexagait.viz.steering import plot_library, walk_path
from hexagait.viz.text import describe_path_walk, share_text

COLUMNS = (
    "command",
    "learned from",
    "converged at",
    "gait",
    "m/s",
    "of forward",
    "yaw (deg)",
    "held: m/s, yaw, cross-track",
    "played back: s a transition, m/s, deg/s, stride efficiency, tilt",
    "held, played back",
)


def _held_cell(held: HeldWalk | None) -> str:
    if not held:
        return "-"
    return (
        f"{held['speed_m_s']:.4f}, {held['heading_drift_deg']:+.2f} deg, "
        f"{held['cross_track_share'] * 100:.2f}%"
    )


def _played_cell(played: PlayedWalk | None) -> str:
    if not played:
        return "-"
    return (
        f"{played['transition_s']:.3f}, {played['speed_m_s']:.4f}, "
        f"{played['yaw_rate_deg_s']:+.1f}, {share_text(played['stride_efficiency'])}, "
        f"{played['max_tilt_deg']:.1f} deg"
    )


def _cells(row: LibraryRow, forward_m_s: float) -> tuple[str, ...]:
    reuse = f"{row['symmetry']} of {row['reused_from']}" if row["reused_from"] else "scratch"
    turn = f" ({row['yaw_rate_deg_s']:+.2f} deg/s)" if row["yaw_rate_deg_s"] else ""
    return (
        row["command"],
        reuse,
        str(row["converged_at"] or "-"),
        str(row["gait_class"]),
        f"{row['speed_m_s']:.4f}",
        f"{row['speed_m_s'] / forward_m_s:.3f}",
        f"{row['heading_drift_deg']:+.2f}{turn}",
        _held_cell(row.get("held")),
        _played_cell(row.get("playback")),
        _held_cell(row.get("held_playback")),
    )


def _diagram(library: Path, row: LibraryRow) -> str:
    return gait_diagram_html(
        RunDir(library / row["command"]).load_evaluation(),
        f"{row['command']}: {row['cycle'] or 'no cycle'}",
        f"{row['command']}: gait diagram from s0 at the paper's pace",
        transitions=24,
    )


def _path_html(name: str, walk: PathWalk, figure: Path) -> str:
    data = base64.b64encode(figure.read_bytes()).decode()
    lines = "<br>".join(html.escape(line) for line in describe_path_walk(walk).splitlines())
    return f"<h3>{html.escape(name)}</h3><p>{lines}</p>" + figure_html(
        data, f"{name}: planned and walked at servo speed"
    )


def write_library_report(library_dir: str | Path, playback: Playback | None = None) -> Path:
    """Write ``LIBRARY/report.html`` (walking the preset paths with the library at servo
    speed into ``LIBRARY/follow/<path>``); return its path."""
    library = Path(library_dir)
    playback = playback or Playback()
    rows = load_library(library)
    forward = next((r for r in rows if r["command"] == "forward"), rows[0])
    header = "".join(f"<th>{html.escape(c)}</th>" for c in COLUMNS)
    body = "".join(
        "<tr>"
        + "".join(f"<td>{html.escape(c)}</td>" for c in _cells(row, forward["speed_m_s"]))
        + "</tr>"
        for row in rows
    )
    tracks = figure_html(
        embedded_png(lambda path: plot_library(library_tracks(library, rows), path)),
        "Each gait's body-centre track from s0, open loop at the paper's pace",
    )
    gaits = library_gaits(library)
    paths = ""
    for name in PATH_PRESETS:
        walk, written = walk_path(name, library / "follow" / name, gaits, playback=playback)
        paths += _path_html(name, walk, written[1])
    diagrams = "".join(_diagram(library, row) for row in rows)
    page = f"""<h1>hexagait gait library <code>{html.escape(library.name)}</code></h1>
<p>One learned gait per walking command, {len(rows)} in all; a mirror image or a
reversal starts from the Q table of the gait it is a symmetry of. Each walked
{HELD_TRANSITIONS} transitions: open loop from s0 at the paper's pace (0.4 s a
transition), held on its heading by the path follower, and its cycle played back at
servo speed from standing (largest joint at {playback.servo_margin:g} of the AX-12A's
no-load speed, feet swung on arcs, no settle). Speeds in m/s along the command; a
turn's progress is its arc at the farthest foot.</p>
<table><tr>{header}</tr>{body}</table>
{tracks}
<h2>Paths walked with the library at servo speed</h2>{paths}
<h2>Gait diagrams</h2>{diagrams}"""
    page = html_page(f"hexagait gait library {library.name}", page, width_px=1300)
    return atomic_write_text(library / REPORT_FILE, page)
