"""Statics of a robot state: centre of mass, support polygon, stability margin."""

from __future__ import annotations

import functools

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from hexagait.robot.codec import N_STATES, check_index, state_legs_table
from hexagait.robot.command import FORWARD, WalkCommand
from hexagait.robot.footholds import foot_targets_m, leg_state_angles_rad
from hexagait.robot.geometry import DEFAULT_GEOMETRY, HexapodGeometry
from hexagait.robot.kinematics import link_centres_m
from hexagait.robot.legs import N_LEGS, LegState

_MIN_POLYGON_AREA_M2 = 1e-10  # below this the stance feet are collinear: no support


@functools.lru_cache(maxsize=64)
def _leg_pose_link_centres(geometry: HexapodGeometry, command: WalkCommand) -> np.ndarray:
    """Link mass centres of each leg in each leg state, shape (6, 3 states, 3 links, 3)."""
    angles = leg_state_angles_rad(geometry, command)
    return np.stack([link_centres_m(geometry, leg, angles[leg]) for leg in range(N_LEGS)])


def center_of_mass_m(
    index: int, geometry: HexapodGeometry = DEFAULT_GEOMETRY, command: WalkCommand = FORWARD
) -> np.ndarray:
    """Whole-robot centre of mass in the body frame for a state's leg poses, shape (3,)."""
    centres = _leg_pose_link_centres(geometry, command)
    masses = np.array([geometry.coxa_mass_kg, geometry.femur_mass_kg, geometry.tibia_mass_kg])
    legs = state_legs_table()[check_index(index)]
    leg_moment = np.einsum("lkc,k->c", centres[np.arange(N_LEGS), legs], masses)
    return leg_moment / geometry.total_mass_kg


def support_polygon(
    index: int, geometry: HexapodGeometry = DEFAULT_GEOMETRY, command: WalkCommand = FORWARD
) -> np.ndarray:
    """Ground projection of the stance feet, body frame, shape (k, 2).

    With three or more stance feet and a non-degenerate hull, the convex hull's
    vertices in counter-clockwise order; otherwise the stance feet as they are.
    """
    legs = state_legs_table()[check_index(index)]
    stance = np.flatnonzero(legs != LegState.LIFTED)
    feet = foot_targets_m(geometry, command)[stance, legs[stance], :2]
    if len(feet) < 3:
        return feet
    try:
        hull = ConvexHull(feet)
    except QhullError:
        return feet
    return feet[hull.vertices]  # scipy returns 2-D hull vertices counter-clockwise


def stability_margin(
    index: int, geometry: HexapodGeometry = DEFAULT_GEOMETRY, command: WalkCommand = FORWARD
) -> float:
    """Static stability margin (McGhee and Frank, 1968), metres.

    The distance from the centre of mass's ground projection to the nearest
    edge of the support polygon, negative when it lies outside. A state with
    fewer than three stance feet (or collinear ones) has no support polygon:
    its margin is ``-inf``.
    """
    polygon = support_polygon(index, geometry, command)
    if len(polygon) < 3:
        return float("-inf")
    com = center_of_mass_m(index, geometry, command)[:2]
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


@functools.lru_cache(maxsize=64)
def stability_margins(
    geometry: HexapodGeometry = DEFAULT_GEOMETRY, command: WalkCommand = FORWARD
) -> np.ndarray:
    """Stability margin of every state, shape (729,), read-only."""
    margins = np.array([stability_margin(s, geometry, command) for s in range(N_STATES)])
    margins.setflags(write=False)
    return margins
