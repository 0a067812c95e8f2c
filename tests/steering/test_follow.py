import numpy as np
import pytest

from hexagait.env import HexapodGaitEnv
from hexagait.robot.command import WalkCommand
from hexagait.steering.follow import (
    PathWalk,
    Steering,
    follow_path,
    load_path,
    preset_path,
    read_path,
)


@pytest.fixture(scope="module")
def env():
    made = HexapodGaitEnv()
    yield made
    made.close()


@pytest.mark.parametrize("goal", [(0.3, 0.0), (-0.3, 0.0)], ids=["ahead", "behind"])
def test_the_follower_reaches_a_waypoint_ahead_and_one_behind(env, goal):
    walk = follow_path(env, np.array([[0.0, 0.0], goal]), max_transitions=40)
    assert walk.reached and walk.falls == 0
    assert np.hypot(walk.x[-1] - goal[0], walk.y[-1] - goal[1]) < 0.02
    # Holonomic: it walks there without turning round.
    assert np.max(np.abs(walk.yaw_deg - walk.yaw_deg[0])) < 3.0


def test_a_square_is_followed_within_centimetres(env):
    walk = follow_path(env, preset_path("square", size_m=0.3), max_transitions=80)
    summary = walk.summary()
    assert walk.reached and summary["falls"] == 0
    assert summary["mean_path_error_m"] < 0.02
    assert len(summary["waypoint_errors_m"]) == len(walk.path)  # every waypoint reported
    assert summary["max_waypoint_error_m"] < 0.05 and summary["end_error_m"] < 0.05


def test_a_waypoint_is_judged_on_its_own_visit_not_where_the_walk_passed_it_at_another_time():
    square = np.array([[0.0, 0.0], [0.5, 0.0], [0.5, 0.5], [0.0, 0.5], [0.0, 0.0]])
    # Round the square, ending 4 cm short of the goal, which it passed at its start.
    x = np.array([0.01, 0.25, 0.50, 0.50, 0.50, 0.25, 0.02, 0.00, 0.00])
    y = np.array([0.00, 0.00, 0.00, 0.25, 0.47, 0.50, 0.50, 0.25, 0.04])
    progress = np.array([0.01, 0.25, 0.50, 0.75, 0.97, 1.25, 1.48, 1.75, 1.96])
    walk = PathWalk(
        square, x, y, np.zeros(9), np.zeros(9), 0, ("forward",) * 9, 0.4, True, progress
    )
    errors = walk.waypoint_errors_m()
    assert errors == pytest.approx([0.0, 0.0, 0.03, 0.02, 0.04])
    assert walk.summary()["end_error_m"] == pytest.approx(0.04)


def test_the_body_move_is_foreseen_from_the_feet_that_stand_through_a_transition(env):
    from hexagait.gaits import tripod_from_s0
    from hexagait.steering.follow import foreseen_moves_m

    policy = tripod_from_s0()
    observation, info = env.reset(options={"state": 0})
    compared = 0
    for _ in range(12):
        action = policy(int(observation))
        before = np.array([info["x"], info["y"]])
        state = env.simulator.commanded[0]
        foreseen = foreseen_moves_m(env.scenario, env.command, state, action, [env.command])
        observation, _, _, _, info = env.step(action)
        walked = np.array([info["x"], info["y"]]) - before  # the yaw stays near 0
        if np.hypot(*foreseen[0]) > 0.03:  # a push: the stroke's 6 cm, foreseen within 1 cm
            assert np.hypot(*(walked - foreseen[0])) < 0.01
            compared += 1
    assert compared >= 4


@pytest.mark.parametrize("servo_speed", [False, True], ids=["papers-pace", "servo-speed"])
def test_a_walk_stops_on_a_corner_and_on_a_reversal_instead_of_striding_past(servo_speed):
    from hexagait.sim.playback import Playback
    from hexagait.steering.follow import STANDING, playback_env

    made = playback_env(Playback()) if servo_speed else HexapodGaitEnv()
    # Out 0.25 m, back 0.23 m (a 180 deg reversal), then a right angle.
    path = np.array([[0.0, 0.0], [0.25, 0.0], [0.02, 0.0], [0.02, 0.2]])
    errors = {}
    for name, steering in (("stops", Steering()), ("strides", Steering(landing_spacing_m=9.0))):
        walk = follow_path(
            made, path, steering, max_transitions=120, start_state=STANDING if servo_speed else 0
        )
        assert walk.reached and walk.falls == 0
        errors[name] = walk.waypoint_errors_m()
    made.close()
    # Full strides leave the corners centimetres off; shortened ones put the body on them.
    assert np.max(errors["stops"]) < 0.01 < np.max(errors["strides"][1:3])


def test_steering_rounds_the_command_and_turns_against_the_yaw_error():
    steering = Steering()
    assert steering.command(0.0, 0.0) == WalkCommand()
    left = steering.command(92.0, 0.0)
    assert left == WalkCommand.from_heading(90.0)
    turning = steering.command(0.0, 2.0)  # yawed right of the target: turn left
    assert turning.yaw == pytest.approx(0.1) and turning.vx == pytest.approx(0.9)
    assert steering.command(0.0, -90.0).yaw == pytest.approx(-steering.max_turn)
    np.testing.assert_allclose(steering.strides(), np.arange(1, 11) / 10)
    np.testing.assert_allclose(Steering(stride_step=0.3).strides(), [0.3, 0.6, 0.9, 1.0])
    held = Steering(yaw_deadband_deg=2.0)  # within the deadband the footholds do not turn
    assert held.command(0.0, -2.0) == WalkCommand() and held.command(0.0, 3.0).yaw > 0.0
    with pytest.raises(ValueError, match="yaw_deadband_deg"):
        Steering(yaw_deadband_deg=-1.0)


def test_paths_from_presets_and_csv_files(tmp_path):
    eight = preset_path("figure-eight")
    assert np.allclose(eight[0], 0.0) and np.allclose(eight[-1], 0.0, atol=1e-12)
    file = tmp_path / "path.csv"
    file.write_text("x,y\n0,0\n0.5,0.25\n", encoding="utf-8")
    assert np.array_equal(read_path(file), [[0.0, 0.0], [0.5, 0.25]])
    file.write_text("0,0\n1\n", encoding="utf-8")
    with pytest.raises(ValueError, match="every row must be x,y"):
        read_path(file)
    with pytest.raises(ValueError, match="unknown path"):
        load_path("circle")


def test_a_path_csv_that_is_not_text_is_one_sentence_naming_it(tmp_path):
    path = tmp_path / "p.csv"
    path.write_bytes(b"x,y\n\xff\xfe,1\n")
    with pytest.raises(ValueError, match=r"p\.csv: the path CSV is not UTF-8 text \(byte 4"):
        read_path(path)
