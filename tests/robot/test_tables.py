import numpy as np

from hexagait import states as st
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


def test_joint_paths_of_robot_transitions():
    table = transition_table()
    paths = table.joint_paths(np.array([455, 0]), np.array([st.parse_state("BLBLBL"), 455]))
    assert paths.shape == (2, table.n_waypoints, 18)
    np.testing.assert_allclose(paths[:, 0], ik_table()[[455, 0]], atol=1e-12)
    np.testing.assert_allclose(
        paths[:, -1], ik_table()[[st.parse_state("BLBLBL"), 455]], atol=1e-12
    )
