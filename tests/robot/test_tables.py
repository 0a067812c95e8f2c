import numpy as np

from hexagait import states as st
from hexagait.facts import ARC_WAYPOINTS
from hexagait.robot.footholds import foot_targets_m
from hexagait.robot.geometry import DEFAULT_GEOMETRY as G
from hexagait.robot.kinematics import leg_fk
from hexagait.robot.tables import ik_table, leg_state_angles_rad, transition_table

MAX_WAYPOINT_STEP_RAD = np.radians(5.0)
"""Continuity bound: no joint moves more than 5 degrees between waypoints."""


def test_ik_table_puts_every_foot_on_its_state_target():
    table = ik_table()
    assert table.shape == (729, 18)
    targets = foot_targets_m(G)
    legs = st.state_legs_table()
    for leg in range(6):
        feet = leg_fk(G, leg, table[:, 3 * leg : 3 * leg + 3])
        np.testing.assert_allclose(feet, targets[leg, legs[:, leg]], atol=1e-9, rtol=0)


def test_ik_table_is_cached_and_read_only():
    assert ik_table() is ik_table()
    assert not ik_table().flags.writeable


def test_transition_waypoints_start_and_end_at_the_state_poses():
    per_leg = leg_state_angles_rad()
    w = transition_table().waypoints_rad
    for src in range(3):
        for dst in range(3):
            np.testing.assert_allclose(w[:, src, dst, 0], per_leg[:, src], atol=1e-12)
            np.testing.assert_allclose(w[:, src, dst, -1], per_leg[:, dst], atol=1e-12)


def test_transition_waypoints_are_continuous():
    steps = np.abs(np.diff(transition_table().waypoints_rad, axis=3))
    assert steps.max() <= MAX_WAYPOINT_STEP_RAD


def test_transition_foot_path_is_a_straight_line():
    w = transition_table().waypoints_rad
    targets = foot_targets_m(G)
    fraction = np.linspace(0, 1, w.shape[3])[:, None]
    for leg in range(6):
        feet = leg_fk(G, leg, w[leg, 2, 1])  # BACK -> FRONT, dragged on the ground
        line = targets[leg, 2] + fraction * (targets[leg, 1] - targets[leg, 2])
        np.testing.assert_allclose(feet, line, atol=1e-9)


def test_swing_arc_leaves_and_reaches_the_ground_straight_up_and_down():
    arc = transition_table(n_waypoints=ARC_WAYPOINTS, swing="arc").waypoints_rad
    line = transition_table(n_waypoints=ARC_WAYPOINTS).waypoints_rad
    np.testing.assert_allclose(arc[..., [0, -1], :], line[..., [0, -1], :], atol=1e-12)
    np.testing.assert_array_equal(arc[:, 2, 1], line[:, 2, 1])  # on the ground: a line
    for leg in range(6):
        lift = leg_fk(G, leg, arc[leg, 2, 0])  # BACK -> LIFTED
        first = lift[1] - lift[0]
        assert first[2] > 10 * np.hypot(*first[:2])  # off the ground straight up
        last = lift[-1] - lift[-2]
        assert abs(last[2]) < 0.2 * np.hypot(*last[:2])  # level at the top
        land = leg_fk(G, leg, arc[leg, 0, 1])  # LIFTED -> FRONT
        final = land[-1] - land[-2]
        assert -final[2] > 10 * np.hypot(*final[:2])  # onto the ground straight down
    assert np.abs(np.diff(arc, axis=3)).max() <= MAX_WAYPOINT_STEP_RAD


def test_an_unknown_swing_is_refused():
    import pytest

    with pytest.raises(ValueError, match="unknown swing"):
        transition_table(swing="hop")
