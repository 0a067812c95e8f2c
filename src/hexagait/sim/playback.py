"""Playback at servo speed: a state sequence carried out as fast as the servos allow.

The paper moves each transition in 0.3 s and then holds the pose 0.1 s until
the robot is at rest. A playback drops the hold and runs the moves back to
back, each foot lifted and landed on an arc (``SimConfig.playback``), every
transition as long as the slowest leg move needs with its largest joint at
``servo_margin`` of the servo's no-load speed (the AX-12A: 59 rpm at 12 V).
So every joint stays within that speed, and a transition that lifts or lands
a foot (each of the tripod's) runs its largest joint at it.

The feet swing ``lift_m`` above the ground instead of the geometry's lift,
which is set to clear the floor with the body lying on it (the paper's s0),
not to step over a flat floor. A playback therefore starts standing.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from hexagait.facts import ARC_WAYPOINTS
from hexagait.robot.command import WalkCommand
from hexagait.robot.geometry import HexapodGeometry
from hexagait.robot.tables import transition_table
from hexagait.scenario import Scenario
from hexagait.sim.config import SimConfig

MARGIN_RANGE = (0.1, 1.0)
"""Allowed shares of the no-load speed."""

LIFT_RANGE_M = (0.01, 0.1)
"""Allowed swing heights: a foot radius at least, and no more than the legs reach."""


@dataclass(frozen=True)
class Playback:
    """How fast and how high a playback swings.

    Attributes
    ----------
    servo_margin:
        Share of the servo's no-load speed the largest joint of a move may use.
        0.6 is the fastest (in steps of 0.05) at which the default gait's
        export passes the stall check (no servo held at stall torque for more
        than 0.1 s): the AX-12A's torque falls with its speed, and at 0.7
        the tibia of a stance leg stays at stall for 0.17 s
        (docs/results.md).
    lift_m:
        Height of the foot's swing above the ground (hexapod controllers lift
        3 to 5 cm on flat ground).
    """

    servo_margin: float = 0.6
    lift_m: float = 0.035

    def __post_init__(self) -> None:
        low, high = MARGIN_RANGE
        if not low <= self.servo_margin <= high:
            raise ValueError(f"servo margin must be in [{low}, {high}], got {self.servo_margin}")
        low, high = LIFT_RANGE_M
        if not low <= self.lift_m <= high:
            raise ValueError(f"swing lift must be in [{low}, {high}] m, got {self.lift_m}")

    def servo_speed_rad_s(self, geometry: HexapodGeometry) -> float:
        """The fastest a joint may turn in a playback."""
        return self.servo_margin * geometry.servo_no_load_speed_rad_s

    def scenario(self, scenario: Scenario) -> Scenario:
        """The scenario with the feet swinging ``lift_m`` high."""
        geometry = dataclasses.replace(scenario.geometry, lift_height_m=self.lift_m)
        return dataclasses.replace(scenario, geometry=geometry)

    def move_s(self, scenario: Scenario, commands: Iterable[WalkCommand] = ()) -> float:
        """The time the slowest leg move of the scenario's command and ``commands`` needs
        at the servo speed (a path follower gives every command it may walk)."""
        geometry = self.scenario(scenario).geometry
        joint_path_rad = 0.0
        for command in {scenario.command, *commands}:
            waypoints = transition_table(
                geometry, command, n_waypoints=ARC_WAYPOINTS, swing="arc"
            ).waypoints_rad
            # Along a move the largest joint of each segment sets its time.
            per_move = np.abs(np.diff(waypoints, axis=3)).max(axis=4).sum(axis=3)
            joint_path_rad = max(joint_path_rad, float(per_move.max()))
        return joint_path_rad / self.servo_speed_rad_s(geometry)

    def config(
        self,
        scenario: Scenario,
        base: SimConfig | None = None,
        commands: Iterable[WalkCommand] = (),
    ) -> SimConfig:
        """``base`` (the default SimConfig) timed for the playback: each move on the whole
        physics steps it needs, and no settle."""
        base = base or SimConfig()
        steps = max(1, math.ceil(self.move_s(scenario, commands) / base.timestep_s - 1e-9))
        return dataclasses.replace(
            base, move_s=steps * base.timestep_s, settle_s=0.0, playback=True
        )
