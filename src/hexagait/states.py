"""Robot states: the paper's Eq. 1 codec, stance sets, support polygons and stability margins.

A robot state is one of 3^6 = 729 integers, S = sum_{i=1..6} s_i * 3^(6-i), with
the legs in :data:`LEGS` order (L1 the most significant digit) and each digit a
:class:`LegState`. State 0 (all legs lifted) is the paper's start state s0.

Worked example: L1..L3 = FRONT, BACK, FRONT and R1..R3 = BACK, FRONT, BACK give
digits 1 2 1 2 1 2, so S = 1*243 + 2*81 + 1*27 + 2*9 + 1*3 + 2 = 455 ("FBFBFB").
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from hexagait.robot.footholds import foot_targets_m, leg_state_angles_rad
from hexagait.robot.geometry import DEFAULT_GEOMETRY, HexapodGeometry
from hexagait.robot.kinematics import link_centres_m
from hexagait.robot.legs import LEGS, N_LEG_STATES, N_LEGS, LegState

__all__ = [
    "LEGS",
    "N_STATES",
    "LegState",
    "StateInfo",
    "center_of_mass_m",
    "decode",
    "encode",
    "parse_state",
    "stability_margin",
    "stability_margins",
    "stance_legs",
    "state_info",
    "state_legs_table",
    "state_string",
    "support_polygon",
]

N_STATES = N_LEG_STATES**N_LEGS
"""Number of robot states, 729."""

_MIN_POLYGON_AREA_M2 = 1e-10  # below this the stance feet are collinear: no support

DIGIT_WEIGHTS = N_LEG_STATES ** np.arange(N_LEGS - 1, -1, -1)
"""Place value of each leg's digit in Eq. 1: 243, 81, 27, 9, 3, 1."""


def _check_index(index: int) -> int:
    index = int(index)
    if not 0 <= index < N_STATES:
        raise ValueError(f"state {index} is out of range 0..{N_STATES - 1}")
    return index


def encode(legs: Sequence[int | LegState]) -> int:
    """Robot state index of six leg states, by Eq. 1."""
    if len(legs) != N_LEGS:
        raise ValueError(f"a robot state has {N_LEGS} leg states, got {len(legs)}")
    digits = [int(s) for s in legs]
    if any(not 0 <= d < N_LEG_STATES for d in digits):
        raise ValueError(f"leg states must be 0, 1 or 2, got {digits}")
    return int(np.dot(digits, DIGIT_WEIGHTS))


def decode(index: int) -> tuple[LegState, ...]:
    """Six leg states of a robot state index, in :data:`LEGS` order."""
    row = state_legs_table()[_check_index(index)]
    return tuple(LegState(int(d)) for d in row)


