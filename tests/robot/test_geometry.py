import dataclasses

import pytest

from hexagait.robot.geometry import DEFAULT_GEOMETRY as G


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
    with pytest.raises(ValueError, match="stroke_m must be positive"):
        dataclasses.replace(G, stroke_m=0.0)
    with pytest.raises(ValueError, match="6 leg mounts"):
        dataclasses.replace(G, mounts=G.mounts[:5])
