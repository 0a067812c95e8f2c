"""``hexagait export``: a run's learned gait as files a real robot plays, checked first.

An export folder (``RUN/export/`` by default) holds:

    gait.csv           time, 18 angles (rad), 18 goal positions (ticks), 18 speeds
    gait.yaml          the same as a ROS 2 trajectory_msgs/msg/JointTrajectory
    gait_poses.h       poses and sequences for the ArbotiX Bioloid pose engine
    calibration.toml   the calibration the ticks came from
    export.json        the limit checks, the torque table and the round trip

Nothing is written unless every check passes (or ``clip`` is asked for).
"""

from __future__ import annotations

import contextlib
import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import NotRequired, TypedDict

import numpy as np

from hexagait.env import HexapodGaitEnv
from hexagait.facts import EXPORT_WALK_TRANSITIONS, POSE_ENGINE_RATE_HZ
from hexagait.fields import check_count
from hexagait.hardware import formats
from hexagait.hardware.calibration import Calibration
from hexagait.hardware.limits import TorqueCheck, clip, kinematic_violations, torque_check
from hexagait.hardware.replay import Replay, replay
from hexagait.hardware.trajectory import ServoTrajectory, gait_trajectory
from hexagait.learning.agent import QAgent, greedy_policy
from hexagait.learning.config import TrainConfig
from hexagait.learning.rundir import RunDir
from hexagait.outputs import check_belongs, write_folder
from hexagait.robot import names
from hexagait.scenario import Scenario
from hexagait.sim.config import SimConfig
from hexagait.sim.playback import Playback
from hexagait.states import state_string
from hexagait.walk import loop_span, walk_policy

CSV_FILE = "gait.csv"
YAML_FILE = "gait.yaml"
HEADER_FILE = "gait_poses.h"
CALIBRATION_FILE = "calibration.toml"
SUMMARY_FILE = "export.json"
MAX_EXPORT_CYCLES = 1_000
"""The most gait cycles an export writes."""


def learned_gait(agent: QAgent, config: TrainConfig) -> tuple[list[int], list[int]]:
    """The greedy walk from s0 as commanded states: the stand-up, then one cycle.

    The policy is deterministic in the sensed state, so the walk repeats once a
    sensed state does; the transitions before the first repeated state's
    first visit are the stand-up, those from there to the repeat the cycle.
    """
    env = HexapodGaitEnv(config.reward, config.sim, config.scenario)
    walk = walk_policy(env, greedy_policy(agent, config.seed), EXPORT_WALK_TRANSITIONS)
    env.close()
    span = loop_span(walk.sensed)
    if span is None:
        raise ValueError(
            f"the learned gait does not settle into a cycle in {EXPORT_WALK_TRANSITIONS} steps"
        )
    commanded = walk.commanded.tolist()
    return commanded[: span[0]], commanded[span[0] : span[1]]


@dataclass(frozen=True)
class RoundTrip:
    """The exported file replayed, against the same commands carried out by the simulator."""

    simulated: Replay
    replayed: Replay

    @property
    def distance_ratio(self) -> float:
        """Replayed distance over the simulator's."""
        return self.replayed.distance_m / self.simulated.distance_m

    @property
    def heading_difference_deg(self) -> float:
        """Replayed heading drift minus the simulator's."""
        return self.replayed.heading_drift_deg - self.simulated.heading_drift_deg

    def as_dict(self) -> dict[str, float]:
        """Plain values for ``export.json``."""
        return {
            "simulated_distance_m": self.simulated.distance_m,
            "replayed_distance_m": self.replayed.distance_m,
            "distance_ratio": self.distance_ratio,
            "simulated_heading_drift_deg": self.simulated.heading_drift_deg,
            "replayed_heading_drift_deg": self.replayed.heading_drift_deg,
            "heading_difference_deg": self.heading_difference_deg,
            "replayed_fallen": self.replayed.fallen,
        }


def as_played(
    trajectory: ServoTrajectory, calibration: Calibration
) -> tuple[ServoTrajectory, np.ndarray]:
    """The trajectory a robot receives: angles rounded to ticks, speeds rounded to the register."""
    ticks = calibration.ticks(trajectory.angles_rad)
    speeds = calibration.speed_deg_s(formats.moving_speeds(trajectory, calibration))
    played = ServoTrajectory(
        calibration.angles_rad(ticks),
        trajectory.rate_hz,
        trajectory.standup_frames,
        trajectory.cycle_frames,
    )
    return played, np.radians(speeds)


