"""Foot targets of each leg state: where the states put the feet, in the body frame."""

from __future__ import annotations

import numpy as np

from hexagait.robot.geometry import HexapodGeometry
from hexagait.robot.legs import N_LEG_STATES, LegState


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
