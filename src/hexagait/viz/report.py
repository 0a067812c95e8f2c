"""``RUN/report.html``: one self-contained page (figures embedded) that opens with no server."""

from __future__ import annotations

import base64
import html
import json
from pathlib import Path

from hexagait.analysis.evaluate import evaluate_run
from hexagait.atomic import atomic_write_text
from hexagait.hardware.export import SUMMARY_FILE
from hexagait.learning.rundir import FIGURES_MANIFEST, RunDir
from hexagait.outputs import write_folder
from hexagait.reward import load_rules
from hexagait.reward.choice import is_rule_base
from hexagait.reward.surface import default_axes, reward_surface
from hexagait.viz.figures import (
    METRICS_COLUMNS,
    cycle_pairs,
    plot_cycle_footprints,
    plot_foot_slip,
    plot_gait_diagram,
    plot_learning_curve,
    plot_q_table,
    plot_trajectory,
    sensed_feet,
    tripod_label,
)
from hexagait.viz.page import html_page, key_table
from hexagait.viz.reward_surface import plot_reward_surface
from hexagait.viz.text import energy_text, plan_choice

PAPER_CONVERGENCE_ITERATIONS = 150_000
FIGURES = (
    ("reward_surface", "The reward over two inputs: forward progress and tilt, the paper's Fig. 4"),
    ("q_table", "Q values and explored state-action pairs (the paper's Fig. 7)"),
    ("trajectory", "Evaluated trajectories (the paper's Fig. 8)"),
    ("gait_diagram", "Gait diagram of the learned policy (red: a foot sliding on the ground)"),
    ("foot_slip", "Foot slip per leg and cycle, learned gait and scripted tripod"),
    ("learning_curve", "Learning curve"),
    ("cycle_footprints", "The learned gait cycle"),
)


def make_figures(run_dir: str | Path) -> dict[str, Path]:
    """Write every figure of a run as PNG and SVG under ``RUN/figures``; return the PNGs.

    The folder is written as one unit (``hexagait.outputs``): a crash leaves
    the last figures or the new ones, never a mix; a user's files in it are kept.
    """
    run = RunDir(run_dir).require()
    evaluation = run.load_evaluation()
    agent, config = run.load_agent()
    converged = run.converged_at()
    # The rule base this run learned with; a reward that is no rule base has no surface.
    rules = load_rules(config.reward) if is_rule_base(config.reward) else None
    axes = None if rules is None else default_axes(rules)

    def stage(out: Path) -> dict[str, object]:
        for suffix in ("png", "svg"):
            if rules is not None and axes is not None:
                plot_reward_surface(reward_surface(rules, *axes), out / f"reward_surface.{suffix}")
            plot_q_table(
                agent.q,
                agent.visits,
                agent.mask,
                out / f"q_table.{suffix}",
                cycle_pairs(evaluation),
            )
            plot_trajectory(evaluation, out / f"trajectory.{suffix}")
            walk = evaluation["learned"]["trajectory"]
            plot_gait_diagram(
                sensed_feet(walk)[:32],
                evaluation["transition_s"],
                out / f"gait_diagram.{suffix}",
                slip_m=walk.get("foot_slip_m"),
            )
            plot_learning_curve(
                run.read_metrics(METRICS_COLUMNS),
                out / f"learning_curve.{suffix}",
                tripod_speed_m_s=evaluation["tripod"]["speed_m_s"],
                converged_at=converged,
                tripod_name=tripod_label(evaluation),
            )
            plot_cycle_footprints(
                evaluation["learned"]["cycle"], out / f"cycle_footprints.{suffix}"
            )
            plot_foot_slip(evaluation, out / f"foot_slip.{suffix}")
        return {"written_by": "hexagait report", "run": str(run.path)}

    out = write_folder(run.figures_dir, stage, FIGURES_MANIFEST, force=True, own=_is_figure)
    return {name: out / f"{name}.png" for name, _ in FIGURES if (out / f"{name}.png").is_file()}


