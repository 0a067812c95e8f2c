"""The files a robot plays: CSV, a ROS 2 ``JointTrajectory`` as YAML, an ArbotiX pose header.

Every writer writes to a temporary file and renames it. The readers take
back what the writers write (for ``hexagait replay``) and refuse anything
else in one sentence naming the file.
"""

from __future__ import annotations

import csv
import io
from pathlib import Path

import numpy as np
import yaml

from hexagait.atomic import atomic_write_text
from hexagait.hardware.calibration import Calibration
from hexagait.hardware.trajectory import ServoTrajectory
from hexagait.robot import names
from hexagait.tomlfile import read_text_file

ROS_MESSAGE = "trajectory_msgs/msg/JointTrajectory"
MAX_TRAJECTORY_BYTES = 500_000_000
"""The largest trajectory file read: a thousand cycles at 1 kHz are about 200 MB."""
_DECIMALS = 6  # radians: a micro-radian is far below a servo tick (5 milliradians)
_NANO = 1_000_000_000


def csv_columns() -> list[str]:
    """Header of an exported CSV: time, then angles, goal positions and speeds of the 18 joints."""
    return [
        "time_s",
        *(f"{j}_rad" for j in names.JOINTS),
        *(f"{j}_ticks" for j in names.JOINTS),
        *(f"{j}_speed" for j in names.JOINTS),
    ]


def moving_speeds(trajectory: ServoTrajectory, calibration: Calibration) -> np.ndarray:
    """Moving-speed register of every frame (F, 18): the frame's move in one frame period.

    A frame whose goal does not move keeps the previous frame's speed, so a
    servo still on its way finishes at the pace it had; the first frame, from
    wherever the robot stands, goes at the speed limit.
    """
    speed = np.degrees(trajectory.speeds_rad_s())
    speed[0] = calibration.servo.speed_limit_deg_s
    for f in range(1, len(speed)):
        still = speed[f] == 0
        speed[f, still] = speed[f - 1, still]
    return calibration.speed_register(speed)


def write_csv(path: Path, trajectory: ServoTrajectory, calibration: Calibration) -> None:
    """One row a frame: time (s), 18 angles (rad), 18 goal positions (ticks), 18 speeds."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(csv_columns())
    ticks = calibration.ticks(trajectory.angles_rad)
    speeds = moving_speeds(trajectory, calibration)
    for t, angles, goal, speed in zip(
        trajectory.time_s, trajectory.angles_rad, ticks, speeds, strict=True
    ):
        writer.writerow(
            [f"{t:.6f}", *(f"{a:.{_DECIMALS}f}" for a in angles), *goal.tolist(), *speed.tolist()]
        )
    atomic_write_text(path, buffer.getvalue())


def _read_text(path: Path) -> str:
    return read_text_file(path, "trajectory", MAX_TRAJECTORY_BYTES)


def _rate(times: np.ndarray, path: Path) -> float:
    if len(times) < 2:
        raise ValueError(f"{path}: a trajectory needs at least two frames")
    steps = np.diff(times)
    if not np.all(steps > 0) or np.ptp(steps) > 1e-5:
        raise ValueError(f"{path}: frames are not evenly spaced in time")
    return float(1.0 / np.mean(steps))


def read_csv(path: Path) -> tuple[float, np.ndarray, np.ndarray, np.ndarray]:
    """Rate (Hz), angles (F, 18), goal positions (F, 18) and speeds (F, 18) of an exported CSV."""
    rows = list(csv.reader(_read_text(path).splitlines()))
    if not rows or rows[0] != csv_columns():
        raise ValueError(f"{path}: not a hexagait trajectory CSV (its header differs)")
    try:
        table = np.array(rows[1:], dtype=float)
    except ValueError:
        raise ValueError(f"{path}: a row holds something that is not a number") from None
    if table.ndim != 2 or table.shape[1] != len(csv_columns()):
        raise ValueError(f"{path}: every row needs {len(csv_columns())} values")
    if not np.all(np.isfinite(table)):
        raise ValueError(f"{path}: a value is not finite")
    rate = _rate(table[:, 0], path)
    _check_angles(table[:, 1:19], path)
    whole = table[:, 19:55]
    if not np.array_equal(whole, np.rint(whole)) or whole.min() < 0:
        raise ValueError(f"{path}: goal positions and speeds must be whole numbers of at least 0")
    return rate, table[:, 1:19], table[:, 19:37].astype(np.int64), table[:, 37:55].astype(np.int64)


def write_yaml(path: Path, trajectory: ServoTrajectory, frame_id: str = "base_link") -> None:
    """A ``trajectory_msgs/msg/JointTrajectory`` message: names, positions, velocities, times."""
    velocities = trajectory.velocities_rad_s()
    points = []
    for f, (angles, speed) in enumerate(zip(trajectory.angles_rad, velocities, strict=True)):
        nanoseconds = round(f * _NANO / trajectory.rate_hz)
        points.append(
            {
                "positions": [round(float(a), _DECIMALS) for a in angles],
                "velocities": [round(float(v), _DECIMALS) for v in speed],
                "accelerations": [],
                "effort": [],
                "time_from_start": {"sec": nanoseconds // _NANO, "nanosec": nanoseconds % _NANO},
            }
        )
    message = {
        "header": {"stamp": {"sec": 0, "nanosec": 0}, "frame_id": frame_id},
        "joint_names": list(names.JOINTS),
        "points": points,
    }
    text = f'# {ROS_MESSAGE}: ros2 topic pub --once TOPIC {ROS_MESSAGE} "$(cat FILE)"\n'
    atomic_write_text(
        path, text + yaml.safe_dump(message, default_flow_style=None, width=1000, sort_keys=False)
    )


def read_yaml(path: Path) -> ServoTrajectory:
    """The trajectory of a ``JointTrajectory`` YAML file with hexagait's 18 joints."""
    try:
        message = yaml.safe_load(_read_text(path))
    except yaml.YAMLError as exc:
        raise ValueError(f"{path}: malformed YAML ({exc})") from None
    if not isinstance(message, dict) or message.get("joint_names") != list(names.JOINTS):
        raise ValueError(f"{path}: not a JointTrajectory of hexagait's 18 joints")
    try:
        points = message["points"]
        times = np.array(
            [p["time_from_start"]["sec"] + p["time_from_start"]["nanosec"] / _NANO for p in points]
        )
        angles = np.array([p["positions"] for p in points], dtype=float)
    except (KeyError, TypeError, ValueError):
        raise ValueError(f"{path}: every point needs 18 positions and a time_from_start") from None
    if angles.ndim != 2 or angles.shape[1] != 18 or not np.all(np.isfinite(angles)):
        raise ValueError(f"{path}: every point needs 18 finite positions")
    _check_angles(angles, path)
    return ServoTrajectory(angles, _rate(times, path))


