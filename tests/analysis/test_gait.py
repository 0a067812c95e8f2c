import numpy as np
import pytest

from hexagait.analysis.gait import analyse_cycle, stride
from hexagait.gaits import GAITS, cycle_states
from hexagait.states import center_of_mass_m, parse_state, stability_margin, support_polygon
from hexagait.walk import gait_cycle


def test_scripted_tripod_is_a_tripod_with_half_duty_and_half_cycle_offsets():
    analysis = analyse_cycle(tuple(cycle_states(GAITS["tripod"])))
    assert analysis.gait_class == "tripod"
    assert analysis.duty_factor == (0.5,) * 6
    # L1, L3, R2 lift together; L2, R1, R3 half a cycle later.
    assert analysis.phase == (0.0, 0.5, 0.0, 0.5, 0.0, 0.5)
    assert set(analysis.swing_groups) == {("L1", "L3", "R2"), ("L2", "R1", "R3")}


def test_other_scripted_gaits_are_classed():
    assert analyse_cycle(tuple(cycle_states(GAITS["tetrapod"]))).gait_class == "tetrapod"
    wave = analyse_cycle(tuple(cycle_states(GAITS["wave"])))
    assert wave.gait_class == "wave" and wave.duty_factor == (0.75,) * 6


def test_a_cycle_that_never_lifts_a_leg_has_no_stride():
    standing = (parse_state("FBFBFB"),)
    length, period = stride(standing, speed_m_s=0.0, transition_s=0.4)
    assert length is None and period == pytest.approx(0.4)
    assert analyse_cycle(standing).gait_class == "free"
    assert analyse_cycle(standing).duty_factor == (1.0,) * 6
    tripod = tuple(cycle_states(GAITS["tripod"]))
    assert stride(tripod, 0.075, 0.4)[0] == pytest.approx(0.075 * 1.6)


def test_stability_margin_of_a_known_state_by_hand():
    # All six feet at FRONT: a hexagon; the nearest edge to the centre of mass.
    state = parse_state("FFFFFF")
    polygon = support_polygon(state)
    com = center_of_mass_m(state)[:2]
    best = np.inf
    for a, b in zip(polygon, np.roll(polygon, -1, axis=0), strict=True):
        edge = b - a
        normal = np.array([edge[1], -edge[0]]) / np.linalg.norm(edge)
        best = min(best, abs(np.dot(com - a, normal)))
    assert stability_margin(state) == pytest.approx(best, abs=1e-12)
    analysis = analyse_cycle(tuple(cycle_states(GAITS["tripod"])))
    assert analysis.min_margin_m == pytest.approx(
        min(stability_margin(s) for s in cycle_states(GAITS["tripod"]))
    )


def test_gait_cycle_of_a_walk():
    tripod = cycle_states(GAITS["tripod"])
    walk = [parse_state("FBFBFB"), *tripod * 3]
    cycle = gait_cycle(walk, start=0)
    assert sorted(cycle) == sorted(tripod) and cycle[0] == min(tripod)
    assert gait_cycle([1, 2, 3], start=0) == ()


def test_the_scripted_tripod_does_not_slide_and_a_dragging_walk_does():
    from hexagait.analysis.gait import foot_slip
    from hexagait.env import HexapodGaitEnv
    from hexagait.gaits import scripted_policy
    from hexagait.walk import walk_policy

    tripod = cycle_states(GAITS["tripod"])
    walk = walk_policy(HexapodGaitEnv(), scripted_policy(tripod), 12, tripod[-1])
    slip = foot_slip(walk.foot_slip_m, 4)
    assert not slip["sliding"] and slip["dragging_transitions_per_cycle"] == 0.0
    assert all(0.0 < m < 0.02 for m in slip["per_cycle_m"])  # rolling feet, nothing dragged
    drag = [parse_state("FFFBFB"), parse_state("FBFBFB")]  # L2 dragged forward, then back
    walk = walk_policy(HexapodGaitEnv(), scripted_policy(drag), 8, parse_state("FBFBFB"))
    slip = foot_slip(walk.foot_slip_m, 2)
    assert slip["sliding"] and "L2" in slip["dragged_legs"]
    assert slip["dragging_transitions_per_cycle"] >= 1.0
