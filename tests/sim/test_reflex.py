import itertools

import numpy as np
import pytest

from hexagait import states as st
from hexagait.gaits import GAITS, cycle_states
from hexagait.robot.footholds import foot_targets_m
from hexagait.robot.geometry import DEFAULT_GEOMETRY as G
from hexagait.robot.legs import LegState
from hexagait.scenario import Scenario
from hexagait.sim.config import SimConfig
from hexagait.sim.reflex import Chunking, depth_range_m
from hexagait.sim.simulator import TransitionSimulator

L1_LIFTED, STAND = st.parse_state("LBFBFB"), st.parse_state("FBFBFB")
L1_FRONT = foot_targets_m(G)[0, LegState.FRONT]  # where L1 lands, from the origin


def around_l1_front(z):
    x, y = L1_FRONT[:2]
    return (x - 0.025, x + 0.025, y - 0.025, y + 0.025, z)


def land_l1(scenario, reflex):
    sim = TransitionSimulator(1, SimConfig(reflex=reflex), scenario)
    sim.reset(np.array([0]), np.array([L1_LIFTED]))
    m = sim.step(np.array([STAND]))
    return sim, m


def depth_below_ground_m(sim, leg=0):
    ground_z = foot_targets_m(G)[leg, LegState.FRONT, 2]
    return ground_z - sim.reflex.feet_m[0, leg, 2]


def test_a_foot_over_a_hollow_lowers_until_it_touches(crafted_ground):
    scenario = crafted_ground(around_l1_front(-0.03))
    sim, m = land_l1(scenario, "on")
    assert st.state_string(m.sensed_state[0])[0] == "F"  # L1 found the hollow's floor
    assert depth_below_ground_m(sim) == pytest.approx(0.03, abs=0.005)
    _, without = land_l1(scenario, "off")
    assert st.state_string(without.sensed_state[0])[0] == "L"  # in the air over it


def test_a_foot_over_a_bump_stops_on_it_instead_of_driving_into_it(crafted_ground):
    scenario = crafted_ground(around_l1_front(0.02))
    sim, m = land_l1(scenario, "on")
    assert st.state_string(m.sensed_state[0]) == "FBFBFB"
    assert depth_below_ground_m(sim) == pytest.approx(-0.02, abs=0.006)
    _, without = land_l1(scenario, "off")
    assert m.tilt_deg[0] < 1.0 < without.tilt_deg[0]  # without, the body is levered up


def test_on_flat_ground_the_reflex_changes_little_and_off_changes_nothing():
    tripod = cycle_states(GAITS["tripod"])
    runs = {}
    for reflex in ("off", "on"):
        sim = TransitionSimulator(1, SimConfig(reflex=reflex))
        sim.reset(np.array([0]), np.array([tripod[-1]]))
        forward = [sim.step(np.array([a])).forward[0] for a in tripod * 3]
        runs[reflex] = np.sum(forward)
    assert TransitionSimulator(1).reflex is None  # flat ground, auto: no reflex at all
    assert runs["on"] == pytest.approx(runs["off"], rel=0.05)


def test_the_touch_window_reads_feet_only_where_they_find_the_floor(crafted_ground):
    tripod = cycle_states(GAITS["tripod"])

    def walk(reflex, window_s, scenario=None):
        sim = TransitionSimulator(1, SimConfig(reflex=reflex, contact_window_s=window_s), scenario)
        sim.reset(np.array([0]), np.array([tripod[-1]]))
        return [sim.step(np.array([a])) for a in tripod * 2]

    # Without the reflex the state is sensed from the last step, as the paper's robot is.
    for plain, windowed in zip(walk("auto", 0.0), walk("auto", 0.05), strict=True):
        np.testing.assert_array_equal(plain.foot_force_n, windowed.foot_force_n)
    # With it, a foot's force is the largest reading of the window's steps.
    scenario = crafted_ground(around_l1_front(-0.03))
    sim = TransitionSimulator(1, SimConfig(reflex="on"), scenario)
    sim.reset(np.array([0]), np.array([L1_LIFTED]))
    m = sim.step(np.array([STAND]))
    window = sim.config.contact_substeps
    assert window == 4  # 20 ms of 5 ms steps
    touch = sim.last_sensordata[0][-window:][:, sim._layout.foot_touch]  # (window, 6)
    np.testing.assert_array_equal(m.foot_force_n[0], touch.max(axis=0))


