import numpy as np
import pytest

from hexagait.gaits import GAITS, cycle_states
from hexagait.hardware.trajectory import ServoTrajectory, gait_trajectory, sample_targets
from hexagait.robot.tables import ik_table
from hexagait.sim.config import SimConfig
from hexagait.sim.simulator import TransitionSimulator

CYCLE = cycle_states(GAITS["tripod"])


def _controls(commanded):
    simulator = TransitionSimulator(1)
    previous = [0, *commanded[:-1]]
    controls = simulator.controls(np.array(previous), np.array(commanded)).reshape(-1, 18)
    simulator.close()
    return controls


def test_at_the_physics_rate_frames_are_the_simulators_targets():
    commanded = [CYCLE[-1], *CYCLE]
    controls = _controls(commanded)
    frames = sample_targets(ik_table()[0], controls, 0.005, 200.0)
    assert np.array_equal(frames[0], ik_table()[0])
    assert np.array_equal(frames[1:], controls)


def test_at_50_hz_every_fourth_target():
    controls = _controls([CYCLE[-1], *CYCLE])
    frames = sample_targets(ik_table()[0], controls, 0.005, 50.0)
    assert np.array_equal(frames[1:], controls[3::4])


def test_at_30_hz_targets_are_interpolated_between_steps():
    controls = _controls([CYCLE[-1]])
    frames = sample_targets(ik_table()[0], controls, 0.005, 30.0)
    # frame 1 is at 33.3 ms: two thirds of the way from step 6's target to step 7's
    expected = controls[5] + (controls[6] - controls[5]) * (1 / 30 / 0.005 - 6)
    assert np.allclose(frames[1], expected)
    assert len(frames) == 13  # 0.4 s at 30 Hz, both ends


def test_a_gait_trajectory_ends_in_the_cycles_last_pose():
    trajectory = gait_trajectory([CYCLE[-1]], CYCLE, 3, 50.0)
    per_transition = int(SimConfig().transition_s * 50)
    assert trajectory.standup_frames == per_transition
    assert trajectory.cycle_frames == 4 * per_transition
    assert trajectory.frames == 1 + per_transition * (1 + 4 * 3)
    assert np.array_equal(trajectory.angles_rad[-1], ik_table()[CYCLE[-1]])
    assert np.allclose(trajectory.time_s[1], 0.02)


def test_bad_trajectories_are_refused():
    with pytest.raises(ValueError, match="18 joint columns"):
        ServoTrajectory(np.zeros((4, 17)), 50.0)
    with pytest.raises(ValueError, match="rate must be positive"):
        ServoTrajectory(np.zeros((4, 18)), 0.0)
    with pytest.raises(ValueError, match="cycles must be at least 1"):
        gait_trajectory([], CYCLE, 0, 50.0)


def test_a_played_back_trajectory_stands_up_at_the_paper_pace_then_runs_at_servo_speed():
    from hexagait.scenario import Scenario
    from hexagait.sim.playback import Playback
    from hexagait.states import parse_state

    playback = Playback()
    fast = playback.config(Scenario())
    rate = 1.0 / fast.timestep_s
    # The tripod's last state has a lifted leg: the playback starts at FBFBFB, all feet down.
    cycle = [*CYCLE[1:], CYCLE[0]]
    assert cycle[-1] == parse_state("BLBLBL")
    paper = gait_trajectory([cycle[-1]], cycle, 2, rate)
    played = gait_trajectory([cycle[-1]], cycle, 2, rate, playback=playback)
    standup = round(2 * SimConfig().transition_s * rate)  # BLBLBL, then on to FBFBFB
    assert played.standup_frames == standup
    np.testing.assert_array_equal(played.angles_rad[: standup + 1], paper.angles_rad[: standup + 1])
    assert played.cycle_frames == round(4 * fast.transition_s * rate)
    assert played.frames == 1 + standup + 2 * played.cycle_frames
    # One continuous trajectory: no joint jumps where the paces meet, none runs too fast.
    fastest = np.abs(np.diff(played.angles_rad, axis=0)).max() * rate
    assert fastest <= playback.servo_speed_rad_s(Scenario().geometry) * 1.001
    assert played.cycle_frames < 0.5 * paper.cycle_frames


def test_a_playback_needs_a_state_with_every_foot_down():
    from hexagait.sim.playback import Playback
    from hexagait.states import parse_state

    hopping = [parse_state("LBLBLB"), parse_state("BLBLBL")]
    with pytest.raises(ValueError, match="every foot down"):
        gait_trajectory([], hopping, 1, 50.0, playback=Playback())
