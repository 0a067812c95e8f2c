import numpy as np
import pytest

from hexagait.robot.footholds import foot_targets_m
from hexagait.robot.geometry import DEFAULT_GEOMETRY as G
from hexagait.robot.kinematics import joint_ranges_rad, leg_fk, leg_ik, leg_index
from hexagait.robot.legs import LEGS, LegState


@pytest.mark.parametrize("leg", range(6))
def test_fk_of_ik_returns_random_reachable_points(leg):
    rng = np.random.default_rng(leg)
    ranges = joint_ranges_rad(G)
    # Random joint angles inside the ranges give reachable points by construction.
    angles = rng.uniform(ranges[:, 0], ranges[:, 1], size=(2000, 3))
    angles[:, 2] = rng.uniform(ranges[2, 0], -0.05, size=2000)  # the knee-up branch
    # Keep feet outside the coxa axis, where the knee-up solution is unique.
    radial = (
        G.coxa_length_m
        + G.femur_length_m * np.cos(angles[:, 1])
        + G.tibia_length_m * np.cos(angles[:, 1] + angles[:, 2])
    )
    angles = angles[radial > 0.02]
    assert len(angles) > 1000
    points = leg_fk(G, leg, angles)
    np.testing.assert_allclose(leg_ik(G, leg, points), angles, atol=1e-9)
    np.testing.assert_allclose(leg_fk(G, leg, leg_ik(G, leg, points)), points, atol=1e-9, rtol=0)


def test_fk_of_ik_on_every_state_target():
    targets = foot_targets_m(G)
    for leg in range(6):
        np.testing.assert_allclose(
            leg_fk(G, leg, leg_ik(G, leg, targets[leg])), targets[leg], atol=1e-9, rtol=0
        )


def test_state_targets_follow_the_stroke_and_lift():
    t = foot_targets_m(G)
    np.testing.assert_allclose(t[:, LegState.FRONT, 0] - t[:, LegState.BACK, 0], G.stroke_m)
    np.testing.assert_allclose(t[:, LegState.FRONT, 2], G.foot_radius_m - G.body_height_m)
    np.testing.assert_allclose(t[:, LegState.LIFTED, 2] - t[:, LegState.BACK, 2], G.lift_height_m)


def test_unreachable_target_names_the_leg_and_target():
    with pytest.raises(ValueError, match=r"leg R2 cannot reach \(0\.0000, -0\.9000, -0\.0700\)"):
        leg_ik(G, "R2", np.array([0.0, -0.9, -0.07]))


def test_target_beyond_joint_range_is_refused():
    # Straight behind the L1 mount: reachable in length, but far past the coxa's range.
    mount = G.mount_positions_m()[0]
    with pytest.raises(ValueError, match=r"leg L1 .* joint ranges"):
        leg_ik(G, "L1", mount + np.array([-0.1, -0.1, -0.07]))


def test_leg_index_accepts_names_and_rejects_unknown():
    assert [leg_index(name) for name in LEGS] == list(range(6))
    with pytest.raises(ValueError, match="unknown leg 'L4'"):
        leg_index("L4")