def test_the_chunks_cover_the_transition_and_the_depths_are_within_reach():
    bounds = Chunking(60, 20, 0.005).bounds
    assert bounds[0][0] == 0 and bounds[-1][1] == 80
    assert all(a[1] == b[0] for a, b in itertools.pairwise(bounds))
    assert any(end == 60 for _, end in bounds)  # the move ends at a chunk's end
    highest, deepest = depth_range_m(G, Scenario().command)
    assert highest < -0.02 and deepest > 0.04


def test_a_reflex_run_resumes_from_its_checkpoint_bit_for_bit():
    scenario = Scenario.build(terrain="rough:0.8:2")
    tripod = cycle_states(GAITS["tripod"])
    one = TransitionSimulator(2, None, scenario)
    for a in tripod:
        one.step(np.array([a, a]))
    saved = {k: v.copy() for k, v in one.state_arrays().items()}
    first = one.step(np.array([tripod[0]] * 2))
    two = TransitionSimulator(2, None, scenario)
    two.load_state(saved)
    second = two.step(np.array([tripod[0]] * 2))
    np.testing.assert_array_equal(first.forward, second.forward)
    np.testing.assert_array_equal(one.physics, two.physics)


def test_on_a_slope_the_tilt_the_reward_sees_is_the_tilt_beyond_the_ground():
    tripod = cycle_states(GAITS["tripod"])
    flat = TransitionSimulator(1)
    sloped = TransitionSimulator(1, None, Scenario.build(terrain="slope:1:0"))
    tilts, beyond = [], []
    for sim in (flat, sloped):
        sim.reset(np.array([0]), np.array([tripod[-1]]))
    for step in range(40):
        action = np.array([tripod[step % len(tripod)]])
        m = flat.step(action)
        np.testing.assert_array_equal(m.ground_tilt_deg, m.tilt_deg)  # flat: the same array
        on_slope = sloped.step(action)
        tilts.append(on_slope.tilt_deg[0])
        beyond.append(on_slope.ground_tilt_deg[0])
    assert max(tilts) > 15.0  # climbing a 23 deg slope leans the body
    assert np.mean(beyond) < 0.5 * np.mean(tilts)


def test_a_robots_walk_does_not_depend_on_the_gaits_beside_it():
    tripod, wave = cycle_states(GAITS["tripod"]), cycle_states(GAITS["wave"])
    walked = []
    for other in (tripod, wave):
        sim = TransitionSimulator(2, None, Scenario.build(terrain="steps:0.6:0"))
        sim.reset(np.arange(2), np.array([tripod[-1], other[-1]]))
        for k in range(12):
            sim.step(np.array([tripod[k % 4], other[k % len(other)]]))
        walked.append(sim.physics[0].copy())
    np.testing.assert_array_equal(walked[0], walked[1])


def test_a_foot_landing_under_a_tilted_body_goes_on_to_its_foothold_whatever_its_batch():
    # At rest in BFFFLL the body leans onto its lifted right legs: R3 touches the floor
    # high in the body's frame. That is no bump (the standing feet are as low), so the
    # landing feet go on down and carry load, as without the reflex; alone or beside
    # other robots, the same outcome.
    start, target = st.parse_state("BFFFLL"), st.parse_state("BFBFFF")
    others = [st.parse_state(s) for s in ("BLBFLL", "FFLLBL")]
    moves = [st.parse_state(s) for s in ("BBBFFF", "FFBFBL")]
    outcomes = []
    for batch in ([start], [start, *others]):
        sim = TransitionSimulator(len(batch), SimConfig(reflex="on"))
        sim.reset(np.arange(len(batch)), np.array(batch))
        m = sim.step(np.array([target, *moves][: len(batch)]))
        outcomes.append((int(m.sensed_state[0]), sim.physics[0].copy()))
        sim.close()
    assert outcomes[0][0] == outcomes[1][0] == target
    np.testing.assert_array_equal(outcomes[0][1], outcomes[1][1])
