"""What hexagait prints: each record it makes, in the lines a person reads.

The library's modules make records (dataclasses, and typed mappings for the
JSON a run writes); this module alone turns them into text, for the command
line and the reports.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Any

from hexagait.analysis.optimum import SearchResult
from hexagait.analysis.robustness import Robustness, breaking_factor
from hexagait.analysis.terrain import TerrainRow, TerrainTable
from hexagait.experiments.sweep import SUMMARY_COLUMNS, summary_rows
from hexagait.facts import (
    SPEED_WINDOW,
    STAND_MAX_SAG_M,
    STAND_MAX_TILT_DEG,
    STRAIGHT_OVER_TRANSITIONS,
    SUCCESS_DRIFT_DEG,
    SUCCESS_SPEED_RATIO,
)
from hexagait.hardware.export import ExportSummary, PlaybackRecord
from hexagait.hardware.replay import Replay
from hexagait.learning.records import Evaluation
from hexagait.learning.trainer import TrainResult, cycle_text
from hexagait.recovery.adapt import Adaptation, belief_label
from hexagait.reward.explain import Explanation
from hexagait.reward.surface import RewardSurface
from hexagait.robot.codec import decode
from hexagait.robot.geometry import DEFAULT_GEOMETRY, HexapodGeometry
from hexagait.robot.legs import LEGS
from hexagait.robot.mjcf import load_model
from hexagait.scenario import Scenario
from hexagait.sim.hold import StandCheck
from hexagait.states import state_info, state_string
from hexagait.steering.follow import PathWalk
from hexagait.steering.library import HeldWalk, LibraryRow
from hexagait.walk import GaitWalk

MAX_WAYPOINTS_SHOWN = 12
"""A path of more waypoints (a preset's, a dense curve) is described by its mean and max
error alone; ``path.json`` has every waypoint's."""


def _margin_text(margin_m: float) -> str:
    return "no support" if margin_m == float("-inf") else f"{margin_m * 1e3:.1f} mm"


def describe_state(index: int) -> str:
    """A state's legs, stance set and stability margin, in a few lines."""
    row = state_info(index)
    legs = "  ".join(f"{leg} {s.name}" for leg, s in zip(LEGS, decode(index), strict=True))
    return (
        f"state {row.index}  {row.legs}\n  {legs}\n"
        f"  stance: {' '.join(row.stance) or '-'} ({len(row.stance)} legs)\n"
        f"  static stability margin: {_margin_text(row.stability_margin_m)}"
    )


def states_table(indices: Iterable[int]) -> str:
    """States as an aligned text table (L lifted, F front, B back)."""
    lines = [f"{'state':>5}  {'legs':6}  {'stance legs':>11}  margin"]
    for row in map(state_info, indices):
        margin = _margin_text(row.stability_margin_m)
        lines.append(f"{row.index:>5}  {row.legs:6}  {len(row.stance):>11}  {margin}")
    return "\n".join(lines)


def describe_model(geometry: HexapodGeometry = DEFAULT_GEOMETRY) -> str:
    """One line on the compiled model: actuators, sensors, mass, timestep."""
    model = load_model(geometry)
    return (
        f"{model.nu} position actuators, {model.nsensor} sensors, "
        f"{geometry.total_mass_kg:.2f} kg, timestep {model.opt.timestep * 1e3:g} ms"
    )


def energy_text(summary: Mapping[str, Any]) -> str:
    """A walk summary's (``WalkSummary.as_dict``) energy in one line a person reads."""
    cot = summary["cost_of_transport"]
    text = (
        f"cost of transport {'-' if cot is None else f'{cot:.2f}'} (servos' positive work "
        f"{summary['positive_work_j']:.1f} J, lost to foot friction "
        f"{summary['friction_work_j']:.1f} J)"
    )
    if "electrical_energy_j" in summary:  # evaluations written before the motor model lack it
        drawn = summary["electrical_cost_of_transport"]
        text += (
            f", electrical {summary['electrical_energy_j']:.1f} J (cost of transport "
            f"{'-' if drawn is None else f'{drawn:.2f}'})"
        )
    return text


def share_text(value: float | None) -> str:
    """A share such as a stride efficiency to three places, or "-" where there is none."""
    return "-" if value is None else f"{value:.3f}"


def describe_evaluation(evaluation: Evaluation) -> list[str]:
    """An evaluation in lines a person reads: the learned gait, the tripod, other starts."""
    learned, tripod = evaluation["learned"], evaluation["tripod"]
    lines = [
        f"learned: {learned['speed_m_s']:.4f} m/s, {learned['distance_m']:+.3f} m in "
        f"{learned['transitions']} transitions, heading drift "
        f"{learned['heading_drift_deg']:+.2f} deg, falls {learned['falls']}; gait "
        f"{learned.get('gait', {}).get('gait_class', '-')}: "
        f"{evaluation['learned_cycle_text'] or '-'}",
        f"tripod:  {tripod['speed_m_s']:.4f} m/s; "
        f"learned / tripod speed {evaluation['speed_ratio']:.3f}",
        f"energy: learned {energy_text(learned)}; tripod {energy_text(tripod)}",
    ]
    differences = evaluation.get("version_differences")
    if differences:
        lines.append(
            "warning: this machine's software is not the run's ("
            + ", ".join(differences)
            + "): its walks here may differ from training's (docs/results.md, Reproducibility)"
        )
    played = evaluation.get("playback")
    if played:
        lines.append(
            f"playback at servo speed ({played['servo_margin']:g} of no-load, "
            f"{played['transition_s']:.3f} s a transition): learned "
            f"{played['learned']['speed_m_s']:.4f} m/s "
            f"({played['learned']['yaw_rate_deg_s']:+.2f} deg/s), stride efficiency "
            f"{share_text(played['learned']['stride_efficiency'])}, max tilt "
            f"{played['learned']['max_tilt_deg']:.2f} deg, falls {played['learned']['falls']}; "
            f"tripod {played['tripod']['speed_m_s']:.4f} m/s"
        )
    for other in evaluation["from_random_stable_states"]:
        lines.append(
            f"  from {other['start']}: {other['speed_m_s']:.4f} m/s, falls {other['falls']}, "
            f"cycle {'>'.join(other['cycle']) or '-'}"
        )
    return lines


def choice_reason(record: Mapping[str, Any]) -> str:
    """Why the planner kept its choice, as :func:`choose` decided it."""
    straight = [c for c in record["candidates"] if c["straight"]]
    if not straight:
        return "no candidate walks straight, so the one that met the most reward"
    measure = "under drawn physics" if "expected_speed_m_s" in straight[0] else "from s0"
    walked = len(record["candidates"])
    return f"the fastest straight walk {measure} ({len(straight)} of {walked} walk straight)"


def plan_choice(record: Mapping[str, Any]) -> str:
    """The gait the planner kept, how it walks, and why (:func:`choice_reason`)."""
    trim, frame = record.get("trim", 0.0), record.get("sim", {})
    return (
        f"kept {record['chosen']}"
        + (f", walking with trim {trim:+.2f}" if trim else "")
        + (f" (sim: {', '.join(f'{k} {v}' for k, v in frame.items())})" if frame else "")
        + f": {choice_reason(record)}"
    )


def plan_text(record: Mapping[str, Any]) -> str:
    """What the planner chose, in lines a person reads."""
    lines = [
        f"planner ({record['planning_transitions']:,} transitions simulated): "
        + plan_choice(record)
    ]
    for c in record["candidates"]:
        lines.append(
            f"  {c['name']}: {c['speed_m_s']:.4f} m/s, heading drift "
            f"{c['heading_drift_deg']:+.1f} deg, falls {c['falls']}, steady reward "
            f"{c['steady_reward']:+.3f}{'' if c['straight'] else ' (not straight)'}"
            + (
                f", {c['expected_speed_m_s']:.4f} m/s under drawn physics"
                if "expected_speed_m_s" in c
                else ""
            )
        )
    return "\n".join(lines)


def describe_robustness(result: Robustness) -> list[str]:
    """One line a gait: success, what failed, and the factor that breaks it most."""
    lines = [
        f"{result['variations']} physics variations (seed {result['seed']}), "
        f"{result['transitions']} transitions from s0; success: no fall, "
        f"{SUCCESS_SPEED_RATIO:g} of the nominal speed, heading within {SUCCESS_DRIFT_DEG:g} deg"
    ]
    for gait in result["gaits"]:
        where, rate = breaking_factor(result, gait)
        worst = f"worst: {where} ({rate:.0%})" if where else "no variation fails"
        lines.append(
            f"{gait['gait']}: {gait['success_rate']:.1%} succeed (nominal "
            f"{gait['nominal_speed_m_s']:.4f} m/s); falls {gait['fall_rate']:.1%}, slow "
            f"{gait['slow_rate']:.1%}, drift {gait['drift_rate']:.1%}; {worst}"
        )
    return lines


def describe_terrain_table(result: TerrainTable) -> list[str]:
    """A markdown table: success rate (mean speed) of each gait at each kind and level, and
    what stopped the failures."""
    gaits = result["gaits"]
    lines = [
        f"| ground | level | {' | '.join(gaits)} | what stopped the failures |",
        "|---|---|" + "---|" * len(gaits) + "---|",
    ]
    by_cell: dict[tuple[str, float], list[TerrainRow]] = {}
    for row in result["rows"]:
        by_cell.setdefault((row["kind"], row["difficulty"]), []).append(row)
    for (kind, difficulty), rows in by_cell.items():
        cells = [f"{r['success_rate']:.0%} ({r['mean_speed_m_s']:.3f})" for r in rows]
        stopped = "; ".join(
            f"{r['gait']}: " + ", ".join(f"{n} {why}" for why, n in r["failures"].items())
            for r in rows
            if r["failures"]
        )
        lines.append(f"| {kind} | {difficulty:g} | {' | '.join(cells)} | {stopped} |")
    return lines


def _pace(playback: PlaybackRecord | None) -> str:
    if not playback:
        return ""
    return (
        f" played back at servo speed ({playback['servo_margin']:g} of no-load, "
        f"{playback['transition_s']:.3f} s a transition)"
    )


def describe_export(summary: ExportSummary) -> list[str]:
    """An export's summary in lines a person reads: files, round trip, torques, speeds."""
    trip, servo = summary["round_trip"], summary["servo"]
    joints = summary["joints"]
    fastest = max(joints, key=lambda row: row["max_speed_deg_s"])
    lines = [
        f"wrote {', '.join(summary['files'])} in {summary['out']}",
        f"calibration: {summary['calibration']}",
        f"gait {'>'.join(summary['cycle'])} after {len(summary['standup'])} stand-up "
        f"transition(s), {summary['cycles']} cycles{_pace(summary.get('playback'))}, "
        f"{summary['frames']} frames at "
        f"{summary['rate_hz']:g} Hz ({summary['duration_s']:.2f} s); the pose header at "
        f"{summary['pose_header_rate_hz']:g} Hz",
        f"replayed from the ticks: {trip['replayed_distance_m']:+.3f} m, "
        f"{trip['distance_ratio']:.3f} of the simulator's {trip['simulated_distance_m']:+.3f} m; "
        f"heading {trip['heading_difference_deg']:+.2f} deg from the simulator's",
        f"fastest joint: {fastest['joint']} (servo {fastest['servo_id']}) at "
        f"{fastest['max_speed_deg_s']:.0f} deg/s, limit {servo['speed_limit_deg_s']:.0f} "
        f"(no-load {servo['no_load_speed_deg_s']:.0f})",
        f"{'joint':<9} {'servo':>5} {'peak N·m':>9} {'RMS N·m':>8} {'at stall':>8} {'longest':>8}",
    ]
    for row in summary["torques"]:
        lines.append(
            f"{row['joint']:<9} {row['servo_id']:>5} {row['peak_torque_nm']:>9.2f} "
            f"{row['rms_torque_nm']:>8.2f} {row['saturated_fraction']:>8.1%} "
            f"{row['longest_stall_s']:>7.3f}s"
        )
    over = summary["over_continuous_torque"]
    if over:
        lines.append(
            f"warning: {len(over)} joints carry more RMS torque than ROBOTIS's continuous-load "
            f"advice ({servo['continuous_torque_nm']:g} N·m, a fifth of stall): expect the "
            "servos to heat; walk in bursts"
        )
    clipped = {rate: frames for rate, frames in summary["clipped_frames"].items() if frames}
    for rate, frames in clipped.items():
        lines.append(f"clipped {len(frames)} frames at {rate}: {', '.join(map(str, frames))}")
    return lines


def describe_replay(replayed: Replay) -> str:
    """One line on a replay's walk."""
    return (
        f"{replayed.distance_m:+.3f} m in {replayed.duration_s:.2f} s "
        f"({replayed.speed_m_s:.4f} m/s), heading drift {replayed.heading_drift_deg:+.2f} deg, "
        f"sideways {replayed.sideways_m:+.3f} m, max tilt {replayed.max_tilt_deg:.1f} deg, "
        f"{'fell' if replayed.fallen else 'no fall'}; "
        f"largest RMS torque {replayed.rms_torque_nm.max():.2f} N·m"
        + (f"; ticks read through {replayed.calibration}" if replayed.calibration else "")
    )


def describe_row(row: LibraryRow, forward_speed_m_s: float) -> str:
    """One library gait in a line."""
    reuse = f"{row['symmetry']} of {row['reused_from']}" if row["reused_from"] else "scratch"
    text = (
        f"{row['command']:<15} {reuse:<24} converged {row['converged_at'] or '-':>6}  "
        f"{row['speed_m_s']:.4f} m/s ({row['speed_m_s'] / forward_speed_m_s:.3f} of forward)  "
        f"yaw {row['heading_drift_deg']:+7.2f} deg ({row['yaw_rate_deg_s']:+.2f} deg/s)  "
        f"{row['gait_class']}"
    )
    if "centre_moved_per_turn_m" in row:
        text += f"  centre {row['centre_moved_per_turn_m'] * 100:.1f} cm/turn"
    held = row.get("held")
    if held:
        text += f"\n{'':<15} held: {_held_text(held, forward_speed_m_s)}"
    played = row.get("playback")
    if played:
        text += (
            f"\n{'':<15} played back ({played['transition_s']:.3f} s a transition): "
            f"{played['speed_m_s']:.4f} m/s, {played['yaw_rate_deg_s']:+.2f} deg/s, stride "
            f"efficiency {share_text(played['stride_efficiency'])}, "
            f"max tilt {played['max_tilt_deg']:.2f} deg, falls {played['falls']}"
        )
        if "centre_moved_per_turn_m" in played:
            text += f", centre {played['centre_moved_per_turn_m'] * 100:.1f} cm/turn"
    held_fast = row.get("held_playback")
    if held_fast:
        text += f"\n{'':<15} held, played back: {_held_text(held_fast, None)}"
    return text


def _held_text(held: HeldWalk, forward_speed_m_s: float | None) -> str:
    share = "" if forward_speed_m_s is None else f" ({held['speed_m_s'] / forward_speed_m_s:.3f})"
    return (
        f"{held['speed_m_s']:.4f} m/s{share}, yaw {held['heading_drift_deg']:+.2f} deg, "
        f"cross-track {held['cross_track_share'] * 100:.2f}%"
    )


def describe_adaptation(adaptation: Adaptation, scratch: list[tuple[int, float]]) -> list[str]:
    """The adaptation in lines a person reads."""
    a = adaptation
    loop = "on the sensed state" if a.plan_closed_loop else "its states in turn"
    truth = belief_label(Scenario.build(a.fault))
    first_right = next(
        (s.transition for s in a.steps if s.phase == "diagnose" and s.belief == truth), None
    )
    diagnosed = next(s.belief for s in reversed(a.steps) if s.phase == "diagnose")
    return [
        f"{a.fault} under unknown physics {a.physics}: diagnosed {diagnosed} after "
        f"{sum(s.phase == 'diagnose' for s in a.steps)} transitions"
        + ("" if first_right is None else f" (first at transition {first_right})")
        + (f", as likely: {', '.join(a.indistinguishable)}" if a.indistinguishable else "")
        + (
            f"; dropped {', '.join(a.rejected)} (its plan walked too slowly, or it had none), "
            f"walking on {a.believed}"
            if a.rejected
            else f"; believed {a.believed}, with the physics identified"
            if a.believed != diagnosed
            else ""
        ),
        f"plan: {'>'.join(a.plan)} ({loop}), predicted {a.plan_predicted_m_s:.4f} m/s on the "
        "onboard "
        f"model ({'agrees with' if a.plan_agrees else 'does not agree with'} its onboard "
        f"walk), {a.plan_expected_m_s:.4f} m/s expected under the physics it identified "
        f"({a.identified})",
        (
            f"stopped adapting after {a.transitions} of {a.budget} transitions: its plan "
            "walked as fast as it expected"
            if a.transitions < a.budget
            else f"adapted for the whole budget, {a.budget} transitions"
        )
        + f"; {a.speed_m_s():.4f} m/s over the last {min(SPEED_WINDOW, a.transitions)} = "
        f"{a.speed_m_s() / a.healthy_tripod_m_s:.3f} of the healthy tripod, heading drift "
        f"{a.heading_drift_deg:+.1f} deg over its last stride (held; sway within it "
        f"{a.heading_sway_deg:.1f} deg); its plan trusted from transition "
        f"{a.settled_at}",
        f"the plan as the planner measures a gait (from s0, {STRAIGHT_OVER_TRANSITIONS} "
        f"transitions): {a.from_s0[0]:.4f} m/s = {a.from_s0[0] / a.healthy_tripod_m_s:.3f} of "
        f"the healthy tripod, heading drift {a.from_s0[1]:+.1f} deg",
        "from scratch on one robot, same budget: "
        + ", ".join(f"{v:.4f} m/s at {t}" for t, v in scratch),
    ]


def finished_text(row: Mapping[str, object]) -> str:
    """One line on an ended task, for the log of a long sweep."""
    if row["status"] != "done":
        return f"failed twice: {row['name']}: {row['error']}"
    return (
        f"done {row['name']}: {float(row['speed_ratio']):.3f} of the tripod, heading drift "
        f"{float(row['heading_drift_deg']):+.1f} deg, {float(row['wall_s']):.0f} s"
    )


def summary_table(rows: list[dict[str, object]]) -> str:
    """A markdown table: per configuration, mean and range over its finished seeds."""
    lines = [
        "| " + " | ".join(SUMMARY_COLUMNS) + " |",
        "|" + "---|" * len(SUMMARY_COLUMNS),
    ]
    lines += ["| " + " | ".join(row) + " |" for row in summary_rows(rows)]
    return "\n".join(lines)


def describe_gait_walk(walked: GaitWalk) -> str:
    """The walk in a few lines a person reads."""
    s = walked.summary
    return (
        f"{walked.gait}, walking {s.command}: {walked.cycles} cycles, {s.transitions} transitions\n"
        f"  distance {s.distance_m:+.3f} m along the command, speed {s.speed_m_s:+.4f} m/s, "
        f"{walked.body_lengths_per_cycle:+.3f} body lengths a cycle\n"
        f"  stride efficiency {share_text(walked.stride_efficiency)}, heading drift "
        f"{s.heading_drift_deg:+.2f} deg ({s.yaw_rate_deg_s:+.2f} deg/s), "
        f"sideways drift {s.sideways_drift_m:+.3f} m\n"
        f"  max tilt {s.max_tilt_deg:.2f} deg, falls {s.falls}, "
        f"sensed != commanded {s.sensed_mismatches} times\n"
        f"  {energy_text(s.as_dict())}"
    )


def describe_stand_check(check: StandCheck) -> str:
    """The check in one sentence."""
    return (
        f"{check.standing} of {check.checked} states with margin > "
        f"{check.min_margin_m * 1e3:g} mm stand (tilt < {STAND_MAX_TILT_DEG:g} deg, height "
        f"within {STAND_MAX_SAG_M * 1e3:g} mm); worst tilt {check.worst_tilt_deg:.2f} deg, "
        f"worst sag {check.worst_sag_m * 1e3:.2f} mm; {check.steps_per_s:,.0f} mj_step/s"
    )


def describe_explanation(explanation: Explanation) -> str:
    """The value with its inputs, then each fired rule with its strength."""
    shown = ", ".join(f"{k}={v:g}" for k, v in explanation.inputs.items())
    crisp = ", crisp" if explanation.kind == "crisp" else ""
    lines = [f"reward {explanation.value:+.6f}  ({shown}{crisp})"]
    if explanation.no_fire:
        lines.append("no rule fired: the rule base's no-fire value")
    # A strength below display precision is shown as it is, not as 0.000.
    lines += [
        f"  {strength:.3f}  {text}" if strength >= 5e-4 else f"  {strength:.1e}  {text}"
        for strength, text in explanation.fired
    ]
    return "\n".join(lines)


def describe_reward_surface(surface: RewardSurface) -> str:
    """The reward's range on the grid and the inputs held."""
    held = ", ".join(f"{k}={v:g}" for k, v in surface.fixed.items()) or "nothing"
    return f"reward from {surface.values.min():+.3f} to {surface.values.max():+.3f}; held: {held}"


def describe_training(result: TrainResult) -> str:
    """The run's outcome in one sentence."""
    converged = (
        "not converged" if result.converged_at is None else f"converged at {result.converged_at:,}"
    )
    return (
        f"{result.iterations:,} iterations in {result.wall_s:.1f} s ({converged}); greedy cycle "
        f"{cycle_text(result.greedy_cycle) or '-'}, {result.greedy_speed_m_s:.4f} m/s "
        "at the last evaluation"
    )


def describe_path_walk(walk: PathWalk) -> str:
    """The walk in a few lines a person reads."""
    s = walk.summary()
    waypoints: list[float] = s["waypoint_errors_m"]  # type: ignore[assignment]
    each = (
        f" ({', '.join(f'{e * 100:.1f}' for e in waypoints)} cm)"
        if len(waypoints) <= MAX_WAYPOINTS_SHOWN
        else ""
    )
    return (
        f"walked {s['walked_m']:.2f} m in {s['transitions']} transitions "
        f"({s['duration_s']:.0f} s, {s['speed_m_s']:.4f} m/s); "
        f"goal {'reached' if s['reached_goal'] else 'NOT reached'}\n"
        f"  distance from the planned path: mean {s['mean_path_error_m'] * 100:.2f} cm, "
        f"max {s['max_path_error_m'] * 100:.2f} cm\n"
        f"  {len(waypoints)} waypoints, each in its visit: mean "
        f"{s['mean_waypoint_error_m'] * 100:.2f} cm, max "
        f"{s['max_waypoint_error_m'] * 100:.2f} cm{each}; end {s['end_error_m'] * 100:.2f} cm "
        "from the goal\n"
        f"  yaw held within {s['max_yaw_error_deg']:.2f} deg, "
        f"max tilt {s['max_tilt_deg']:.2f} deg, falls {s['falls']}, "
        f"{s['commands_used']} distinct commands"
    )


def describe_search(result: SearchResult) -> list[str]:
    """What was found, in lines a person reads."""
    lines = [
        f"{result.transitions_simulated:,} transitions from {result.start_states} states "
        f"in {result.graph_s:.1f} s"
    ]
    for weight, found in result.best.items():
        if found is None:
            lines.append(f"{weight}: no safe cycle")
            continue
        cycle, walked = found.cycle, found.walked
        basis = "from rest" if found.rounds == 1 else f"after {found.rounds} searches"
        verdict = (
            "agrees with"
            if found.agrees
            else f"does NOT agree with (more than {result.query.search.agreement:.0%} off)"
        )
        lines.append(
            f"best by {weight} ({len(cycle.states)} transitions): "
            f"{'>'.join(state_string(s) for s in cycle.states)}\n"
            f"  predicted ({basis}) {cycle.speed_m_s:.4f} m/s, mean reward "
            f"{cycle.mean_reward:+.3f}; walked {result.query.repeats} cycles: "
            f"{walked.speed_m_s:.4f} m/s = "
            f"{walked.speed_m_s / result.tripod.speed_m_s:.3f} of the healthy tripod, "
            f"heading drift {walked.heading_drift_deg:+.2f} deg, "
            f"max tilt {walked.max_tilt_deg:.1f} deg, falls {walked.falls}; "
            f"the walk {verdict} the prediction"
        )
    return lines
