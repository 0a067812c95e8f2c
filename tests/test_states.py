import itertools

import numpy as np
import pytest

from hexagait import states as st
from hexagait.robot.footholds import foot_targets_m
from hexagait.robot.geometry import DEFAULT_GEOMETRY


def test_encode_decode_is_a_bijection_over_all_states():
    decoded = [st.decode(s) for s in range(st.N_STATES)]
    assert len(set(decoded)) == st.N_STATES == 729
    assert [st.encode(legs) for legs in decoded] == list(range(st.N_STATES))


def test_encode_matches_eq1_digit_by_digit():
    for legs in itertools.product(range(3), repeat=6):
        expected = sum(s_i * 3 ** (6 - i) for i, s_i in enumerate(legs, start=1))
        assert st.encode(legs) == expected


def test_all_lifted_is_state_zero_and_l1_is_the_most_significant_digit():
    assert st.encode([st.LegState.LIFTED] * 6) == 0
    assert st.decode(243) == (st.LegState.FRONT,) + (st.LegState.LIFTED,) * 5
    assert st.LEGS == ("L1", "L2", "L3", "R1", "R2", "R3")


def test_worked_example_of_the_readme():
    assert st.encode([1, 2, 1, 2, 1, 2]) == 455
    assert st.state_string(455) == "FBFBFB"
    assert st.parse_state("fbfbfb") == st.parse_state("455") == 455


@pytest.mark.parametrize("bad", ["729", "-1", "FBFBF", "FBFBFX", ""])
def test_parse_state_rejects_bad_text(bad):
    with pytest.raises(ValueError, match="state"):
        st.parse_state(bad)


def test_encode_rejects_wrong_length_and_digits():
    with pytest.raises(ValueError, match="6 leg states"):
        st.encode([1, 2])
    with pytest.raises(ValueError, match="0, 1 or 2"):
        st.encode([3, 0, 0, 0, 0, 0])


def test_stance_legs():
    assert st.stance_legs(0) == ()
    assert st.stance_legs(st.parse_state("FLBLLF")) == ("L1", "L3", "R3")


def test_fewer_than_three_stance_legs_have_negative_margin():
    counts = (st.state_legs_table() != 0).sum(axis=1)
    margins = st.stability_margins()
    assert np.all(margins[counts < 3] < 0)
    assert np.all(np.isfinite(margins[counts >= 5]))


def test_margin_of_a_tripod_matches_a_hand_computation():
    # Tripod A = {L1, R2, L3} on the ground, all at FRONT; B lifted.
    state = st.parse_state("FLFLFL")
    feet = foot_targets_m(DEFAULT_GEOMETRY)[[0, 2, 4], 1, :2]
    com = st.center_of_mass_m(state)[:2]
    distances = []
    for a, b in [(feet[0], feet[1]), (feet[1], feet[2]), (feet[2], feet[0])]:
        edge, rel = b - a, com - a
        t = np.clip(rel @ edge / (edge @ edge), 0, 1)
        distances.append(np.linalg.norm(rel - t * edge))
    assert st.stability_margin(state) == pytest.approx(min(distances), abs=1e-12)
    assert st.stability_margin(state) > 0


def test_com_outside_support_gives_negative_distance():
    # Three left legs on the ground: the centre of mass lies to their right.
    state = st.parse_state("FBFLLL")
    polygon = st.support_polygon(state)
    com_y = st.center_of_mass_m(state)[1]
    assert polygon[:, 1].min() > com_y
    assert st.stability_margin(state) == pytest.approx(com_y - polygon[:, 1].min(), abs=0.02)
    assert st.stability_margin(state) < 0


def test_support_polygon_is_counter_clockwise_hull():
    polygon = st.support_polygon(st.parse_state("FBFBFB"))
    assert len(polygon) == 6
    edges = np.roll(polygon, -1, axis=0) - polygon
    area2 = np.sum(
        polygon[:, 0] * np.roll(polygon[:, 1], -1) - np.roll(polygon[:, 0], -1) * polygon[:, 1]
    )
    assert area2 > 0 and edges.shape == (6, 2)


def test_centre_of_mass_moves_with_the_legs():
    front, back = st.center_of_mass_m(364), st.center_of_mass_m(st.parse_state("BBBBBB"))
    assert front[0] > 0 > back[0]
    assert front[0] == pytest.approx(-back[0])
