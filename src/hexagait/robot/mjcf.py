"""MuJoCo model (MJCF) of the hexapod and its scene, built from the geometry.

The robot and the scene are separate files, as in MuJoCo Menagerie: the scene
includes the robot and adds the floor, light, physics options and the ``home``
keyframe. Only feet and torso collide, and only with the floor (contype /
conaffinity bits), because every extra contact pair costs simulation speed.
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from pathlib import Path

import mujoco
import numpy as np

from hexagait.facts import (
    BELLY_SITE_MARGIN_M,
    CELL_M,
    FLOOR_BELOW_TERRAIN_M,
    HALF_WIDTH_M,
    HOME_STATE,
    PLATFORM_HALF_M,
    PLATFORM_RECESS_M,
    TOUCH_SITE_SCALE,
    X_RANGE_M,
)
from hexagait.outputs import write_folder
from hexagait.robot import names
from hexagait.robot.geometry import DEFAULT_GEOMETRY, HexapodGeometry, LegMount
from hexagait.robot.legs import LEGS
from hexagait.robot.tables import ik_table
from hexagait.terrain import Terrain, cell_centres_m

ROBOT_FILE = "hexapod.xml"
SCENE_FILE = "scene.xml"
MODEL_MANIFEST = "model.json"
"""The file that lists a model folder's files and their sha256 (``hexagait.outputs``)."""
DEFAULT_TIMESTEP_S = 0.005
"""Physics timestep written into the scene (docs/performance.md: why 5 ms)."""

# Collision bits: robot colliders touch the floor and nothing else, the floor only the robot.
_ROBOT_CONTYPE, _ROBOT_CONAFFINITY = 2, 1
_FLOOR_CONTYPE, _FLOOR_CONAFFINITY = 1, 2


def _fmt(*values: float) -> str:
    return " ".join(repr(float(v)) for v in values)


def _range(deg: tuple[float, float]) -> str:
    return _fmt(*np.radians(deg))


def robot_xml(geometry: HexapodGeometry = DEFAULT_GEOMETRY) -> str:
    """MJCF of the robot alone: bodies, joints, actuators and foot touch sensors."""
    root = ET.Element("mujoco", model="hexagait_hexapod")
    ET.SubElement(root, "compiler", angle="radian", autolimits="true")
    _add_defaults(root, geometry)
    torso = _add_torso(ET.SubElement(root, "worldbody"), geometry)
    for leg, mount in zip(LEGS, geometry.mounts, strict=True):
        _add_leg(torso, leg, mount, geometry)
    _add_actuators(root)
    _add_sensors(root)
    ET.indent(root)
    return ET.tostring(root, encoding="unicode") + "\n"


def _add_defaults(root: ET.Element, g: HexapodGeometry) -> None:
    """Add the default classes: the servos' joint and actuator settings, each leg part's
    axis and range, and the colliding foot and torso.

    The bodies then name a class instead of repeating these attributes, so
    that one servo or collider figure of the geometry is written in one place.
    """
    default = ET.SubElement(ET.SubElement(root, "default"), "default", {"class": "hexapod"})
    ET.SubElement(default, "geom", contype="0", conaffinity="0", group="1", rgba="0.25 0.3 0.35 1")
    ET.SubElement(
        default,
        "joint",
        type="hinge",
        damping=_fmt(g.servo_damping_nm_s_per_rad),
        armature=_fmt(g.servo_armature_kg_m2),
    )
    ET.SubElement(
        default,
        "position",
        kp=_fmt(g.servo_kp_nm_per_rad),
        forcerange=_fmt(-g.servo_stall_torque_nm, g.servo_stall_torque_nm),
    )
    axes = {"coxa": "0 0 1", "femur": "0 -1 0", "tibia": "0 -1 0"}
    ranges = {"coxa": g.coxa_range_deg, "femur": g.femur_range_deg, "tibia": g.tibia_range_deg}
    for part in names.LEG_PARTS:
        cls = ET.SubElement(default, "default", {"class": part})
        ET.SubElement(cls, "joint", axis=axes[part], range=_range(ranges[part]))
        ET.SubElement(cls, "position", ctrlrange=_range(ranges[part]))
    collider = {
        "contype": str(_ROBOT_CONTYPE),
        "conaffinity": str(_ROBOT_CONAFFINITY),
        "condim": "3",
        "friction": _fmt(g.foot_friction, 0.005, 0.0001),
    }
    foot = ET.SubElement(default, "default", {"class": "foot"})
    ET.SubElement(
        foot,
        "geom",
        type="sphere",
        size=_fmt(g.foot_radius_m),
        mass="0",
        rgba="0.1 0.1 0.1 1",
        **collider,
    )
    ET.SubElement(foot, "site", type="sphere", size=_fmt(TOUCH_SITE_SCALE * g.foot_radius_m))
    torso_class = ET.SubElement(default, "default", {"class": "torso"})
    ET.SubElement(torso_class, "geom", type="box", rgba="0.8 0.45 0.1 1", **collider)


