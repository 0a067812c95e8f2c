import numpy as np
import pytest

from hexagait.env import HexapodGaitEnv
from hexagait.robot.command import WalkCommand
from hexagait.robot.footholds import leg_state_angles_rad
from hexagait.robot.tables import transition_table
from hexagait.scenario import Scenario
from hexagait.sim.config import SimConfig
from hexagait.sim.playback import Playback
from hexagait.sim.simulator import interpolation_matrix, leg_control_table, servo_timing
from hexagait.walk import walk_gait


@pytest.mark.parametrize("command", ["forward", "left", "turn-left", "arc-right"])
def test_no_joint_runs_faster_than_the_margin_allows(command):
    playback = Playback()
    scenario = Scenario.build(command=command)
    config = playback.config(scenario)
    assert config.settle_s == 0.0 and config.playback
    geometry = playback.scenario(scenario).geometry
    table = leg_control_table(
        geometry, scenario.command, config.move_substeps, 0, playback=True
    )  # (6, 3, 3, K, 3)
    poses = leg_state_angles_rad(geometry, scenario.command)
    start = np.broadcast_to(poses[:, :, None, None, :], table[..., :1, :].shape)
    steps = np.abs(np.diff(np.concatenate([start, table], axis=3), axis=3))
    fastest = steps.max() / config.timestep_s
    allowed = playback.servo_speed_rad_s(geometry)
    assert fastest <= allowed * 1.001
    # As fast as allowed: one physics step less and the slowest move would break the limit.
    assert fastest > allowed * (config.move_substeps - 1) / config.move_substeps


def test_servo_timing_gives_each_segment_time_for_its_largest_joint():
    waypoints = np.array([[0.0, 0.0], [0.1, 0.0], [0.1, 0.3], [0.2, 0.3]])  # (W, J)
    np.testing.assert_allclose(servo_timing(waypoints), [0.0, 0.2, 0.8, 1.0])
    np.testing.assert_allclose(servo_timing(np.zeros((3, 2))), [0.0, 0.5, 1.0])
    weights = interpolation_matrix(4, 5, servo_timing(waypoints))
    expected = [[0.1, 0.0], [0.1, 0.1], [0.1, 0.2], [0.1, 0.3], [0.2, 0.3]]
    np.testing.assert_allclose(weights @ waypoints, expected, atol=1e-12)


def test_paper_timing_is_unchanged_by_the_playback_option():
    paper = leg_control_table(Scenario().geometry, WalkCommand(), 60, 20)
    even = interpolation_matrix(16, 60)
    moves = np.einsum("kw,lstwj->lstkj", even, transition_table().waypoints_rad)
    np.testing.assert_array_equal(paper[..., :60, :], moves)


@pytest.mark.parametrize(
    "kwargs, words",
    [({"servo_margin": 1.2}, "servo margin"), ({"lift_m": 0.001}, "swing lift")],
)
def test_bad_playbacks_are_refused(kwargs, words):
    with pytest.raises(ValueError, match=words):
        Playback(**kwargs)


def test_a_playback_is_timed_by_its_commands_slowest_move():
    playback = Playback()
    forward = playback.config(Scenario())
    both = playback.config(Scenario(), commands=[WalkCommand.parse("left")])
    assert forward.move_s < both.move_s  # crabbing strokes the middle legs' knees further
    assert SimConfig().transition_s / forward.transition_s > 2.0
    slower = Playback(servo_margin=playback.servo_margin / 2).move_s(Scenario())
    assert slower == pytest.approx(2 * playback.move_s(Scenario()), rel=1e-12)


def test_the_tripod_played_back_walks_at_servo_speed():
    playback = Playback()
    scenario = Scenario()
    env = HexapodGaitEnv(config=playback.config(scenario), scenario=playback.scenario(scenario))
    walked = walk_gait(env, "tripod", cycles=4)
    env.close()
    assert walked.summary.falls == 0
    assert walked.summary.speed_m_s > 0.15
    assert walked.stride_efficiency > 0.9
    assert walked.summary.max_tilt_deg < 5.0