def _is_figure(entry: Path) -> bool:
    """A file an earlier release's report drew into ``figures/`` (before its manifest)."""
    return entry.suffix in (".png", ".svg")


def _fault_sentence(faults: list[str]) -> str:
    if not faults:
        return ""
    return (
        f" The robot learned and walked with broken legs ({', '.join(faults)}); "
        "the tripod walked on the healthy robot."
    )


def _slip_text(slip: dict | None) -> str:
    if not slip:
        return "-"
    legs = ", ".join(f"{m * 1e3:.0f}" for m in slip["per_cycle_m"])
    dragged = ", ".join(slip["dragged_legs"]) or "none"
    return (
        f"{legs} mm; {slip['dragging_transitions_per_cycle']:.1f} transitions a cycle drag a foot "
        f"(> {slip['threshold_m'] * 1e3:.0f} mm; legs: {dragged})"
    )


def _video_html(run: RunDir, embed: bool, playback: bool = False) -> str:
    """The run's video (or its playback's), linked beside the report or (``embed``) inside
    it; a line saying how to make it if there is none."""
    path = run.playback_video_path if playback else run.video_path
    if not path.is_file():
        how = "hexagait render RUN --playback" if playback else "hexagait render RUN"
        return f"<p>No video yet: <code>{how}</code> writes {path.name} here.</p>"
    if embed:
        data = base64.b64encode(path.read_bytes()).decode()
        source = f"data:video/mp4;base64,{data}"
    else:
        source = html.escape(path.name)
    return (
        f"<video controls autoplay muted loop playsinline width='640' src='{source}'>"
        f"<a href='{html.escape(path.name)}'>{html.escape(path.name)}</a></video>"
    )


def _playback_html(run: RunDir, evaluation: dict, embed: bool) -> str:
    """The learned cycle and the tripod played back at servo speed, and its video."""
    played = evaluation.get("playback")
    if not played:
        return "<p>The learned policy settles into no cycle, so there is nothing to play back.</p>"
    learned, tripod = played["learned"], played["tripod"]
    paper = evaluation["learned"]["speed_m_s"]
    efficiency = learned.get("stride_efficiency")
    rows = [
        (
            "timing",
            f"{played['transition_s']:.3f} s a transition (the paper: "
            f"{evaluation['transition_s']:.3f} s), no settle",
        ),
        (
            "servo speed",
            f"largest joint at {played['servo_margin']:g} of the AX-12A's no-load speed "
            f"({played['joint_speed_deg_s']:.0f} deg/s)",
        ),
        ("swing", f"arc, {played['lift_m'] * 100:.1f} cm above the ground"),
        (
            "learned cycle's speed",
            f"{learned['speed_m_s']:.4f} m/s"
            + (f" ({learned['speed_m_s'] / paper:.2f} x the paper's pace)" if paper > 0 else ""),
        ),
        ("turning rate", f"{learned['yaw_rate_deg_s']:+.2f} deg/s"),
        ("stride efficiency", "-" if efficiency is None else f"{efficiency:.3f}"),
        ("max tilt", f"{learned['max_tilt_deg']:.2f} deg"),
        ("falls", learned["falls"]),
        ("scripted tripod played back", f"{tripod['speed_m_s']:.4f} m/s"),
    ]
    return key_table(rows) + _video_html(run, embed, playback=True)


