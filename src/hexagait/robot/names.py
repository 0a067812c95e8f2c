"""Names of the MuJoCo model's bodies, joints, sites, sensors and cameras, in one place."""

from __future__ import annotations

from hexagait.robot.legs import LEGS

TORSO = "torso"
ROOT_JOINT = "root"
FLOOR = "floor"
TERRAIN = "terrain"
"""The heightfield of a terrain other than flat (asset, material and geom)."""
PLATFORM = "platform"
"""The start platform of a terrain other than flat."""
TRACK_CAMERA = "track"
HOME_KEYFRAME = "home"
BELLY_SITE = "belly"
BELLY_TOUCH = "belly_touch"
LEG_PARTS: tuple[str, ...] = ("coxa", "femur", "tibia")


def joint(leg: str, part: str) -> str:
    """Joint (and its position actuator) of one leg part, e.g. ``L1_femur``."""
    return f"{leg}_{part}"


def link(leg: str, part: str) -> str:
    """Body of one leg link, e.g. ``L1_femur_link``."""
    return f"{leg}_{part}_link"


def foot_geom(leg: str) -> str:
    """Collision sphere of one foot."""
    return f"{leg}_foot"


def foot_site(leg: str) -> str:
    """Site at the foot centre; the touch sensor's volume."""
    return f"{leg}_foot"


def foot_touch(leg: str) -> str:
    """Touch sensor of one foot."""
    return f"{leg}_touch"


def foot_position(leg: str) -> str:
    """Sensor of one foot centre's position in the torso frame."""
    return f"{leg}_foot_pos"


JOINTS: tuple[str, ...] = tuple(joint(leg, part) for leg in LEGS for part in LEG_PARTS)
"""The 18 leg joints, leg-major: the order of actuators, IK table columns and controls."""


def actuator_force(joint_name: str) -> str:
    """Sensor of the force (torque, N m) a joint's servo applies."""
    return f"{joint_name}_force"


def actuator_velocity(joint_name: str) -> str:
    """Sensor of a joint servo's velocity (rad/s)."""
    return f"{joint_name}_velocity"
