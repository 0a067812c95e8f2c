"""Analytic forward and inverse kinematics of the 3-DOF leg (coxa yaw, femur and tibia pitch).

Joint conventions, shared with the MuJoCo model:

- coxa: yaw about the body's z axis at the mount, 0 along the mount's yaw;
- femur: pitch, positive raises the femur above the horizontal;
- tibia: pitch relative to the femur, positive raises it; 0 is a straight leg,
  the knee-up pose of a standing hexapod has it negative.

All functions take and return arrays with a trailing axis of 3 and broadcast
over leading axes, so whole tables are computed in one call.
"""

from __future__ import annotations

import numpy as np

from hexagait.robot.geometry import HexapodGeometry
from hexagait.robot.legs import LEGS

_REACH_TOLERANCE_M = 1e-12


def leg_index(leg: int | str) -> int:
    """Index of a leg given by name (``"L2"``) or index, with a clear error."""
    if isinstance(leg, str):
        if leg not in LEGS:
            raise ValueError(f"unknown leg {leg!r}; legs are {', '.join(LEGS)}")
        return LEGS.index(leg)
    if not 0 <= int(leg) < len(LEGS):
        raise ValueError(f"leg index {leg} out of range 0..{len(LEGS) - 1}")
    return int(leg)


def joint_ranges_rad(geometry: HexapodGeometry) -> np.ndarray:
    """Joint limits ``[[lo, hi]]`` for coxa, femur, tibia, shape (3, 2)."""
    return np.radians([geometry.coxa_range_deg, geometry.femur_range_deg, geometry.tibia_range_deg])


def _to_leg_frame(geometry: HexapodGeometry, leg: int, points_m: np.ndarray) -> np.ndarray:
    mount = geometry.mount_positions_m()[leg]
    yaw = geometry.mount_yaws_rad()[leg]
    c, s = np.cos(yaw), np.sin(yaw)
    rel = np.asarray(points_m, dtype=float) - mount
    x = c * rel[..., 0] + s * rel[..., 1]
    y = -s * rel[..., 0] + c * rel[..., 1]
    return np.stack([x, y, rel[..., 2]], axis=-1)


def leg_fk(geometry: HexapodGeometry, leg: int | str, angles_rad: np.ndarray) -> np.ndarray:
    """Foot centre in the body frame for joint angles ``(coxa, femur, tibia)``."""
    return joint_positions_m(geometry, leg, angles_rad)[..., -1, :]


def leg_ik(
    geometry: HexapodGeometry, leg: int | str, foot_m: np.ndarray, clip: bool = False
) -> np.ndarray:
    """Joint angles ``(coxa, femur, tibia)`` that put the foot centre at ``foot_m``.

    Takes the knee-up solution. With ``clip``, a target out of reach gets the
    leg stretched toward it and each angle held within its joint's range,
    instead of an error. Raises
    ------
    ValueError
        Naming the leg and the first target that is out of the leg's reach or
        needs a joint beyond its range.
    """
    i = leg_index(leg)
    targets = np.asarray(foot_m, dtype=float)
    local = _to_leg_frame(geometry, i, targets)
    lf, lt = geometry.femur_length_m, geometry.tibia_length_m
    radial = np.hypot(local[..., 0], local[..., 1])
    planar = radial - geometry.coxa_length_m
    reach_sq = planar**2 + local[..., 2] ** 2
    cos_knee = (reach_sq - lf**2 - lt**2) / (2.0 * lf * lt)
    reachable = (np.abs(cos_knee) <= 1.0 + _REACH_TOLERANCE_M) & (radial > 1e-9)
    if not clip and not np.all(reachable):
        _raise_unreachable(i, targets, ~reachable, "outside the leg's reach")
    knee = -np.arccos(np.clip(cos_knee, -1.0, 1.0))
    femur = np.arctan2(local[..., 2], planar) - np.arctan2(
        lt * np.sin(knee), lf + lt * np.cos(knee)
    )
    coxa = np.arctan2(local[..., 1], local[..., 0])
    angles = np.stack([coxa, femur, knee], axis=-1)
    ranges = joint_ranges_rad(geometry)
    if clip:
        return np.clip(angles, ranges[:, 0], ranges[:, 1])
    within = np.all((angles >= ranges[:, 0]) & (angles <= ranges[:, 1]), axis=-1)
    if not np.all(within):
        _raise_unreachable(i, targets, ~within, "beyond the joint ranges")
    return angles


def _raise_unreachable(leg: int, targets: np.ndarray, bad: np.ndarray, why: str) -> None:
    first = targets.reshape(-1, 3)[np.flatnonzero(bad.reshape(-1))[0]]
    point = ", ".join(f"{v:.4f}" for v in first)
    raise ValueError(f"leg {LEGS[leg]} cannot reach ({point}) m in the body frame: {why}")


def joint_positions_m(
    geometry: HexapodGeometry, leg: int | str, angles_rad: np.ndarray
) -> np.ndarray:
    """Coxa, femur and tibia joint origins and the foot centre, body frame, shape (..., 4, 3)."""
    i = leg_index(leg)
    q = np.asarray(angles_rad, dtype=float)
    q1, q2, q3 = q[..., 0], q[..., 1], q[..., 2]
    zero = np.zeros_like(q1)
    radial = np.stack(
        [
            zero,
            zero + geometry.coxa_length_m,
            geometry.coxa_length_m + geometry.femur_length_m * np.cos(q2),
            geometry.coxa_length_m
            + geometry.femur_length_m * np.cos(q2)
            + geometry.tibia_length_m * np.cos(q2 + q3),
        ],
        axis=-1,
    )
    z = np.stack(
        [
            zero,
            zero,
            geometry.femur_length_m * np.sin(q2),
            geometry.femur_length_m * np.sin(q2) + geometry.tibia_length_m * np.sin(q2 + q3),
        ],
        axis=-1,
    )
    heading = (geometry.mount_yaws_rad()[i] + q1)[..., None]
    mount = geometry.mount_positions_m()[i]
    return np.stack(
        [mount[0] + radial * np.cos(heading), mount[1] + radial * np.sin(heading), mount[2] + z],
        axis=-1,
    )


def link_centres_m(geometry: HexapodGeometry, leg: int | str, angles_rad: np.ndarray) -> np.ndarray:
    """Mass centres of the coxa, femur and tibia links (their midpoints), shape (..., 3, 3)."""
    joints = joint_positions_m(geometry, leg, angles_rad)
    return 0.5 * (joints[..., :-1, :] + joints[..., 1:, :])
