"""The hexapod's dimensions: the one place where lengths, masses and servo figures live."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Annotated

import numpy as np

from hexagait.fields import Field, check_fields
from hexagait.robot.legs import LEGS


@dataclass(frozen=True)
class LegMount:
    """Where a leg's coxa joint sits on the body, in the body frame.

    Attributes
    ----------
    x_m, y_m:
        Position of the coxa (yaw) axis; +x is the body's forward direction, +y its left.
    yaw_deg:
        Direction the leg points at its neutral pose, counter-clockwise from +x.
    """

    x_m: float
    y_m: float
    yaw_deg: float


def _phantomx_mounts() -> tuple[LegMount, ...]:
    # Corner legs splay at 45 degrees, middle legs point straight out (the
    # PhantomX AX body plate); order follows LEGS: L1, L2, L3, R1, R2, R3.
    return (
        LegMount(0.120, 0.060, 45.0),
        LegMount(0.000, 0.100, 90.0),
        LegMount(-0.120, 0.060, 135.0),
        LegMount(0.120, -0.060, -45.0),
        LegMount(0.000, -0.100, -90.0),
        LegMount(-0.120, -0.060, -135.0),
    )


Positive = Annotated[float, Field(gt=0.0)]
"""A length, mass or servo figure: MuJoCo needs every one above zero."""


@dataclass(frozen=True)
class HexapodGeometry:
    """Dimensions, masses and servo figures of an 18-DOF servo-driven hexapod.

    The defaults approximate Trossen Robotics' PhantomX AX hexapod, a robot of
    SiWaReL's class: coxa 52 mm, femur 66 mm, tibia 133 mm, about 2 kg, driven by
    18 Robotis Dynamixel AX-12A servos (1.5 N·m stall torque and 59 rpm no-load
    speed at 12 V, 54.6 g each). Body plate and mount positions are rounded from
    the published drawings; link masses split each leg's three servos and
    brackets between its links. Stroke, lift and body height are gait choices:
    the lift clears the feet off the floor even with the body lying on it, so
    that the paper's start state s0 (all legs lifted) is a robot on its belly.

    Every other module derives its numbers from an instance of this class.
    """

    body_length_m: Positive = 0.25
    body_width_m: Positive = 0.15
    body_thickness_m: Positive = 0.04
    body_mass_kg: Positive = 1.04
    mounts: tuple[LegMount, ...] = field(default_factory=_phantomx_mounts)
    coxa_length_m: Positive = 0.052
    femur_length_m: Positive = 0.066
    tibia_length_m: Positive = 0.133
    coxa_mass_kg: Positive = 0.06
    femur_mass_kg: Positive = 0.06
    tibia_mass_kg: Positive = 0.04
    link_radius_m: Positive = 0.008
    foot_radius_m: Positive = 0.01
    foot_friction: Positive = 1.0
    coxa_range_deg: tuple[float, float] = (-75.0, 75.0)
    femur_range_deg: tuple[float, float] = (-90.0, 110.0)
    tibia_range_deg: tuple[float, float] = (-150.0, 30.0)
    servo_stall_torque_nm: Positive = 1.5
    servo_no_load_speed_rad_s: Positive = 59.0 * 2.0 * math.pi / 60.0
    servo_stall_current_a: Positive = 1.5
    servo_supply_v: Positive = 12.0
    servo_kp_nm_per_rad: Positive = 100.0
    servo_armature_kg_m2: Positive = 0.004
    stroke_m: Positive = 0.06
    lift_height_m: Positive = 0.07
    body_height_m: Positive = 0.08
    foot_reach_m: Positive = 0.17

    def __post_init__(self) -> None:
        if len(self.mounts) != len(LEGS):
            raise ValueError(f"expected {len(LEGS)} leg mounts, got {len(self.mounts)}")
        check_fields(self)
        if self.foot_reach_m <= self.coxa_length_m:
            raise ValueError("foot_reach_m must exceed coxa_length_m")

    @property
    def leg_mass_kg(self) -> float:
        """Mass of one leg (coxa, femur and tibia links)."""
        return self.coxa_mass_kg + self.femur_mass_kg + self.tibia_mass_kg

    @property
    def total_mass_kg(self) -> float:
        """Mass of the whole robot."""
        return self.body_mass_kg + len(LEGS) * self.leg_mass_kg

    @property
    def servo_damping_nm_s_per_rad(self) -> float:
        """Joint damping that caps a servo at its no-load speed (a DC motor's back-EMF)."""
        return self.servo_stall_torque_nm / self.servo_no_load_speed_rad_s

    @property
    def servo_torque_constant_nm_per_a(self) -> float:
        """Output torque a servo makes per ampere (stall torque / stall current, its
        gearbox included)."""
        return self.servo_stall_torque_nm / self.servo_stall_current_a

    @property
    def servo_winding_ohm(self) -> float:
        """The motor's resistance: the supply over the stall current."""
        return self.servo_supply_v / self.servo_stall_current_a

    def servo_electrical_power_w(
        self, torque_nm: np.ndarray, velocity_rad_s: np.ndarray
    ) -> np.ndarray:
        """What each servo draws from the supply (W), from its torque and joint velocity.

        The servo model of this class as a DC motor at its output shaft: a torque
        ``tau`` is the stall torque of a drive voltage ``V = R tau / k``, the
        back-EMF is the joint damping's (``b w = k (ke / R) w``), so the current is
        ``I = (tau - b w) / k`` and the power ``V I``: the copper loss ``I^2 R``
        plus the electrical side of the mechanical power. The driver does not
        recover energy: a servo braking draws nothing (power floored at 0). With
        the AX-12A's figures (ROBOTIS e-Manual: 1.5 N·m stall at 12 V and 1.5 A),
        ``k`` = 1.0 N·m/A and ``R`` = 8 ohm: a servo at stall draws 18 W, one at
        its no-load speed 0 W, and holding 0.5 N·m costs 2 W (``(tau / k)^2 R``).
        """
        k, resistance = self.servo_torque_constant_nm_per_a, self.servo_winding_ohm
        current_a = (torque_nm - self.servo_damping_nm_s_per_rad * velocity_rad_s) / k
        return np.maximum(resistance * torque_nm / k * current_a, 0.0)

    def mount_positions_m(self) -> np.ndarray:
        """Coxa axis positions in the body frame, shape (6, 3), at the body's mid-plane."""
        return np.array([[m.x_m, m.y_m, 0.0] for m in self.mounts])

    def mount_yaws_rad(self) -> np.ndarray:
        """Neutral leg directions, shape (6,)."""
        return np.radians([m.yaw_deg for m in self.mounts])

    def neutral_feet_m(self) -> np.ndarray:
        """Foot centres at the neutral point on the ground, body frame, shape (6, 3).

        The body frame's origin is the body's centre, ``body_height_m`` above the
        floor; a foot on the ground has its centre one foot radius above it.
        """
        yaws = self.mount_yaws_rad()
        feet = self.mount_positions_m()
        feet[:, 0] += self.foot_reach_m * np.cos(yaws)
        feet[:, 1] += self.foot_reach_m * np.sin(yaws)
        feet[:, 2] = self.foot_radius_m - self.body_height_m
        return feet


DEFAULT_GEOMETRY = HexapodGeometry()
