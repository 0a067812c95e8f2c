import numpy as np
import pytest

from hexagait import states as st
from hexagait.env import HexapodGaitEnv
from hexagait.gaits import GAITS, cycle_states, scripted_policy, strokes_per_cycle
from hexagait.walk import walk_gait


@pytest.fixture(scope="module")
def env():
    return HexapodGaitEnv()


def test_gait_definitions():
    assert strokes_per_cycle(cycle_states(GAITS["tripod"])) == 2
    assert strokes_per_cycle(cycle_states(GAITS["tetrapod"])) == 1
    assert strokes_per_cycle(cycle_states(GAITS["wave"])) == 1
    assert cycle_states(GAITS["tripod"])[-1] == st.parse_state("FBFBFB")
    for name, gait in GAITS.items():
        stance = [len(st.stance_legs(s)) for s in cycle_states(gait)]
        assert min(stance) >= {"tripod": 3, "tetrapod": 4, "wave": 5}[name]


def test_reversed_cycle_returns_to_the_start_backwards():
    forward = cycle_states(GAITS["tripod"])
    backward = cycle_states(GAITS["tripod"], reverse=True)
    assert backward == [forward[2], forward[1], forward[0], forward[3]]


def test_tripod_walks_forward_straight_and_level(env):
    walked = walk_gait(env, "tripod", cycles=20)
    summary = walked.summary
    assert summary.distance_m > 0
    assert walked.stride_efficiency >= 0.8
    assert abs(summary.heading_drift_deg) <= 5.0
    assert summary.max_tilt_deg <= 5.0
    assert summary.falls == 0


def test_reversed_tripod_walks_backwards(env):
    summary = walk_gait(env, "tripod", cycles=5, reverse=True).summary
    assert summary.distance_m < -0.8 * 10 * env.scenario.geometry.stroke_m
    assert summary.falls == 0


@pytest.mark.parametrize("gait", ["tetrapod", "wave"])
def test_slower_gaits_walk_forward(env, gait):
    walked = walk_gait(env, gait, cycles=3)
    assert walked.stride_efficiency > 0.8 and walked.summary.falls == 0


def test_unknown_gait_is_refused(env):
    with pytest.raises(ValueError, match="unknown gait 'trot'"):
        walk_gait(env, "trot")
    assert np.isfinite(walk_gait(env, "tripod", cycles=1).summary.speed_m_s)


def test_a_scripted_policy_plays_its_prefix_once_then_loops_whatever_it_senses():
    policy = scripted_policy([5, 6, 7], prefix=[1])
    assert [policy(sensed) for sensed in range(8)] == [1, 5, 6, 7, 5, 6, 7, 5]
    assert [scripted_policy([3, 4])(0) for _ in range(2)] == [3, 3]  # each policy counts alone