def round_trip(
    standup: list[int],
    cycle: list[int],
    cycles: int,
    trajectory: ServoTrajectory,
    calibration: Calibration,
    scenario: Scenario,
    config: SimConfig,
    playback: Playback | None = None,
) -> RoundTrip:
    """Replay ``trajectory`` as the robot gets it beside the simulator's own execution.

    The simulator's execution is the trajectory at the physics rate, which
    the replay carries out step for step as the simulator does.
    """
    exact = gait_trajectory(
        standup, cycle, cycles, 1.0 / config.timestep_s, scenario, config, playback
    )
    played, speeds = as_played(trajectory, calibration)
    return RoundTrip(replay(exact, scenario, config), replay(played, scenario, config, speeds))


def _speed_rows(trajectory: ServoTrajectory, calibration: Calibration) -> list[dict[str, object]]:
    speed = np.degrees(trajectory.speeds_rad_s()).max(axis=0)
    servo_deg = calibration.servo_deg(trajectory.angles_rad)
    return [
        {
            "joint": joint,
            "servo_id": int(calibration.ids[j]),
            "min_servo_deg": float(servo_deg[:, j].min()),
            "max_servo_deg": float(servo_deg[:, j].max()),
            "limits_deg": calibration.limits_deg[j].tolist(),
            "max_speed_deg_s": float(speed[j]),
            "speed_limit_deg_s": calibration.servo.speed_limit_deg_s,
        }
        for j, joint in enumerate(names.JOINTS)
    ]


def export_calibration(out_dir: Path, path: str | Path | None) -> Calibration:
    """The calibration an export into ``out_dir`` uses: the one given (``path``), else the
    copy an earlier export left there, which its header tells a user to edit, else the
    PhantomX defaults.

    A given calibration is refused where the copy there differs from it and from the
    defaults: writing it would lose the edits.
    """
    kept = out_dir / CALIBRATION_FILE
    if not kept.is_file():
        return Calibration.load(path)
    copy = Calibration.load(kept)
    if path is None:
        return copy
    given = Calibration.load(path)
    if copy.text not in (given.text, Calibration.load().text):
        raise ValueError(
            f"{kept} has been edited (it is neither {path} nor the PhantomX defaults) and "
            "the export would replace it; nothing was written: move it away, or export "
            "without --calibration to use it"
        )
    return given


def _own(entry: Path) -> bool:
    """The staging folder an earlier release's export left inside the folder when it was
    killed (its files are listed by the ``export.json`` it wrote, without their sha256)."""
    return entry.name.startswith(".export-") and entry.is_dir()


def _within_limits(
    trajectories: dict[float, ServoTrajectory], calibration: Calibration, allow_clip: bool
) -> tuple[dict[float, ServoTrajectory], dict[float, list[int]]]:
    """Each rate's trajectory checked against the calibration's limits: refused where a
    frame breaks one, or with ``allow_clip`` clipped (and its clipped frames listed)."""
    clipped: dict[float, list[int]] = {}
    for rate, trajectory in trajectories.items():
        violations = kinematic_violations(trajectory, calibration)
        if violations and not allow_clip:
            raise ValueError(
                f"{violations[0].sentence()} ({len(violations)} frame limits broken in all); "
                "nothing was written: pass --clip to clip the trajectory to the limits"
            )
        if violations:
            trajectories[rate], clipped[rate] = clip(trajectory, calibration)
    return trajectories, clipped


class ServoRecord(TypedDict):
    """The servo's figures that ``export.json`` records."""

    model: str
    stall_torque_nm: float
    continuous_torque_nm: float
    speed_limit_deg_s: float
    no_load_speed_deg_s: float
    max_stall_s: float


class PlaybackRecord(TypedDict):
    """An export played back at servo speed."""

    servo_margin: float
    lift_m: float
    transition_s: float


class ExportSummary(TypedDict):
    """``export.json``: the gait, its frames and the checks it passed."""

    run: str
    standup: list[str]
    cycle: list[str]
    cycles: int
    playback: PlaybackRecord | None
    rate_hz: float
    pose_header_rate_hz: float
    frames: int
    duration_s: float
    calibration: str
    servo: ServoRecord
    clipped_frames: dict[str, list[int]]
    joints: list[dict[str, object]]
    torques: list[dict[str, object]]
    over_continuous_torque: list[str]
    round_trip: dict[str, object]
    files: list[str]
    out: NotRequired[str]
    """Where it was written (returned, not recorded)."""


