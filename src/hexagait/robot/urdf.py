"""URDF of the hexapod for ROS users, written from the same geometry as the MJCF.

Links, joint origins, axes and limits come from :class:`HexapodGeometry`;
masses, centres of mass and inertia tensors are read from the compiled MJCF
model (MuJoCo computes them from the geoms), so both descriptions carry the
same inertias (``python -m mujoco.viewer --mjcf=hexapod.urdf`` opens it).
Each joint's ``effort`` and ``velocity`` limits are the servo's stall torque
and no-load speed. The torso is the root link: a ROS
user adds a floating joint (or ``robot_state_publisher``'s odometry) as
their stack requires.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from typing import TYPE_CHECKING

import numpy as np

from hexagait.robot import names
from hexagait.robot.geometry import DEFAULT_GEOMETRY, HexapodGeometry
from hexagait.robot.kinematics import joint_ranges_rad
from hexagait.robot.legs import LEGS
from hexagait.robot.mjcf import body_inertial, load_model

if TYPE_CHECKING:  # the model's type only: robot modules but mjcf do not import MuJoCo
    from mujoco import MjModel

URDF_FILE = "hexapod.urdf"
_AXES = {"coxa": "0 0 1", "femur": "0 -1 0", "tibia": "0 -1 0"}


def _fmt(*values: float) -> str:
    return " ".join(repr(float(v)) for v in values)


def _inertial(link: ET.Element, model: MjModel, body: str) -> None:
    """The body's mass, centre of mass and inertia tensor (in the link frame)."""
    mass_kg, centre_m, tensor = body_inertial(model, body)
    inertial = ET.SubElement(link, "inertial")
    ET.SubElement(inertial, "origin", xyz=_fmt(*centre_m), rpy="0 0 0")
    ET.SubElement(inertial, "mass", value=_fmt(mass_kg))
    ET.SubElement(
        inertial,
        "inertia",
        ixx=_fmt(tensor[0, 0]),
        ixy=_fmt(tensor[0, 1]),
        ixz=_fmt(tensor[0, 2]),
        iyy=_fmt(tensor[1, 1]),
        iyz=_fmt(tensor[1, 2]),
        izz=_fmt(tensor[2, 2]),
    )


def _shape(link: ET.Element, origin: dict[str, str], geometry: tuple[str, dict[str, str]]) -> None:
    for kind in ("visual", "collision"):
        element = ET.SubElement(link, kind)
        ET.SubElement(element, "origin", **origin)
        ET.SubElement(ET.SubElement(element, "geometry"), geometry[0], **geometry[1])


def urdf_xml(geometry: HexapodGeometry = DEFAULT_GEOMETRY) -> str:
    """The robot as URDF: torso, 18 revolute joints with limits, links with inertias, feet."""
    g = geometry
    model = load_model(g)
    robot = ET.Element("robot", name="hexagait_hexapod")
    # MuJoCo reads this (keep the torso a body of its own); ROS's parser skips it.
    ET.SubElement(ET.SubElement(robot, "mujoco"), "compiler", fusestatic="false")
    torso = ET.SubElement(robot, "link", name=names.TORSO)
    _inertial(torso, model, names.TORSO)
    size = _fmt(g.body_length_m, g.body_width_m, g.body_thickness_m)
    _shape(torso, {"xyz": "0 0 0", "rpy": "0 0 0"}, ("box", {"size": size}))
    lengths = {"coxa": g.coxa_length_m, "femur": g.femur_length_m, "tibia": g.tibia_length_m}
    ranges = dict(zip(names.LEG_PARTS, joint_ranges_rad(g), strict=True))
    for leg, mount in zip(LEGS, g.mounts, strict=True):
        parent = names.TORSO
        origin = {
            "xyz": _fmt(mount.x_m, mount.y_m, 0.0),
            "rpy": _fmt(0, 0, np.radians(mount.yaw_deg)),
        }
        for part in names.LEG_PARTS:
            child = names.link(leg, part)
            joint = ET.SubElement(robot, "joint", name=names.joint(leg, part), type="revolute")
            ET.SubElement(joint, "parent", link=parent)
            ET.SubElement(joint, "child", link=child)
            ET.SubElement(joint, "origin", **origin)
            ET.SubElement(joint, "axis", xyz=_AXES[part])
            ET.SubElement(
                joint,
                "limit",
                lower=_fmt(ranges[part][0]),
                upper=_fmt(ranges[part][1]),
                effort=_fmt(g.servo_stall_torque_nm),
                velocity=_fmt(g.servo_no_load_speed_rad_s),
            )
            ET.SubElement(joint, "dynamics", damping=_fmt(g.servo_damping_nm_s_per_rad))
            link = ET.SubElement(robot, "link", name=child)
            _inertial(link, model, child)
            length = lengths[part]
            _shape(
                link,
                {"xyz": _fmt(length / 2, 0, 0), "rpy": _fmt(0, np.pi / 2, 0)},
                ("cylinder", {"radius": _fmt(g.link_radius_m), "length": _fmt(length)}),
            )
            parent = child
            origin = {"xyz": _fmt(length, 0, 0), "rpy": "0 0 0"}
        foot = ET.SubElement(link, "collision", name=names.foot_geom(leg))
        ET.SubElement(foot, "origin", xyz=_fmt(lengths["tibia"], 0, 0), rpy="0 0 0")
        ET.SubElement(ET.SubElement(foot, "geometry"), "sphere", radius=_fmt(g.foot_radius_m))
    ET.indent(robot)
    return '<?xml version="1.0"?>\n' + ET.tostring(robot, encoding="unicode") + "\n"
