import numpy as np
import pytest

from hexagait import states as st
from hexagait.env import HexapodGaitEnv
from hexagait.gaits import GAITS, cycle_states, run_gait, strokes_per_cycle


@pytest.fixture(scope="module")
def env():
    return HexapodGaitEnv()


def test_gait_definitions():
    assert strokes_per_cycle(GAITS["tripod"]) == 2
    assert strokes_per_cycle(GAITS["tetrapod"]) == 1
    assert strokes_per_cycle(GAITS["wave"]) == 1
    assert cycle_states(GAITS["tripod"])[-1] == st.parse_state("FBFBFB")
    for name, gait in GAITS.items():
        stance = [len(st.stance_legs(s)) for s in cycle_states(gait)]
        assert min(stance) >= {"tripod": 3, "tetrapod": 4, "wave": 5}[name]


def test_reversed_cycle_returns_to_the_start_backwards():
    forward = cycle_states(GAITS["tripod"])
    backward = cycle_states(GAITS["tripod"], reverse=True)
    assert backward == [forward[2], forward[1], forward[0], forward[3]]


def test_tripod_walks_forward_straight_and_level(env):
    summary = run_gait(env, "tripod", cycles=20)
    assert summary.distance_m > 0
    assert summary.stride_efficiency >= 0.8
    assert abs(summary.heading_drift_deg) <= 5.0
    assert summary.max_tilt_deg <= 5.0
    assert summary.falls == 0


def test_reversed_tripod_walks_backwards(env):
    summary = run_gait(env, "tripod", cycles=5, reverse=True)
    assert summary.distance_m < -0.8 * 10 * env.geometry.stroke_m
    assert summary.falls == 0


@pytest.mark.parametrize("gait", ["tetrapod", "wave"])
def test_slower_gaits_walk_forward(env, gait):
    summary = run_gait(env, gait, cycles=3)
    assert summary.stride_efficiency > 0.8 and summary.falls == 0


def test_unknown_gait_is_refused(env):
    with pytest.raises(ValueError, match="unknown gait 'trot'"):
        run_gait(env, "trot")
    assert np.isfinite(run_gait(env, "tripod", cycles=1).speed_m_s)
