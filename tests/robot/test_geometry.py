import dataclasses

import pytest

from hexagait.robot.geometry import DEFAULT_GEOMETRY as G
from hexagait.robot.geometry import HexapodGeometry


def test_defaults_are_a_phantomx_class_robot():
    assert G.total_mass_kg == pytest.approx(2.0)
    assert (G.coxa_length_m, G.femur_length_m, G.tibia_length_m) == (0.052, 0.066, 0.133)
    assert G.servo_stall_torque_nm == 1.5
    # Back-EMF damping caps an unloaded servo at its no-load speed.
    assert G.servo_stall_torque_nm / G.servo_damping_nm_s_per_rad == pytest.approx(
        G.servo_no_load_speed_rad_s
    )


def test_lifted_feet_clear_the_floor_with_the_body_lying_on_it():
    lifted_bottom_m = G.body_thickness_m / 2 - G.body_height_m + G.lift_height_m
    assert lifted_bottom_m > 0


def test_geometry_is_frozen_and_validated():
    with pytest.raises(dataclasses.FrozenInstanceError):
        G.stroke_m = 1.0  # type: ignore[misc]
    with pytest.raises(ValueError, match=r"stroke_m must be more than 0\.0"):
        dataclasses.replace(G, stroke_m=0.0)
    with pytest.raises(ValueError, match="6 leg mounts"):
        dataclasses.replace(G, mounts=G.mounts[:5])


def test_the_servo_motor_model_draws_what_the_ax12a_datasheet_says():
    import numpy as np

    g = HexapodGeometry()
    assert g.servo_torque_constant_nm_per_a == pytest.approx(1.0)  # 1.5 N·m at 1.5 A
    assert g.servo_winding_ohm == pytest.approx(8.0)  # 12 V over 1.5 A
    no_load = g.servo_no_load_speed_rad_s
    torque = np.array([1.5, 1.5, 0.5, -0.5, 1.5, 0.0])
    speed = np.array([0.0, no_load, 0.0, 0.0, -1.0, 2.0])
    power = g.servo_electrical_power_w(torque, speed)
    # stall: 12 V x 1.5 A; free running at full voltage: no current; holding 0.5 N·m either
    # way: (0.5 A)^2 x 8 ohm; pushing against a joint turning back: more than at stall.
    np.testing.assert_allclose(power[:4], [18.0, 0.0, 2.0, 2.0], atol=1e-9)
    assert power[4] > 18.0
    assert power[5] == 0.0  # no torque, turned by the load: no drive voltage, nothing drawn
    # Turned by the load faster than its drive voltage would turn it, the back-EMF drives
    # current back into the supply: the driver recovers nothing (floored at 0).
    overrun = g.servo_electrical_power_w(np.array([0.1]), np.array([no_load]))
    assert overrun[0] == 0.0
    with pytest.raises(ValueError, match=r"servo_supply_v must be more than 0\.0"):
        HexapodGeometry(servo_supply_v=0.0)
