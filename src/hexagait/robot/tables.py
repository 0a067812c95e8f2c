"""The IK table and the transition table: all kinematics solved once, before learning.

The IK table holds the 18 joint angles of every robot state. The transition
table holds, for each leg and each of the 9 (from, to) leg-state pairs, joint
waypoints along a Cartesian foot path, so that the simulator only looks angles
up. The paper's paths are straight lines (``swing="line"``); playback at servo
speed lifts and lands a foot on a quarter ellipse (``swing="arc"``): off the
ground straight up, level at the top, down onto the ground straight. A
BACK->FRONT move on the ground drags the foot forward; it is kept as it is:
which moves are useful is for the learner to find out.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from hexagait.facts import DEFAULT_WAYPOINTS
from hexagait.robot.codec import N_STATES, state_legs_table
from hexagait.robot.command import FORWARD, WalkCommand
from hexagait.robot.footholds import foot_targets_m, leg_state_angles_rad
from hexagait.robot.geometry import DEFAULT_GEOMETRY, HexapodGeometry
from hexagait.robot.kinematics import leg_ik
from hexagait.robot.legs import N_LEG_STATES, N_LEGS, LegState

SWINGS = ("line", "arc")
"""Foot paths of a leg move: straight (the paper's), or a swing arc (playback)."""


@functools.lru_cache(maxsize=64)
def ik_table(
    geometry: HexapodGeometry = DEFAULT_GEOMETRY, command: WalkCommand = FORWARD
) -> np.ndarray:
    """Joint angles of every robot state, shape (729, 18), columns in ``names.JOINTS`` order."""
    per_leg = leg_state_angles_rad(geometry, command)
    legs = state_legs_table()
    table = per_leg[np.arange(N_LEGS)[None, :], legs].reshape(N_STATES, N_LEGS * 3)
    table.setflags(write=False)
    return table


@dataclass(frozen=True)
class TransitionTable:
    """Joint waypoints of every leg move.

    Attributes
    ----------
    waypoints_rad:
        Shape (6, 3, 3, W, 3): ``[leg, from_state, to_state, waypoint, joint]``;
        waypoint 0 is the from-state's pose and W-1 the to-state's.
    """

    waypoints_rad: np.ndarray

    @property
    def n_waypoints(self) -> int:
        """Waypoints per move, W."""
        return self.waypoints_rad.shape[3]


@functools.lru_cache(maxsize=64)
def transition_table(
    geometry: HexapodGeometry = DEFAULT_GEOMETRY,
    command: WalkCommand = FORWARD,
    n_waypoints: int = DEFAULT_WAYPOINTS,
    to_command: WalkCommand | None = None,
    swing: str = "line",
) -> TransitionTable:
    """Waypoints for all 6 x 9 leg moves along the ``swing``'s foot paths (IK at each
    waypoint).

    With ``to_command``, the moves start at ``command``'s footholds and end at
    ``to_command``'s: how the robot changes the way it walks.
    """
    if n_waypoints < 2:
        raise ValueError(f"a move needs at least 2 waypoints, got {n_waypoints}")
    if swing not in SWINGS:
        raise ValueError(f"unknown swing {swing!r}; one of {', '.join(SWINGS)}")
    start = foot_targets_m(geometry, command)  # (6, 3, 3)
    end = start if to_command is None else foot_targets_m(geometry, to_command)
    fraction = np.linspace(0.0, 1.0, n_waypoints)
    waypoints = np.empty((N_LEGS, N_LEG_STATES, N_LEG_STATES, n_waypoints, 3))
    for leg in range(N_LEGS):
        for src in range(N_LEG_STATES):
            for dst in range(N_LEG_STATES):
                share = _path_shares(src, dst, fraction, swing)
                path = start[leg, src] + share * (end[leg, dst] - start[leg, src])
                waypoints[leg, src, dst] = leg_ik(geometry, leg, path)
    waypoints.setflags(write=False)
    return TransitionTable(waypoints)


def _path_shares(src: int, dst: int, fraction: np.ndarray, swing: str) -> np.ndarray:
    """Share of the move done at each waypoint, (W, 3) for x, y and z.

    A line does every axis alike. An arc lifting a foot rises first and moves
    across late (``z`` along a sine, ``x, y`` along one minus a cosine), and
    one landing a foot the other way round: a foot swung from the ground,
    through LIFTED, to the ground draws half an ellipse, smooth at the top.
    """
    shares = np.repeat(fraction[:, None], 3, axis=1)
    lifts, lands = dst == LegState.LIFTED, src == LegState.LIFTED
    if swing == "line" or lifts == lands:  # on the ground, or staying up
        return shares
    quarter = 0.5 * np.pi * fraction
    fast, slow = np.sin(quarter), 1.0 - np.cos(quarter)
    shares[:, :2] = (slow if lifts else fast)[:, None]
    shares[:, 2] = fast if lifts else slow
    return shares