def _add_torso(world: ET.Element, g: HexapodGeometry) -> ET.Element:
    """Add the free-floating torso with its tracking camera, box and belly touch site;
    return the torso body, which the legs hang from.

    The belly site is the box grown by a margin, so that its touch sensor
    holds the contact points of the belly on the floor.
    """
    torso = ET.SubElement(
        world, "body", name=names.TORSO, pos=_fmt(0, 0, g.body_height_m), childclass="hexapod"
    )
    ET.SubElement(torso, "freejoint", name=names.ROOT_JOINT)
    ET.SubElement(
        torso,
        "camera",
        name=names.TRACK_CAMERA,
        mode="trackcom",
        pos=_fmt(0.0, -0.8, 0.45),
        xyaxes=_fmt(1, 0, 0, 0, 0.49, 0.87),  # looks along +y, 29 deg down
    )
    ET.SubElement(
        torso,
        "geom",
        {"class": "torso"},
        name=names.TORSO,
        size=_fmt(g.body_length_m / 2, g.body_width_m / 2, g.body_thickness_m / 2),
        mass=_fmt(g.body_mass_kg),
    )
    ET.SubElement(
        torso,
        "site",
        name=names.BELLY_SITE,
        type="box",
        size=_fmt(
            g.body_length_m / 2 + BELLY_SITE_MARGIN_M,
            g.body_width_m / 2 + BELLY_SITE_MARGIN_M,
            g.body_thickness_m / 2 + BELLY_SITE_MARGIN_M,
        ),
        rgba="0 0 0 0",
    )
    return torso


def _add_leg(torso: ET.Element, leg: str, mount: LegMount, g: HexapodGeometry) -> None:
    """Add one leg to the torso at its mount: coxa, femur and tibia bodies, each child at
    the end of its parent's link, and the foot's collider and touch site at the tibia's end.
    """
    lengths = {"coxa": g.coxa_length_m, "femur": g.femur_length_m, "tibia": g.tibia_length_m}
    masses = {"coxa": g.coxa_mass_kg, "femur": g.femur_mass_kg, "tibia": g.tibia_mass_kg}
    parent = torso
    pos = _fmt(mount.x_m, mount.y_m, 0.0)
    for part in names.LEG_PARTS:
        attrs = {"name": names.link(leg, part), "pos": pos}
        if part == "coxa":
            attrs["euler"] = _fmt(0, 0, np.radians(mount.yaw_deg))
        parent = ET.SubElement(parent, "body", attrs)
        ET.SubElement(parent, "joint", {"class": part}, name=names.joint(leg, part))
        ET.SubElement(
            parent,
            "geom",
            type="capsule",
            fromto=_fmt(0, 0, 0, lengths[part], 0, 0),
            size=_fmt(g.link_radius_m),
            mass=_fmt(masses[part]),
        )
        pos = _fmt(lengths[part], 0, 0)
    ET.SubElement(parent, "geom", {"class": "foot"}, name=names.foot_geom(leg), pos=pos)
    ET.SubElement(parent, "site", {"class": "foot"}, name=names.foot_site(leg), pos=pos)


def _add_actuators(root: ET.Element) -> None:
    """Add a position servo on every joint, leg by leg, each named after its joint."""
    actuator = ET.SubElement(root, "actuator")
    for leg in LEGS:
        for part in names.LEG_PARTS:
            joint = names.joint(leg, part)
            ET.SubElement(actuator, "position", {"class": part}, name=joint, joint=joint)