def _servo_record(calibration: Calibration) -> ServoRecord:
    """The servo's figures that ``export.json`` records."""
    servo = calibration.servo
    return {
        "model": servo.model,
        "stall_torque_nm": servo.stall_torque_nm,
        "continuous_torque_nm": servo.continuous_torque_nm,
        "speed_limit_deg_s": servo.speed_limit_deg_s,
        "no_load_speed_deg_s": servo.no_load_speed_rpm * 6.0,
        "max_stall_s": servo.max_stall_s,
    }


def export_run(
    run_dir: str | Path,
    out_dir: str | Path | None = None,
    rate_hz: float = 50.0,
    cycles: int = 10,
    calibration_path: str | Path | None = None,
    allow_clip: bool = False,
    playback: Playback | None = None,
    force: bool = False,
) -> ExportSummary:
    """Check and write a run's learned gait for a real robot; returns ``export.json``'s content.

    The folder is written as one unit (``hexagait.outputs``): a folder holding
    files that no export wrote is refused unless ``force``, which writes beside
    them.

    With ``playback`` the cycle is played at servo speed after a stand-up at the
    paper's pace (:func:`hexagait.hardware.trajectory.gait_trajectory`).

    Raises ValueError (one sentence: joint, servo ID, time, value) when a
    frame is beyond a limit and ``allow_clip`` is off, or when a servo would
    be held at stall.
    """
    _check_export_request(rate_hz, cycles)
    run = RunDir(run_dir)
    agent, config = run.load_agent()
    out = Path(out_dir) if out_dir is not None else run.export_dir
    calibration = export_calibration(out, calibration_path)
    standup, cycle = learned_gait(agent, config)
    scenario, sim = config.scenario, config.sim
    header_rate = min(rate_hz, POSE_ENGINE_RATE_HZ)
    rates = {rate_hz, header_rate}
    gaits = {r: gait_trajectory(standup, cycle, cycles, r, scenario, sim, playback) for r in rates}
    trajectories, clipped = _within_limits(gaits, calibration, allow_clip)
    trajectory = trajectories[rate_hz]
    trip = round_trip(standup, cycle, cycles, trajectory, calibration, scenario, sim, playback)
    torques = _without_stall(trip, calibration)
    summary: ExportSummary = {
        "run": str(run.path),
        "standup": [state_string(s) for s in standup],
        "cycle": [state_string(s) for s in cycle],
        "cycles": cycles,
        "playback": _playback_record(playback, scenario, sim),
        "rate_hz": rate_hz,
        "pose_header_rate_hz": header_rate,
        "frames": trajectory.frames,
        "duration_s": trajectory.duration_s,
        **_checks_record(trajectory, calibration, clipped, torques, trip),  # type: ignore[typeddict-item]
        "files": [CSV_FILE, YAML_FILE, HEADER_FILE, CALIBRATION_FILE, SUMMARY_FILE],
    }
    _write_export(
        run, out, trajectory, trajectories[header_rate], calibration, cycle, summary, force
    )
    return summary | {"out": str(out)}


def _check_export_request(rate_hz: float, cycles: int) -> None:
    """Refuse a rate or a number of cycles no robot plays, before any walk is simulated."""
    if not 1.0 <= rate_hz <= 1000.0:
        raise ValueError(f"rate must be within 1..1000 Hz, got {rate_hz:g}")
    check_count(
        "cycles",
        cycles,
        MAX_EXPORT_CYCLES,
        "a tripod's thousand cycles walk for 13 minutes, longer than a PhantomX's battery lasts",
    )


def _without_stall(trip: RoundTrip, calibration: Calibration) -> TorqueCheck:
    """The servo loads of the replayed walk; refused where a servo would be held at stall
    longer than the calibration's ``servo.max_stall_s``."""
    torques = torque_check(trip.replayed, calibration)
    if torques.stalled:
        raise ValueError(
            f"{torques.stalled[0]}; nothing was written (a calibration with a larger "
            "servo.max_stall_s accepts it)"
        )
    return torques


def _checks_record(
    trajectory: ServoTrajectory,
    calibration: Calibration,
    clipped: dict[float, list[int]],
    torques: TorqueCheck,
    trip: RoundTrip,
) -> dict[str, object]:
    """What ``export.json`` records of the checks: the calibration and its servo, the
    frames clipped at each rate, joint speeds, servo loads and the round trip."""
    return {
        "calibration": calibration.source,
        "servo": _servo_record(calibration),
        "clipped_frames": {f"{rate:g} Hz": frames for rate, frames in clipped.items()},
        "joints": _speed_rows(trajectory, calibration),
        "torques": torques.rows,
        "over_continuous_torque": torques.over_continuous,
        "round_trip": trip.as_dict(),
    }


