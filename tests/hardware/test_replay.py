import numpy as np
import pytest

from hexagait.gaits import GAITS, cycle_states
from hexagait.hardware.calibration import Calibration
from hexagait.hardware.export import as_played
from hexagait.hardware.replay import frame_schedule, replay
from hexagait.hardware.trajectory import gait_trajectory
from hexagait.robot import names
from hexagait.scenario import Scenario
from hexagait.sim.simulator import TransitionSimulator

CYCLE = cycle_states(GAITS["tripod"])
STANDUP = [CYCLE[-1]]


@pytest.fixture(scope="module")
def simulated():
    """The simulator's own walk: stand up, then two tripod cycles."""
    simulator = TransitionSimulator(1)
    for action in [*STANDUP, *CYCLE * 2]:
        result = simulator.step(np.array([action]))
    simulator.close()
    return result


def test_at_the_physics_rate_the_replay_is_the_simulator_to_rounding(simulated):
    # mj_step in Python and mujoco.rollout differ only in the last bits
    replayed = replay(gait_trajectory(STANDUP, CYCLE, 2, 200.0))
    assert replayed.distance_m == pytest.approx(simulated.x[0], abs=1e-12)  # both start at x = 0
    assert replayed.heading_drift_deg == pytest.approx(simulated.yaw_deg[0], abs=1e-9)


@pytest.mark.parametrize("rate_hz", [50.0, 30.0])
def test_frames_as_a_robot_gets_them_walk_the_same_gait(simulated, rate_hz):
    calibration = Calibration.load()
    played, speeds = as_played(gait_trajectory(STANDUP, CYCLE, 2, rate_hz), calibration)
    replayed = replay(played, speeds_rad_s=speeds)
    assert replayed.distance_m >= 0.95 * simulated.x[0]
    assert abs(replayed.heading_drift_deg - simulated.yaw_deg[0]) < 2.0
    assert not replayed.fallen


def test_frames_are_sent_one_period_ahead_and_held():
    trajectory = gait_trajectory(STANDUP, CYCLE, 1, 50.0)
    schedule = frame_schedule(trajectory, 0.005)
    assert schedule[:9].tolist() == [1, 1, 1, 1, 2, 2, 2, 2, 3]
    assert schedule[-1] == trajectory.frames - 1


def test_torques_are_the_servos_and_a_weak_leg_gives_less():
    trajectory = gait_trajectory(STANDUP, CYCLE, 1, 50.0)
    healthy = replay(trajectory)
    weak = replay(trajectory, Scenario.build(["L2:weak:0.2"]))
    l2 = [names.JOINTS.index(f"L2_{part}") for part in names.LEG_PARTS]
    assert np.all(healthy.peak_torque_nm <= 1.5 + 1e-9)
    assert np.all(weak.peak_torque_nm[l2] <= 0.2 * 1.5 + 1e-9)
    assert np.all(healthy.rms_torque_nm > 0)
    # a femur carrying the body works harder than a coxa swinging the leg
    assert healthy.rms_torque_nm[l2[1]] > healthy.rms_torque_nm[l2[0]]