def _export_html(run: RunDir) -> str:
    """The run's export for a real robot (``hexagait export``): round trip and servo loads."""
    path = run.export_dir / SUMMARY_FILE
    if not path.is_file():
        return (
            "<p>Not exported yet: <code>hexagait export RUN</code> writes the gait as servo "
            "trajectories (CSV, ROS 2 YAML, ArbotiX poses) into RUN/export/.</p>"
        )
    summary = json.loads(path.read_text(encoding="utf-8"))
    trip, servo = summary["round_trip"], summary["servo"]
    fastest = max(summary["joints"], key=lambda row: row["max_speed_deg_s"])
    heaviest = max(summary["torques"], key=lambda row: row["rms_torque_nm"])
    rows = [
        ("files", ", ".join(summary["files"])),
        (
            "frames",
            f"{summary['frames']} at {summary['rate_hz']:g} Hz ({summary['duration_s']:.1f} s)",
        ),
        (
            "replayed from the ticks",
            f"{trip['distance_ratio']:.3f} of the simulator's distance, heading "
            f"{trip['heading_difference_deg']:+.2f} deg from its",
        ),
        (
            "fastest joint",
            f"{fastest['joint']} (servo {fastest['servo_id']}), {fastest['max_speed_deg_s']:.0f} "
            f"deg/s; limit {servo['speed_limit_deg_s']:.0f}",
        ),
        (
            "largest RMS torque",
            f"{heaviest['rms_torque_nm']:.2f} N·m, {heaviest['joint']} "
            f"(servo {heaviest['servo_id']}); stall {servo['stall_torque_nm']:g} N·m",
        ),
        (
            "over the continuous-load advice",
            f"{len(summary['over_continuous_torque'])} joints "
            f"(RMS above {servo['continuous_torque_nm']:g} N·m, a fifth of stall)",
        ),
    ]
    return key_table(rows)


def write_report(run_dir: str | Path, embed_video: bool = False) -> Path:
    """Figures, then the report page (the run evaluated first if it is not); returns its path.

    The video (``RUN/walk.mp4``) plays in the page, linked beside it, or with
    ``embed_video`` inside it, so that the report stays one file.
    """
    run = RunDir(run_dir).require()
    if not run.has_evaluation():
        evaluate_run(run.path)
    with run.lock():
        return _write_page(run, make_figures(run.path), embed_video)


def _plan_text(plan: dict | None) -> str:
    """What the planner kept (``plan.json``), or that the run was not planned."""
    if plan is None:
        return "none"
    kept = next((c for c in plan["candidates"] if c["name"] == plan["chosen"]), {})
    expected = kept.get("expected_speed_m_s")  # a domain-randomised run's ranking
    return (
        f"{plan_choice(plan)} ({plan['planning_transitions']:,} transitions simulated "
        f"after {plan['learned_iterations']:,} learned)"
        + ("" if expected is None else f"; {expected:.4f} m/s expected under drawn physics")
    )


def _write_page(run: RunDir, pngs: dict[str, Path], embed_video: bool) -> Path:
    """The report page of ``run``, its figures ``pngs`` embedded, written atomically."""
    evaluation = run.load_evaluation()
    video = _video_html(run, embed_video)
    playback = _playback_html(run, evaluation, embed_video)
    export = _export_html(run)
    converged = run.converged_at()
    learned = evaluation["learned"]
    faults = evaluation.get("faults") or []
    key_numbers = _key_numbers(run, evaluation, converged)
    paper = _convergence_text(converged, evaluation["iterations"])
    config_text = run.config_path.read_text(encoding="utf-8")
    figures_html = _figures_html(pngs)
    cycle = " &rarr; ".join(html.escape(s) for s in learned["cycle"]) or "no cycle"
    body = f"""<h1>hexagait run <code>{html.escape(run.path.name)}</code></h1>
<p>A six-legged robot learned to walk by tabular Q-learning with a fuzzy reward
(the SiWaReL model), in MuJoCo. The learned greedy policy and the scripted tripod
each walked {learned["transitions"]} transitions from s0 (all legs lifted, the body
on the floor).{html.escape(_fault_sentence(faults))}</p>
<h2>Key numbers</h2>{key_table(key_numbers)}
<h2>The learned gait cycle</h2><p class="cycle">{cycle}</p>
<p>Convergence: {html.escape(paper)}.</p>
<h2>The learned gait, walking</h2>{video}
<h2>Played back at servo speed</h2>
<p>The learned cycle run open loop as one servo trajectory, from standing: feet swung on
arcs, each transition as fast as its slowest leg move allows, no pause to settle.</p>{playback}
<h2>On a real PhantomX</h2>{export}
<h2>Figures</h2>{figures_html}
<h2>What was run</h2><pre>{html.escape(config_text)}</pre>"""
    style = ".cycle { font-family: monospace; font-size: 1.2em; } code { background: #f4f4f4; }"
    page = html_page(f"hexagait run {run.path.name}", body, width_px=1100, style=style)
    return atomic_write_text(run.report_path, page)