def _playback_record(
    playback: Playback | None, scenario: Scenario, sim: SimConfig
) -> PlaybackRecord | None:
    """How ``export.json`` records a playback at servo speed (None: the paper's pace)."""
    if playback is None:
        return None
    return {
        "servo_margin": playback.servo_margin,
        "lift_m": playback.lift_m,
        "transition_s": playback.config(scenario, sim).transition_s,
    }


def _write_export(
    run: RunDir,
    out: Path,
    trajectory: ServoTrajectory,
    header: ServoTrajectory,
    calibration: Calibration,
    cycle: list[int],
    summary: ExportSummary,
    force: bool,
) -> None:
    """Write the export's files into ``out`` as one unit, ``summary`` as its ``export.json``.

    ``header`` is the trajectory at the pose engine's rate; the header's title
    names the run and the gait ``cycle``. A folder inside the run is written
    under the run's lock, so that no trainer writes the run meanwhile.
    """
    title = f"hexagait: {run.path}, gait {'>'.join(state_string(s) for s in cycle)}"

    def stage(folder: Path) -> ExportSummary:
        formats.write_csv(folder / CSV_FILE, trajectory, calibration)
        formats.write_yaml(folder / YAML_FILE, trajectory)
        formats.write_pose_header(folder / HEADER_FILE, header, calibration, title)
        (folder / CALIBRATION_FILE).write_text(calibration.text, encoding="utf-8")
        return summary

    inside = out.absolute().is_relative_to(run.path.absolute())
    with run.lock() if inside else contextlib.nullcontext():
        write_folder(out, stage, SUMMARY_FILE, force, frozenset({CALIBRATION_FILE}), own=_own)


def read_trajectory(
    path: str | Path, calibration: Calibration, from_angles: bool = False
) -> tuple[ServoTrajectory, np.ndarray | None]:
    """An exported CSV or YAML as the robot plays it: angles from the ticks (or the radians
    columns with ``from_angles``) and the speeds it was sent (None: each frame's own move)."""
    path = Path(path)
    if path.suffix.lower() in (".yaml", ".yml"):
        return formats.read_yaml(path), None
    if path.suffix.lower() != ".csv":
        raise ValueError(f"{path}: replay reads an exported .csv or .yaml file")
    rate, angles, ticks, speeds = formats.read_csv(path)
    servo = calibration.servo
    for values, most, what in (
        (ticks, servo.ticks - 1, "goal position"),
        (speeds, servo.max_speed_register, "speed"),
    ):
        if values.max() > most:
            frame, joint = np.argwhere(values > most)[0]
            raise ValueError(
                f"{path}: frame {frame}, {names.JOINTS[joint]}: {what} {values[frame, joint]} is "
                f"beyond the {servo.model}'s 0..{most} ({calibration.source})"
            )
    if from_angles:
        return ServoTrajectory(angles, rate), None
    played = ServoTrajectory(calibration.angles_rad(ticks), rate)
    return played, np.radians(calibration.speed_deg_s(speeds))


def replay_file(
    path: str | Path,
    calibration_path: str | Path | None = None,
    scenario: Scenario | None = None,
    from_angles: bool = False,
) -> Replay:
    """Play an exported file from s0 on the dynamic model (``hexagait replay``).

    The calibration is the one given, else the ``calibration.toml`` the export
    left beside the file (its ticks came from it), else the PhantomX defaults.
    Files that the ``export.json`` beside them does not record (a mixed or
    edited set) are refused.
    """
    path = Path(path)
    beside = path.parent / CALIBRATION_FILE
    if calibration_path is None and beside.is_file():
        calibration_path = beside
    ticks = path.suffix.lower() == ".csv" and not from_angles  # read through the calibration
    for read in (path, calibration_path if ticks else None):
        if read is not None and Path(read).parent == path.parent and Path(read).is_file():
            check_belongs(Path(read), SUMMARY_FILE)
    calibration = Calibration.load(calibration_path)
    trajectory, speeds = read_trajectory(path, calibration, from_angles)
    used = "" if not ticks else str(calibration_path or "the PhantomX defaults")
    return dataclasses.replace(replay(trajectory, scenario, None, speeds), calibration=used)
