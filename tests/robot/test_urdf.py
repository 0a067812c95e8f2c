import xml.etree.ElementTree as ET

import mujoco
import numpy as np
import pytest

from hexagait.robot import names
from hexagait.robot.geometry import HexapodGeometry
from hexagait.robot.legs import LEGS
from hexagait.robot.mjcf import load_model
from hexagait.robot.urdf import urdf_xml


def _tensor(body) -> np.ndarray:
    rotation = np.empty(9)
    mujoco.mju_quat2Mat(rotation, body.iquat)
    rotation = rotation.reshape(3, 3)
    return rotation @ np.diag(body.inertia) @ rotation.T


@pytest.mark.parametrize("geometry", [HexapodGeometry(), HexapodGeometry(femur_length_m=0.08)])
def test_the_urdf_loads_in_mujoco_as_the_same_robot(geometry):
    urdf = mujoco.MjModel.from_xml_string(urdf_xml(geometry))
    mjcf = load_model(geometry)
    assert urdf.njnt == 18  # the URDF's torso is its root, fixed: no free joint
    for body in [
        names.TORSO,
        *(names.link(leg, p) for leg in LEGS for p in names.LEG_PARTS),
    ]:
        a, b = urdf.body(body), mjcf.body(body)
        if body != names.TORSO:  # link lengths and mount frames
            assert np.allclose(a.pos, b.pos) and np.allclose(a.quat, b.quat)
        assert a.mass[0] == pytest.approx(b.mass[0])
        assert np.allclose(a.ipos, b.ipos)
        assert np.allclose(_tensor(a), _tensor(b))
    for joint in names.JOINTS:
        a, b = urdf.joint(joint), mjcf.joint(joint)
        assert np.allclose(a.axis, b.axis)
        assert np.allclose(a.range, b.range)
        assert urdf.body(a.bodyid[0]).name == mjcf.body(b.bodyid[0]).name
    total = urdf.body_subtreemass[urdf.body(names.TORSO).id]
    assert total == pytest.approx(geometry.total_mass_kg)


def test_the_urdf_carries_the_servo_limits():
    geometry = HexapodGeometry()
    root = ET.fromstring(urdf_xml(geometry).split("\n", 1)[1])
    limits = [joint.find("limit") for joint in root.iter("joint")]
    assert len(limits) == 18
    for limit in limits:
        assert float(limit.get("effort")) == geometry.servo_stall_torque_nm
        assert float(limit.get("velocity")) == pytest.approx(59 * 2 * np.pi / 60)
    feet = [
        c
        for link in root.iter("link")
        for c in link.findall("collision")
        if c.find("geometry/sphere") is not None
    ]
    assert len(feet) == 6