def _check_angles(angles_rad: np.ndarray, path: Path) -> None:
    """Refuse a joint angle no revolute servo reaches (beyond half a turn either way)."""
    beyond = np.argwhere(np.abs(angles_rad) > np.pi)
    if len(beyond):
        frame, joint = beyond[0]
        raise ValueError(
            f"{path}: frame {frame}, {names.JOINTS[joint]} at {angles_rad[frame, joint]:g} rad "
            "is beyond half a turn (within -pi..pi rad)"
        )


def _pose_times_ms(frames: int, rate_hz: float) -> list[int]:
    ends = np.rint(np.arange(frames + 1) * 1000.0 / rate_hz).astype(int)
    return np.diff(ends).tolist()


def write_pose_header(
    path: Path, trajectory: ServoTrajectory, calibration: Calibration, title: str
) -> None:
    """Poses and two sequences (stand-up, cycle) for the ArbotiX Bioloid pose engine.

    The engine interpolates linearly between poses at its own frame rate
    (about 30 Hz), so ``trajectory`` should be sampled no faster than that.
    Each pose lists goal positions in ascending servo-ID order (the engine's
    ``setup(18)`` numbers servos 1..18); consecutive equal poses are merged
    into one transition.
    """
    if not trajectory.cycle_frames:
        raise ValueError("a pose header needs a gait: a stand-up and a cycle")
    order = np.argsort(calibration.ids)
    ticks = calibration.ticks(trajectory.angles_rad)[:, order]
    times = _pose_times_ms(trajectory.frames, trajectory.rate_hz)
    # The first cycle's last frame; the stand-up's and the cycle's counts are each rounded
    # to whole frames, so at a rate that divides neither it can pass the trajectory's end.
    last = min(trajectory.standup_frames + trajectory.cycle_frames, trajectory.frames - 1)
    poses: list[str] = []
    sequences = {"hexagait_standup": [(0, 1000)], "hexagait_cycle": []}
    for f in range(1, last + 1):
        name = "hexagait_standup" if f <= trajectory.standup_frames else "hexagait_cycle"
        same = f > 1 and np.array_equal(ticks[f], ticks[f - 1]) and sequences[name]
        if same:
            pose, ms = sequences[name][-1]
            sequences[name][-1] = (pose, ms + times[f - 1])
        else:
            sequences[name].append((f, times[f - 1]))
    used = sorted({f for seq in sequences.values() for f, _ in seq})
    for f in used:
        values = ", ".join(str(v) for v in ticks[f])
        poses.append(f"const PROGMEM uint16_t hexagait_pose_{f}[] = {{{len(order)}, {values}}};")
    lines = [
        f"// {title}",
        "// Poses and sequences for the ArbotiX Bioloid pose engine (BioloidController).",
        f"// Goal positions in servo-ID order {', '.join(str(i) for i in calibration.ids[order])};",
        f"// sampled at {trajectory.rate_hz:g} Hz. Play hexagait_standup once, then loop",
        "// hexagait_cycle: bioloid.playSeq(seq); while (bioloid.playing) bioloid.play();",
        "#ifndef HEXAGAIT_GAIT_H",
        "#define HEXAGAIT_GAIT_H",
        "",
        "#include <avr/pgmspace.h>",
        "",
        *poses,
        "",
    ]
    for name, seq in sequences.items():
        entries = ", ".join(
            [
                f"{{0, {len(seq)}}}",
                *(f"{{(unsigned int *)hexagait_pose_{f}, {ms}}}" for f, ms in seq),
            ]
        )
        lines.append(f"const PROGMEM transition_t {name}[] = {{{entries}}};")
    lines += ["", "#endif", ""]
    atomic_write_text(path, "\n".join(lines))