def _key_numbers(run: RunDir, evaluation: dict, converged: int | None) -> list[tuple[str, object]]:
    """The report's table of key numbers: the ground, speeds, convergence, the gait's
    shape, energy, drift and foot slip, learned gait beside the scripted tripod."""
    learned, tripod = evaluation["learned"], evaluation["tripod"]
    gait = learned.get("gait", {})
    faults = evaluation.get("faults") or []
    return [
        ("broken legs", ", ".join(faults) or "none"),
        ("ground", evaluation.get("terrain", "flat")),
        ("learned / tripod speed (from s0)", f"{evaluation['speed_ratio']:.4f}"),
        ("learned speed", f"{learned['speed_m_s']:.4f} m/s"),
        ("scripted tripod speed", f"{tripod['speed_m_s']:.4f} m/s"),
        ("iterations run", f"{evaluation['iterations']:,}"),
        ("planner", _plan_text(run.load_plan())),
        ("converged at", "not converged" if converged is None else f"{converged:,}"),
        ("gait class", gait.get("gait_class", "-")),
        ("energy, learned gait", energy_text(learned)),
        ("energy, scripted tripod", energy_text(tripod)),
        ("heading drift", f"{learned['heading_drift_deg']:+.2f} deg"),
        ("sideways drift", f"{learned['sideways_drift_m']:+.3f} m"),
        ("max tilt", f"{learned['max_tilt_deg']:.2f} deg"),
        ("falls", learned["falls"]),
        (
            "stride",
            "-"
            if learned.get("stride_length_m") is None
            else f"{learned['stride_length_m']:.3f} m in {learned['stride_period_s']:.2f} s",
        ),
        ("duty factors (L1..R3)", ", ".join(f"{d:.2f}" for d in gait.get("duty_factor", []))),
        (
            "foot slip per cycle, loaded (L1..R3)",
            _slip_text(learned.get("foot_slip")),
        ),
        (
            "scripted tripod's foot slip per cycle",
            _slip_text(tripod.get("foot_slip")),
        ),
        (
            "stability margin along the cycle",
            "-"
            if gait.get("min_margin_m") is None
            else f"min {gait['min_margin_m'] * 1e3:.0f} mm, "
            f"mean {gait['mean_margin_m'] * 1e3:.0f} mm",
        ),
    ]


def _convergence_text(converged: int | None, iterations: int) -> str:
    """When the run converged (or that it did not in ``iterations``), against the paper's
    ``PAPER_CONVERGENCE_ITERATIONS``."""
    paper_iterations = f"{PAPER_CONVERGENCE_ITERATIONS:,}"
    if converged is not None:
        share = converged / PAPER_CONVERGENCE_ITERATIONS
        return (
            f"{converged:,} iterations against the paper's about {paper_iterations} ({share:.0%})"
        )
    return f"not converged in {iterations:,} iterations (the paper: about {paper_iterations})"


def _figures_html(pngs: dict[str, Path]) -> str:
    """The figures drawn, in ``FIGURES``' order, embedded as PNG with their captions, so
    that the page stays one file."""
    return "".join(
        f"<figure><img alt='{html.escape(caption)}' src='data:image/png;base64,"
        f"{base64.b64encode(pngs[name].read_bytes()).decode()}'><figcaption>{html.escape(caption)}</figcaption></figure>"
        for name, caption in FIGURES
        if name in pngs
    )
