"""Foot targets of each leg state, in the body frame, and the joint angles that reach them."""

from __future__ import annotations

import functools

import numpy as np

from hexagait.robot.geometry import DEFAULT_GEOMETRY, HexapodGeometry
from hexagait.robot.kinematics import leg_ik
from hexagait.robot.legs import N_LEG_STATES, N_LEGS, LegState


def foot_targets_m(geometry: HexapodGeometry) -> np.ndarray:
    """Foot centre of every leg in every leg state, body frame, shape (6, 3, 3).

    Indexed ``[leg, leg_state, xyz]``. FRONT and BACK are on the ground at plus
    and minus half the stroke from the neutral point along the body's x axis;
    LIFTED is the neutral point raised by the lift height.
    """
    neutral = geometry.neutral_feet_m()
    targets = np.repeat(neutral[:, None, :], N_LEG_STATES, axis=1)
    targets[:, LegState.FRONT, 0] += 0.5 * geometry.stroke_m
    targets[:, LegState.BACK, 0] -= 0.5 * geometry.stroke_m
    targets[:, LegState.LIFTED, 2] += geometry.lift_height_m
    return targets


@functools.cache
def leg_state_angles_rad(geometry: HexapodGeometry = DEFAULT_GEOMETRY) -> np.ndarray:
    """Joint angles of each leg in each leg state, shape (6, 3, 3): ``[leg, leg_state, joint]``."""
    targets = foot_targets_m(geometry)
    angles = np.stack([leg_ik(geometry, leg, targets[leg]) for leg in range(N_LEGS)])
    angles.setflags(write=False)
    return angles
