import numpy as np
import pytest

from hexagait.hardware.calibration import Calibration
from hexagait.robot import names
from hexagait.robot.tables import ik_table
from hexagait.tomlfile import read_toml_file

ISSUE_IDS = {  # (coxa, femur, tibia), PhantomX assembly guide
    "R1": (2, 4, 6),
    "R2": (14, 16, 18),
    "R3": (8, 10, 12),
    "L1": (1, 3, 5),
    "L2": (13, 15, 17),
    "L3": (7, 9, 11),
}


@pytest.fixture(scope="module")
def calibration():
    return Calibration.load()


def test_defaults_are_the_phantomx_ax(calibration):
    for j, joint in enumerate(names.JOINTS):
        leg, part = joint.split("_")
        assert calibration.ids[j] == ISSUE_IDS[leg][names.LEG_PARTS.index(part)]
        assert calibration.side_sign[j] == (-1 if leg.startswith("R") else 1)
    assert calibration.servo.deg_per_tick == pytest.approx(0.293, abs=1e-3)
    assert calibration.servo.speed_limit_deg_s == pytest.approx(0.8 * 354)
    assert calibration.servo.continuous_torque_nm == pytest.approx(0.3)
    femur, tibia = names.JOINTS.index("L1_femur"), names.JOINTS.index("L1_tibia")
    assert calibration.offset_deg[femur] == 14 and calibration.offset_deg[tibia] == -48


def test_the_servo_centre_is_the_offset_pose(calibration):
    # servo_deg = 0 where the model angle is zero_deg + offset / direction
    centre = calibration.model_rad(np.zeros(18))
    assert np.all(calibration.ticks(centre) == 512)


def test_ticks_and_angles_round_trip_within_half_a_tick(calibration):
    angles = ik_table()[[0, 455, 728]]
    back = calibration.angles_rad(calibration.ticks(angles))
    half_tick = np.radians(calibration.servo.deg_per_tick / 2)
    assert np.all(np.abs(back - angles) <= half_tick + 1e-12)


def test_right_legs_are_mirrored(calibration):
    angles = ik_table()[455]
    ticks = calibration.ticks(angles)
    servo = calibration.servo_deg(angles)
    r1 = [names.JOINTS.index(f"R1_{p}") for p in names.LEG_PARTS]
    expected = np.rint(512 - servo[r1] / calibration.servo.deg_per_tick)
    assert np.array_equal(ticks[r1], expected)


def test_speed_register_never_writes_zero(calibration):
    speeds = calibration.speed_register(np.array([0.0, 1e-6, 354.0, 1e6]))
    assert speeds.tolist() == [1, 1, 532, 1023]  # 354 deg/s = 59 rpm = 531.5 units


def _edited(tmp_path, old, new):
    text = Calibration.load().text.replace(old, new, 1)
    path = tmp_path / "c.toml"
    path.write_text(text)
    return path


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        ("offset_deg = 14.0", "offset_deg = nan", "joints.femur.offset_deg must be a finite"),
        ("ids = [13, 15, 17]", "ids = [13, 15, 1]", "two joints share a servo ID"),
        ("side_sign = -1", "side_sign = 0", "legs.R1.side_sign must be 1 or -1"),
        ("limits_deg = [-75.0, 75.0]", "limits_deg = [75.0, -75.0]", "low < high"),
        ("speed_margin = 0.8", "speed_margin = 1.5", "servo.speed_margin must be at most 1.0"),
        ("[legs.L3]", "[legs.X3]", "unknown key legs.X3"),
        ("speed_margin = 0.8", "speed_margni = 0.8", "unknown key servo.speed_margni"),
        ("side_sign = -1", "side_sing = -1", "unknown key legs.R1.side_sing"),
        ("[legs.L3]", "[legs.L4]\nids = [30, 31, 32]\nside_sign = 1\n[legs.L3]", "key legs.L4"),
        ("[joints.coxa]", "[joints.knee]\ndirection = 1.0\n[joints.coxa]", "key joints.knee"),
        ("[servo]", "[wiring]\n[servo]", "unknown key wiring"),
        ("ticks = 1024", 'ticks = "1024"', "servo.ticks must be a whole number, got '1024'"),
        ("ids = [13, 15, 17]", "ids = [13, 15, 17.0]", "legs.L2.ids.2 must be a whole number"),
        ("ids = [13, 15, 17]", "ids = [13, 15]", "legs.L2.ids must be a list of at least 3 items"),
    ],
)
def test_a_bad_file_is_one_sentence_naming_it(tmp_path, old, new, message):
    path = _edited(tmp_path, old, new)
    with pytest.raises(ValueError, match=str(path)) as error:
        Calibration.load(path)
    assert message in str(error.value)


def test_the_file_read_is_kept_for_the_export(tmp_path):
    path = _edited(tmp_path, "offset_deg = 14.0", "offset_deg = 12.0")
    calibration = Calibration.load(path)
    assert calibration.text == path.read_text()
    assert read_toml_file(path, "x")["joints"]["femur"]["offset_deg"] == 12.0
