import mujoco
import numpy as np
import pytest

from hexagait.facts import HOME_STATE
from hexagait.robot import names
from hexagait.robot.geometry import DEFAULT_GEOMETRY as G
from hexagait.robot.kinematics import leg_fk
from hexagait.robot.legs import LEGS
from hexagait.robot.mjcf import load_model, write_model
from hexagait.robot.tables import ik_table


@pytest.fixture(scope="module")
def model():
    return load_model()


def test_written_xml_loads_in_stock_mujoco(tmp_path):
    scene = write_model(tmp_path)
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "hexapod.urdf",
        "hexapod.xml",
        "model.json",
        "scene.xml",
    ]
    loaded = mujoco.MjModel.from_xml_path(str(scene))
    assert loaded.nu == 18
    robot_only = mujoco.MjModel.from_xml_path(str(tmp_path / "hexapod.xml"))
    assert robot_only.nu == 18 and robot_only.ngeom == loaded.ngeom - 1  # no floor
    urdf = mujoco.MjModel.from_xml_path(str(tmp_path / "hexapod.urdf"))
    assert urdf.njnt == 18


def test_a_model_folder_holding_other_files_is_refused_unless_forced(tmp_path):
    write_model(tmp_path)
    write_model(tmp_path)  # its own files: written again
    mine = tmp_path / "notes.txt"
    mine.write_text("mine")
    (tmp_path / "scene.xml").write_text("<mujoco/>")  # a user's edit
    before = {p.name: p.read_bytes() for p in tmp_path.iterdir()}
    with pytest.raises(ValueError, match=r"notes\.txt, scene\.xml \(edited\)"):
        write_model(tmp_path)
    assert {p.name: p.read_bytes() for p in tmp_path.iterdir()} == before
    write_model(tmp_path, force=True)
    assert mine.read_text() == "mine"  # kept beside the new model
    assert mujoco.MjModel.from_xml_path(str(tmp_path / "scene.xml")).nu == 18


def test_model_has_actuators_foot_sites_and_touch_sensors(model):
    assert model.nu == 18
    assert [model.actuator(i).name for i in range(model.nu)] == list(names.JOINTS)
    for leg in LEGS:
        assert model.site(names.foot_site(leg)).id >= 0
        sensor = model.sensor(names.foot_touch(leg))
        assert sensor.type[0] == mujoco.mjtSensor.mjSENS_TOUCH
        assert model.sensor(names.foot_position(leg)).type[0] == mujoco.mjtSensor.mjSENS_FRAMEPOS
    assert model.sensor(names.BELLY_TOUCH).type[0] == mujoco.mjtSensor.mjSENS_TOUCH
    assert model.nsite == 7
    assert model.nsensor == 13 + 2 * 18  # touch 7, foot positions 6; servo force and velocity
    assert sum(model.body_mass) == pytest.approx(G.total_mass_kg)


def test_actuator_force_limits_come_from_the_servo(model):
    np.testing.assert_allclose(model.actuator_forcerange, [[-1.5, 1.5]] * 18)
    assert np.all(model.actuator_forcelimited)


def test_only_feet_and_torso_collide_and_only_with_the_floor(model):
    colliders = set()
    for g1 in range(model.ngeom):
        for g2 in range(g1 + 1, model.ngeom):
            t1, a1 = model.geom_contype[g1], model.geom_conaffinity[g1]
            t2, a2 = model.geom_contype[g2], model.geom_conaffinity[g2]
            if (t1 & a2) or (t2 & a1):
                colliders.add(frozenset((model.geom(g1).name, model.geom(g2).name)))
    expected = {frozenset((names.FLOOR, names.foot_geom(leg))) for leg in LEGS}
    expected.add(frozenset((names.FLOOR, names.TORSO)))
    assert colliders == expected


def test_foot_position_sensors_read_the_torso_frame(model):
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    mujoco.mj_forward(model, data)
    for i, leg in enumerate(LEGS):
        angles = data.qpos[7 + 3 * i : 10 + 3 * i]
        np.testing.assert_allclose(
            data.sensor(names.foot_position(leg)).data, leg_fk(G, leg, angles), atol=1e-9
        )


def test_model_joints_follow_the_kinematics(model):
    data = mujoco.MjData(model)
    rng = np.random.default_rng(0)
    data.qpos[7:] = rng.uniform(-0.6, 0.6, 18)
    mujoco.mj_kinematics(model, data)
    body = data.xpos[model.body(names.TORSO).id]
    for i, leg in enumerate(LEGS):
        site = data.site_xpos[model.site(names.foot_site(leg)).id]
        np.testing.assert_allclose(
            site - body, leg_fk(G, leg, data.qpos[7 + 3 * i : 10 + 3 * i]), atol=1e-9
        )


def test_home_keyframe_stands_in_the_tripod_state(model):
    key = model.key(names.HOME_KEYFRAME)
    np.testing.assert_allclose(key.ctrl, ik_table()[HOME_STATE])
    assert key.qpos[2] == pytest.approx(G.body_height_m)


def test_a_model_folder_an_earlier_release_wrote_is_written_again_but_not_a_users(tmp_path):
    old, mine = tmp_path / "old", tmp_path / "mine"
    write_model(old)
    (old / "model.json").unlink()  # as an earlier release left it: no manifest
    write_model(old)
    assert mujoco.MjModel.from_xml_path(str(old / "scene.xml")).nu == 18
    mine.mkdir()
    (mine / "scene.xml").write_text("<mujoco/>")  # a user's own scene of that name
    with pytest.raises(ValueError, match=r"did not write there \(scene\.xml\)"):
        write_model(mine)
    assert (mine / "scene.xml").read_text() == "<mujoco/>"