def _add_sensors(root: ET.Element) -> None:
    """Add the sensors, read by name (``hexagait.sim.sensing``): foot touch, belly touch,
    foot positions in the torso frame, then each servo's force and velocity (for the work
    it does)."""
    sensor = ET.SubElement(root, "sensor")
    for leg in LEGS:
        ET.SubElement(sensor, "touch", name=names.foot_touch(leg), site=names.foot_site(leg))
    ET.SubElement(sensor, "touch", name=names.BELLY_TOUCH, site=names.BELLY_SITE)
    for leg in LEGS:
        ET.SubElement(
            sensor,
            "framepos",
            name=names.foot_position(leg),
            objtype="site",
            objname=names.foot_site(leg),
            reftype="body",
            refname=names.TORSO,
        )
    for joint in names.JOINTS:
        ET.SubElement(sensor, "actuatorfrc", name=names.actuator_force(joint), actuator=joint)
        ET.SubElement(sensor, "actuatorvel", name=names.actuator_velocity(joint), actuator=joint)


def scene_xml(
    geometry: HexapodGeometry = DEFAULT_GEOMETRY,
    timestep_s: float = DEFAULT_TIMESTEP_S,
    robot_file: str = ROBOT_FILE,
    terrain: Terrain | None = None,
) -> str:
    """MJCF of the scene: includes the robot; floor, light, options, ``home`` keyframe.

    A terrain other than flat is a heightfield (its elevations written into the
    file, so that the scene stands alone) over the floor plane, which drops to
    the heightfield's lowest point (a little below, so that the two never
    show through each other).
    """
    terrain = terrain or Terrain()
    root = ET.Element("mujoco", model="hexagait_scene")
    ET.SubElement(root, "include", file=robot_file)
    ET.SubElement(root, "option", timestep=_fmt(timestep_s), integrator="implicitfast")
    visual = ET.SubElement(root, "visual")
    ET.SubElement(visual, "headlight", diffuse="0.6 0.6 0.6", ambient="0.3 0.3 0.3")
    ET.SubElement(visual, "global", offwidth="1280", offheight="720")
    asset = ET.SubElement(root, "asset")
    ET.SubElement(
        asset,
        "texture",
        name="grid",
        type="2d",
        builtin="checker",
        width="512",
        height="512",
        rgb1="0.62 0.66 0.7",
        rgb2="0.48 0.52 0.56",
    )
    ET.SubElement(asset, "material", name="grid", texture="grid", texrepeat="10 10")
    world = ET.SubElement(root, "worldbody")
    ET.SubElement(world, "light", pos="0 0 3", dir="0 0 -1", directional="true")
    floor = {
        "contype": str(_FLOOR_CONTYPE),
        "conaffinity": str(_FLOOR_CONAFFINITY),
    }
    floor_z = 0.0 if terrain.flat else _add_heightfield(asset, world, terrain, geometry, floor)
    floor_z -= 0.0 if terrain.flat else FLOOR_BELOW_TERRAIN_M
    ET.SubElement(
        world,
        "geom",
        name=names.FLOOR,
        type="plane",
        size="0 0 0.05",
        material="grid",
        **({} if terrain.flat else {"pos": _fmt(0.0, 0.0, floor_z)}),
        **floor,
    )
    home = ik_table(geometry)[HOME_STATE]
    qpos = np.concatenate([[0.0, 0.0, geometry.body_height_m, 1.0, 0.0, 0.0, 0.0], home])
    keyframe = ET.SubElement(root, "keyframe")
    ET.SubElement(keyframe, "key", name=names.HOME_KEYFRAME, qpos=_fmt(*qpos), ctrl=_fmt(*home))
    ET.indent(root)
    return ET.tostring(root, encoding="unicode") + "\n"


