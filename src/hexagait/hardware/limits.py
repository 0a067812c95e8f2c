"""What the servos can do, checked frame by frame before a trajectory is written.

Kinematic limits (joint range, goal-position range, joint speed) are facts
of the servo and the assembly: a frame beyond one is refused, or clipped
when the user asks, and every clipped frame is listed. Torque is judged on
the dynamic model's replay of the trajectory: a servo held at its whole
force range for longer than the calibration's ``max_stall_s`` cannot follow
the gait and is refused; an RMS torque over ROBOTIS's continuous-load advice (a fifth of
stall) is a warning, because a walking PhantomX AX carries about half its
stall torque on the femurs whatever the gait (docs/results.md measures the
scripted tripod).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from hexagait.hardware.calibration import Calibration
from hexagait.hardware.replay import Replay
from hexagait.hardware.trajectory import ServoTrajectory
from hexagait.robot import names


@dataclass(frozen=True)
class Violation:
    """One frame of one joint beyond a limit."""

    joint: int
    servo_id: int
    time_s: float
    value: float
    unit: str
    limit: str

    def sentence(self) -> str:
        """What is wrong, naming the joint, the servo, the time and the value."""
        return (
            f"{names.JOINTS[self.joint]} (servo {self.servo_id}) at {self.time_s:.3f} s: "
            f"{self.value:.1f} {self.unit} is beyond {self.limit}"
        )


def _violations(
    bad: np.ndarray,
    values: np.ndarray,
    trajectory: ServoTrajectory,
    calibration: Calibration,
    unit: str,
    limit_of: list[str],
) -> list[Violation]:
    frames, joints = np.nonzero(bad)
    order = np.lexsort((joints, frames))
    return [
        Violation(
            int(j),
            int(calibration.ids[j]),
            float(f / trajectory.rate_hz),
            float(values[f, j]),
            unit,
            limit_of[j],
        )
        for f, j in zip(frames[order], joints[order], strict=True)
    ]


def kinematic_violations(trajectory: ServoTrajectory, calibration: Calibration) -> list[Violation]:
    """Frames beyond a joint range, the goal positions or the speed limit, in time order."""
    servo_deg = calibration.servo_deg(trajectory.angles_rad)
    low, high = calibration.limits_deg[:, 0], calibration.limits_deg[:, 1]
    ranges = [f"its range {lo:g}..{hi:g} deg" for lo, hi in calibration.limits_deg]
    out = _violations(
        (servo_deg < low) | (servo_deg > high), servo_deg, trajectory, calibration, "deg", ranges
    )
    ticks = calibration.ticks(trajectory.angles_rad)
    top = calibration.servo.ticks - 1
    out += _violations(
        (ticks < 0) | (ticks > top),
        ticks.astype(float),
        trajectory,
        calibration,
        "ticks",
        [f"the goal positions 0..{top}"] * 18,
    )
    speed = np.degrees(trajectory.speeds_rad_s())
    cap = calibration.servo.speed_limit_deg_s
    out += _violations(
        speed > cap * (1 + 1e-9),
        speed,
        trajectory,
        calibration,
        "deg/s",
        [f"the speed limit {cap:.0f} deg/s"] * 18,
    )
    return sorted(out, key=lambda v: (v.time_s, v.joint))


def clip(
    trajectory: ServoTrajectory, calibration: Calibration
) -> tuple[ServoTrajectory, list[int]]:
    """The trajectory with every frame inside the limits, and the frames that changed.

    Angles are clipped to the joint ranges (and to the goal positions), then
    each move is shortened to what the speed limit allows in one frame.
    """
    low = calibration.model_rad(calibration.limits_deg[:, 0])
    high = calibration.model_rad(calibration.limits_deg[:, 1])
    lo, hi = np.minimum(low, high), np.maximum(low, high)
    ends = calibration.angles_rad(
        np.stack([np.zeros(18), np.full(18, calibration.servo.ticks - 1)])
    )
    lo = np.maximum(lo, ends.min(axis=0))
    hi = np.minimum(hi, ends.max(axis=0))
    angles = np.clip(trajectory.angles_rad, lo, hi)
    step = np.radians(calibration.servo.speed_limit_deg_s) / trajectory.rate_hz
    for f in range(1, len(angles)):
        move = angles[f] - angles[f - 1]
        too_fast = np.abs(move) > step
        angles[f, too_fast] = angles[f - 1, too_fast] + np.sign(move[too_fast]) * step
    changed = np.flatnonzero(np.any(angles != trajectory.angles_rad, axis=1))
    return dataclasses.replace(trajectory, angles_rad=angles), [int(f) for f in changed]


@dataclass(frozen=True)
class TorqueCheck:
    """The replay's torques against stall and against the continuous-load advice."""

    rows: list[dict[str, object]]
    stalled: list[str]
    """Sentences for servos held at stall longer than ``max_stall_s``: refused."""
    over_continuous: list[str]
    """Joints whose RMS torque is over the continuous-load advice: a warning."""


def torque_check(replayed: Replay, calibration: Calibration) -> TorqueCheck:
    """Judge the replay's torques: stall held too long refuses, RMS over advice warns."""
    servo = calibration.servo
    rows = replayed.torque_rows(servo.stall_torque_nm, servo.continuous_torque_nm)
    stalled, over = [], []
    for j, row in enumerate(rows):
        row["servo_id"] = int(calibration.ids[j])
        if replayed.longest_stall_s[j] > servo.max_stall_s:
            stalled.append(
                f"{row['joint']} (servo {row['servo_id']}) is held at its stall torque "
                f"{servo.stall_torque_nm:g} N·m for {replayed.longest_stall_s[j]:.2f} s "
                f"(more than servo.max_stall_s, {servo.max_stall_s:g} s): it cannot follow "
                "the gait"
            )
        if replayed.rms_torque_nm[j] > servo.continuous_torque_nm:
            over.append(str(row["joint"]))
    return TorqueCheck(rows, stalled, over)