@functools.cache
def state_legs_table() -> np.ndarray:
    """Leg states of every robot state, shape (729, 6), dtype int8; row S is decode(S)."""
    index = np.arange(N_STATES)
    table = (index[:, None] // DIGIT_WEIGHTS[None, :]) % N_LEG_STATES
    table = table.astype(np.int8)
    table.setflags(write=False)
    return table


def state_string(index: int) -> str:
    """Compact name of a state, one letter a leg (L, F, B) in :data:`LEGS` order."""
    return "".join(s.letter for s in decode(index))


def parse_state(text: str) -> int:
    """State index from an integer string (``"455"``) or leg letters (``"FBFBFB"``)."""
    text = text.strip()
    if text.isdigit():
        return _check_index(int(text))
    letters = {s.letter: s for s in LegState}
    upper = text.upper()
    if len(upper) != N_LEGS or any(ch not in letters for ch in upper):
        raise ValueError(
            f"state {text!r} is neither an index 0..{N_STATES - 1} nor six letters of L, F, B"
        )
    return encode([letters[ch] for ch in upper])


def stance_legs(index: int) -> tuple[str, ...]:
    """Names of the legs on the ground (FRONT or BACK) in a state."""
    return tuple(name for name, s in zip(LEGS, decode(index), strict=True) if s != LegState.LIFTED)


@functools.cache
def _leg_pose_link_centres(geometry: HexapodGeometry) -> np.ndarray:
    """Link mass centres of each leg in each leg state, shape (6, 3 states, 3 links, 3)."""
    angles = leg_state_angles_rad(geometry)
    return np.stack([link_centres_m(geometry, leg, angles[leg]) for leg in range(N_LEGS)])


def center_of_mass_m(index: int, geometry: HexapodGeometry = DEFAULT_GEOMETRY) -> np.ndarray:
    """Whole-robot centre of mass in the body frame for a state's leg poses, shape (3,)."""
    centres = _leg_pose_link_centres(geometry)
    masses = np.array([geometry.coxa_mass_kg, geometry.femur_mass_kg, geometry.tibia_mass_kg])
    legs = state_legs_table()[_check_index(index)]
    leg_moment = np.einsum("lkc,k->c", centres[np.arange(N_LEGS), legs], masses)
    return leg_moment / geometry.total_mass_kg


def support_polygon(index: int, geometry: HexapodGeometry = DEFAULT_GEOMETRY) -> np.ndarray:
    """Ground projection of the stance feet, body frame, shape (k, 2).

    With three or more stance feet and a non-degenerate hull, the convex hull's
    vertices in counter-clockwise order; otherwise the stance feet as they are.
    """
    legs = state_legs_table()[_check_index(index)]
    stance = np.flatnonzero(legs != LegState.LIFTED)
    feet = foot_targets_m(geometry)[stance, legs[stance], :2]
    if len(feet) < 3:
        return feet
    try:
        hull = ConvexHull(feet)
    except QhullError:
        return feet
    return feet[hull.vertices]  # scipy returns 2-D hull vertices counter-clockwise


def stability_margin(index: int, geometry: HexapodGeometry = DEFAULT_GEOMETRY) -> float:
    """Static stability margin (McGhee and Frank, 1968), metres.

    The distance from the centre of mass's ground projection to the nearest
    edge of the support polygon, negative when it lies outside. A state with
    fewer than three stance feet (or collinear ones) has no support polygon:
    its margin is ``-inf``.
    """
    polygon = support_polygon(index, geometry)
    if len(polygon) < 3:
        return float("-inf")
    com = center_of_mass_m(index, geometry)[:2]
    starts, ends = polygon, np.roll(polygon, -1, axis=0)
    if _cross(starts, ends).sum() <= _MIN_POLYGON_AREA_M2 * 2.0:
        return float("-inf")
    edges = ends - starts
    rel = com - starts
    t = np.clip(np.einsum("ij,ij->i", rel, edges) / np.einsum("ij,ij->i", edges, edges), 0.0, 1.0)
    distance = np.min(np.linalg.norm(rel - t[:, None] * edges, axis=1))
    inside = np.all(_cross(edges, rel) >= 0.0)
    return float(distance if inside else -distance)


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """z component of the cross product of 2-D vectors (np.cross no longer takes 2-D)."""
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


@dataclass(frozen=True)
class StateInfo:
    """One row of the state table."""

    index: int
    legs: str
    stance: tuple[str, ...]
    stability_margin_m: float


def state_info(index: int, geometry: HexapodGeometry = DEFAULT_GEOMETRY) -> StateInfo:
    """Legs, stance set and stability margin of one state."""
    return StateInfo(
        index=_check_index(index),
        legs=state_string(index),
        stance=stance_legs(index),
        stability_margin_m=stability_margin(index, geometry),
    )


@functools.cache
def stability_margins(geometry: HexapodGeometry = DEFAULT_GEOMETRY) -> np.ndarray:
    """Stability margin of every state, shape (729,), read-only."""
    margins = np.array([stability_margin(s, geometry) for s in range(N_STATES)])
    margins.setflags(write=False)
    return margins
