"""Foot targets of each leg state, in the body frame, and the joint angles that reach them.

The walking command (``robot.command``) sets the direction of each leg's
stroke; the stroke's length is the geometry's times the command's stride,
shortened for every leg alike where a command would carry a foot out of its
reach or past a joint limit.
"""

from __future__ import annotations

import functools

import numpy as np

from hexagait.facts import FOOTHOLD_SHARES
from hexagait.robot.command import FORWARD, WalkCommand, stroke_vectors
from hexagait.robot.geometry import DEFAULT_GEOMETRY, HexapodGeometry
from hexagait.robot.kinematics import leg_ik
from hexagait.robot.legs import N_LEG_STATES, N_LEGS, LegState

_SCALE_STEPS = 40  # bisection steps of the stroke's workspace scale


def _targets(geometry: HexapodGeometry, strokes_m: np.ndarray) -> np.ndarray:
    neutral = geometry.neutral_feet_m()
    targets = np.repeat(neutral[:, None, :], N_LEG_STATES, axis=1)
    targets[:, LegState.FRONT, :2] += 0.5 * strokes_m
    targets[:, LegState.BACK, :2] -= 0.5 * strokes_m
    targets[:, LegState.LIFTED, 2] += geometry.lift_height_m
    return targets


def _reachable(geometry: HexapodGeometry, targets: np.ndarray) -> bool:
    try:
        for leg in range(N_LEGS):
            leg_ik(geometry, leg, targets[leg])
    except ValueError:
        return False
    return True


@functools.lru_cache(maxsize=64)
def stroke_scale(geometry: HexapodGeometry, command: WalkCommand = FORWARD) -> float:
    """Share of the geometry's stroke that the command's footholds keep, in (0, 1].

    1 where every FRONT and BACK foothold is reachable; otherwise the largest
    share that is, found by bisection.
    """
    vectors = geometry.stroke_m * stroke_vectors(geometry, command)
    if _reachable(geometry, _targets(geometry, vectors)):
        return 1.0
    low, high = 0.0, 1.0
    for _ in range(_SCALE_STEPS):
        middle = 0.5 * (low + high)
        low, high = (
            (middle, high)
            if _reachable(geometry, _targets(geometry, middle * vectors))
            else (low, middle)
        )
    if low == 0.0:
        raise ValueError(f"no stroke of command {command} is within the legs' reach")
    return low


def foot_targets_m(geometry: HexapodGeometry, command: WalkCommand = FORWARD) -> np.ndarray:
    """Foot centre of every leg in every leg state, body frame, shape (6, 3, 3).

    Indexed ``[leg, leg_state, xyz]``. FRONT and BACK are on the ground at plus
    and minus half the stroke from the neutral point along the leg's stroke
    vector (the body's x axis for the forward command); LIFTED is the neutral
    point raised by the lift height.
    """
    full = command.strided(1.0)  # a shorter stride is within reach where the full one is
    scale = stroke_scale(geometry, full) * command.stride
    return _targets(geometry, scale * geometry.stroke_m * stroke_vectors(geometry, full))


@functools.lru_cache(maxsize=64)
def candidate_footholds_m(geometry: HexapodGeometry, command: WalkCommand = FORWARD) -> np.ndarray:
    """Every foothold a leg may land on in each leg state, body frame, read-only, shape
    (6, 3, K, 3): ``[leg, leg_state, choice, xyz]``, the choices of
    :data:`FOOTHOLD_SHARES` along the leg's stroke (BACK to FRONT); a LIFTED leg's
    choices are all its lifted point."""
    targets = foot_targets_m(geometry, command)
    stroke = targets[:, LegState.FRONT] - targets[:, LegState.BACK]  # (6, 3), z is 0
    shares = np.array(FOOTHOLD_SHARES)
    candidates = np.repeat(targets[:, :, None, :], len(shares), axis=2)
    for state in (LegState.FRONT, LegState.BACK):
        candidates[:, state] += shares[None, :, None] * stroke[:, None, :]
    candidates.setflags(write=False)
    return candidates


@functools.lru_cache(maxsize=64)
def leg_state_angles_rad(
    geometry: HexapodGeometry = DEFAULT_GEOMETRY, command: WalkCommand = FORWARD
) -> np.ndarray:
    """Joint angles of each leg in each leg state, shape (6, 3, 3): ``[leg, leg_state, joint]``."""
    targets = foot_targets_m(geometry, command)
    angles = np.stack([leg_ik(geometry, leg, targets[leg]) for leg in range(N_LEGS)])
    angles.setflags(write=False)
    return angles


def stance_feet_move_m(
    from_targets: np.ndarray, to_targets: np.ndarray, src: np.ndarray, dst: np.ndarray
) -> np.ndarray:
    """The mean move, in the body frame, of the feet that stand through a transition (on the
    ground before and after), shape (N, 3); the body moves against it (0 with no such foot).

    ``from_targets`` and ``to_targets`` (N, 6, 3, 3) are :func:`foot_targets_m` of the
    footholds the transition starts on and ends on; ``src`` and ``dst`` (N, 6) the leg
    states either side. Feet that do not slip stay where they are in the world, so this
    foresees the body's move without the physics.
    """
    rows, columns = np.arange(len(src))[:, None], np.arange(N_LEGS)[None, :]
    stance = (src != LegState.LIFTED) & (dst != LegState.LIFTED)
    moved = to_targets[rows, columns, dst] - from_targets[rows, columns, src]  # (N, 6, 3)
    return (moved * stance[..., None]).sum(axis=1) / np.maximum(stance.sum(axis=1), 1)[:, None]