def _add_heightfield(
    asset: ET.Element,
    world: ET.Element,
    terrain: Terrain,
    geometry: HexapodGeometry,
    floor: dict[str, str],
) -> float:
    """Add the terrain's heightfield asset and geom, and the start platform; return the
    height of the heightfield's lowest point.

    The platform is a box whose top is the ground at the start, with the
    heightfield a little below it there: a robot at rest on its belly sinks
    about 2 mm deeper into a heightfield than into a plane or a box (MuJoCo's
    heightfield contacts), enough for a lifted foot to touch, so every
    terrain would start the robot in another sensed state than flat ground.
    """
    x, y = cell_centres_m()
    under = np.ix_(np.abs(y) < PLATFORM_HALF_M, np.abs(x) < PLATFORM_HALF_M)
    heights = terrain.heights_m(geometry.body_height_m).copy()
    heights[under] -= PLATFORM_RECESS_M
    ET.SubElement(
        world,
        "geom",
        name=names.PLATFORM,
        type="box",
        size=_fmt(PLATFORM_HALF_M, PLATFORM_HALF_M, PLATFORM_RECESS_M),
        pos=_fmt(0.0, 0.0, -PLATFORM_RECESS_M),
        material="grid",
        **floor,
    )
    low, high = float(heights.min()), float(heights.max())
    span = max(high - low, 1e-6)
    rows, cols = heights.shape
    ET.SubElement(
        asset,
        "hfield",
        name=names.TERRAIN,
        nrow=str(rows),
        ncol=str(cols),
        # MuJoCo's size: x and y half extents, the elevation's range, the base's depth.
        size=_fmt((cols - 1) * CELL_M / 2, HALF_WIDTH_M, span, 0.05),
        # The attribute's first row is the field's +y edge (as an image's top row is).
        elevation=" ".join(f"{v:.5f}" for v in ((heights[::-1] - low) / span).ravel()),
    )
    ET.SubElement(asset, "material", name=names.TERRAIN, rgba="0.55 0.5 0.42 1")
    ET.SubElement(
        world,
        "geom",
        name=names.TERRAIN,
        type="hfield",
        hfield=names.TERRAIN,
        pos=_fmt(X_RANGE_M[0] + (cols - 1) * CELL_M / 2, 0.0, low),
        material=names.TERRAIN,
        **floor,
    )
    return low


def load_model(
    geometry: HexapodGeometry = DEFAULT_GEOMETRY,
    timestep_s: float = DEFAULT_TIMESTEP_S,
    terrain: Terrain | None = None,
) -> mujoco.MjModel:
    """Compile the scene with the robot in memory, no files written."""
    assets = {ROBOT_FILE: robot_xml(geometry).encode()}
    scene = scene_xml(geometry, timestep_s, terrain=terrain)
    return mujoco.MjModel.from_xml_string(scene, assets)


def write_model(
    out_dir: str | os.PathLike[str],
    geometry: HexapodGeometry = DEFAULT_GEOMETRY,
    timestep_s: float = DEFAULT_TIMESTEP_S,
    terrain: Terrain | None = None,
    force: bool = False,
) -> Path:
    """Write ``hexapod.xml``, ``scene.xml`` and ``hexapod.urdf`` into ``out_dir``; return the
    scene's path.

    The folder is written as one unit, with ``model.json`` listing the files
    (``hexagait.outputs``): a reader never sees half a model or a mix of two,
    and a folder holding other files is refused unless ``force``.
    """
    from hexagait.robot.urdf import URDF_FILE, urdf_xml  # urdf reads the compiled model

    texts = {
        ROBOT_FILE: robot_xml(geometry),
        SCENE_FILE: scene_xml(geometry, timestep_s, terrain=terrain),
        URDF_FILE: urdf_xml(geometry),
    }

    def stage(folder: Path) -> dict[str, object]:
        for name, text in texts.items():
            (folder / name).write_text(text, encoding="utf-8")
        return {"written_by": "hexagait model", "files": [*texts, MODEL_MANIFEST]}

    return write_folder(out_dir, stage, MODEL_MANIFEST, force, own=_earlier_model) / SCENE_FILE


def _earlier_model(entry: Path) -> bool:
    """A model file an earlier release wrote (before ``model.json``): hexagait names its
    models, and a user's file of the same name is not one of them."""
    names = (ROBOT_FILE, SCENE_FILE, "hexapod.urdf")
    return entry.name in names and entry.is_file() and b'"hexagait_' in entry.read_bytes()[:400]


def body_inertial(model: mujoco.MjModel, body: str) -> tuple[float, np.ndarray, np.ndarray]:
    """A compiled body's mass (kg), centre of mass (m) and inertia tensor (kg m^2, 3 x 3),
    in the body's frame (MuJoCo keeps the principal inertias and their frame's quaternion)."""
    b = model.body(body)
    rotation = np.empty(9)
    mujoco.mju_quat2Mat(rotation, b.iquat)
    rotation = rotation.reshape(3, 3)
    return float(b.mass[0]), np.array(b.ipos), rotation @ np.diag(b.inertia) @ rotation.T
