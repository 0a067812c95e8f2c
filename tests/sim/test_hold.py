"""Physical check: every state with a stability margin above 1 cm stands when held."""

import mujoco
import numpy as np
import pytest

from hexagait import states as st
from hexagait.facts import STAND_MAX_SAG_M, STAND_MAX_TILT_DEG
from hexagait.robot.footholds import foot_targets_m
from hexagait.robot.geometry import DEFAULT_GEOMETRY as G
from hexagait.robot.mjcf import load_model
from hexagait.sim.hold import hold_state, stand_check, tilt_deg_from_quat
from hexagait.viz.text import describe_stand_check

MIN_MARGIN_M = 0.01
UNLOADED_SHARE = 0.05
"""A stance foot with under 5% of the weight (1 N) in statics may rest unloaded."""


def static_load_shares(state: int) -> np.ndarray:
    """Minimum-norm vertical foot loads that balance the weight, as fractions of it.

    With four or more stance feet the loads are statically indeterminate; the
    minimum-norm solution is the one of equal foot stiffness. A foot it leaves
    with almost nothing can lose contact under a tilt of a fraction of a degree,
    which is physics, not a fault of the model.
    """
    legs = st.state_legs_table()[state]
    stance = np.flatnonzero(legs)
    feet = foot_targets_m(G)[stance, legs[stance], :2]
    com = st.center_of_mass_m(state)[:2]
    equilibrium = np.vstack([np.ones(len(stance)), feet.T])  # sum f = 1, sum f*p = com
    shares = np.zeros(6)
    shares[stance] = np.linalg.pinv(equilibrium) @ np.array([1.0, *com])
    return shares


@pytest.fixture(scope="module")
def held():
    model = load_model()
    data = mujoco.MjData(model)
    chosen = np.flatnonzero(st.stability_margins() > MIN_MARGIN_M)
    return {int(s): hold_state(model, data, int(s), duration_s=2.0) for s in chosen}


def test_many_states_are_stable(held):
    assert len(held) > 400


def test_every_stable_state_stands(held):
    # The foundation's criterion: level within 2 deg, the body within 5 mm of its height.
    assert (STAND_MAX_TILT_DEG, STAND_MAX_SAG_M) == (2.0, 0.005)
    for state, result in held.items():
        assert result.stands(G), st.state_string(state)
        assert result.tilt_deg < 2.0 and result.sag_m(G) < 0.005, st.state_string(state)


def test_the_stand_check_counts_the_states_that_stand():
    check = stand_check(min_margin_m=0.1, duration_s=0.5)
    assert check.checked == int((st.stability_margins() > 0.1).sum()) > 0
    assert check.standing == check.checked and check.worst_tilt_deg < 2.0
    assert "stand (tilt < 2 deg" in describe_stand_check(check)
    with pytest.raises(ValueError, match="duration_s must be positive"):
        stand_check(duration_s=0.0)


def test_touch_sensors_agree_with_the_stance_legs(held):
    unloaded_allowed = 0
    for state, result in held.items():
        stance = st.state_legs_table()[state] != 0
        name = st.state_string(state)
        assert np.all(result.touch_n[~stance] == 0.0), name
        assert np.all(result.foot_height_m[~stance] > 0.02), name
        assert np.all(np.abs(result.foot_height_m[stance]) < 0.002), name
        loaded = stance & (static_load_shares(state) >= UNLOADED_SHARE)
        assert np.all(result.touch_n[loaded] > 0.0), name
        unloaded_allowed += int(np.any(stance & ~loaded))
    # Only a few four-foot stances with the centre of mass near a diagonal qualify.
    assert unloaded_allowed < 0.05 * len(held)


def test_body_lies_on_the_floor_with_all_legs_lifted():
    model = load_model()
    data = mujoco.MjData(model)
    result = hold_state(model, data, 0, duration_s=1.0)
    assert result.height_m == pytest.approx(G.body_thickness_m / 2, abs=0.002)
    assert result.tilt_deg < 1.0
    assert np.all(result.touch_n == 0.0)
    assert np.all(result.foot_height_m > 0.0)


def test_tilt_from_quaternion():
    half = np.radians(30.0) / 2
    assert tilt_deg_from_quat([np.cos(half), np.sin(half), 0, 0]) == pytest.approx(30.0)
    assert tilt_deg_from_quat([np.cos(half), 0, 0, np.sin(half)]) == pytest.approx(0.0, abs=1e-6)
