import dataclasses

import numpy as np

from hexagait.gaits import GAITS, cycle_states
from hexagait.hardware.limits import clip, kinematic_violations, torque_check
from hexagait.hardware.replay import replay
from hexagait.robot import names

CYCLE = cycle_states(GAITS["tripod"])


def test_the_tripod_is_within_every_kinematic_limit(tripod, calibration):
    assert kinematic_violations(tripod, calibration) == []


def test_a_frame_beyond_a_range_names_joint_servo_time_and_value(tripod, calibration):
    angles = tripod.angles_rad.copy()
    femur = names.JOINTS.index("R1_femur")
    angles[30, femur] = calibration.model_rad(np.full(18, 110.0))[femur]  # servo at 110 deg
    bent = dataclasses.replace(tripod, angles_rad=angles)
    found = kinematic_violations(bent, calibration)
    ranged = [v for v in found if v.unit == "deg"]
    assert len(ranged) == 1
    assert ranged[0].sentence() == (
        "R1_femur (servo 4) at 0.600 s: 110.0 deg is beyond its range -100..100 deg"
    )
    # the jump there and back is too fast as well
    assert {v.time_s for v in found if v.unit == "deg/s"} == {0.6, 0.62}


def test_clipping_leaves_no_violation_and_lists_the_frames(tripod, calibration):
    angles = tripod.angles_rad.copy()
    angles[30:33, 1] = calibration.model_rad(np.full(18, -130.0))[1]
    clipped, frames = clip(dataclasses.replace(tripod, angles_rad=angles), calibration)
    assert kinematic_violations(clipped, calibration) == []
    assert 30 in frames and 29 not in frames
    assert np.array_equal(clipped.angles_rad[:29], tripod.angles_rad[:29])


def test_a_servo_held_at_stall_is_refused_and_rms_over_advice_warns(tripod, calibration):
    replayed = replay(tripod)
    check = torque_check(replayed, calibration)
    assert check.stalled == []  # the tripod never holds a servo at stall that long
    assert "L2_femur" in check.over_continuous  # a walking femur carries ~half of stall
    stalled = dataclasses.replace(
        replayed,
        longest_stall_s=np.where(np.arange(18) == 4, 2 * calibration.servo.max_stall_s, 0.0),
    )
    refused = torque_check(stalled, calibration).stalled
    assert len(refused) == 1 and refused[0].startswith("L2_femur (servo 15) is held at its stall")
