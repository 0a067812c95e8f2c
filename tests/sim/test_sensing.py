import numpy as np
import pytest

from hexagait import states as st
from hexagait.robot.command import WalkCommand
from hexagait.robot.geometry import DEFAULT_GEOMETRY as G
from hexagait.sim.sensing import sense_states, stroke_frame, wrap_deg, yaw_rad_from_quat


def test_sense_states_by_force_threshold_and_foot_position():
    frame = stroke_frame(G)
    force = np.array([[5.0, 0.2, 3.0, 0.0, 2.0, 1.0]])
    feet = frame.neutral_xy.copy()
    feet[:, 0] += [0.02, 0.02, -0.02, 0.0, -0.01, 0.03]
    feet[:, 1] += 0.05  # sideways offsets do not count straight ahead
    sensed = sense_states(force, feet[None], frame, threshold_n=0.5)
    # L2 touches with 0.2 N only: below the threshold, so it counts as lifted.
    assert st.state_string(int(sensed[0])) == "FLBLBF"


def test_sensed_front_and_back_follow_the_commands_stroke():
    # Crab walking left: FRONT is to the left of neutral (+y), whatever x says.
    frame = stroke_frame(G, WalkCommand.parse("left"))
    np.testing.assert_allclose(frame.axes, np.tile([0.0, 1.0], (6, 1)), atol=1e-12)
    feet = frame.neutral_xy + np.array([0.03, 0.0])
    feet[:3, 1] += 0.01
    feet[3:, 1] -= 0.01
    sensed = sense_states(np.full((1, 6), 2.0), feet[None], frame, threshold_n=0.5)
    assert st.state_string(int(sensed[0])) == "FFFBBB"


def test_yaw_from_quaternion_and_wrap():
    half = np.radians(170.0) / 2
    assert np.degrees(yaw_rad_from_quat(np.array([np.cos(half), 0, 0, np.sin(half)]))) == (
        pytest.approx(170.0)
    )
    np.testing.assert_allclose(
        wrap_deg(np.array([190.0, -190.0, 180.0, 10.0])), [-170, 170, 180, 10]
    )


def test_foot_slip_is_zero_holding_a_pose_and_a_dragged_foot_slides():
    import numpy as np

    from hexagait import states as st
    from hexagait.facts import SLIP_THRESHOLD_M
    from hexagait.sim.simulator import TransitionSimulator

    sim = TransitionSimulator(2)
    sim.reset(np.arange(2), np.full(2, st.parse_state("FBFBFB")))
    held = sim.step(np.full(2, st.parse_state("FBFBFB")))
    assert held.foot_slip_m.max() < 1e-6  # zero but for float noise (1e-9 m)
    dragged = sim.step(np.array([st.parse_state("FFFBFB"), st.parse_state("FBFBFB")]))
    l2 = st.LEGS.index("L2")
    assert dragged.foot_slip_m[0, l2] > SLIP_THRESHOLD_M  # L2 dragged BACK -> FRONT
    assert np.all(np.delete(dragged.foot_slip_m[0], l2) < SLIP_THRESHOLD_M)
    assert dragged.foot_slip_m[1].max() < 1e-6  # still holding


def test_foot_slip_rotates_the_feet_as_mujoco_does():
    import mujoco
    import numpy as np

    from hexagait.sim.sensing import loaded_steps_m

    rng = np.random.default_rng(3)
    qpos = rng.normal(size=(2, 5, 7))
    qpos[..., 3:7] /= np.linalg.norm(qpos[..., 3:7], axis=-1, keepdims=True)
    feet = rng.normal(size=(2, 5, 6, 3))
    loaded = rng.random((2, 5, 6)) > 0.3
    world = np.empty((2, 5, 6, 3))
    for n, k, leg in np.ndindex(2, 5, 6):
        mujoco.mju_rotVecQuat(world[n, k, leg], feet[n, k, leg], qpos[n, k, 3:7])
    world += qpos[:, :, None, :3]
    step = np.linalg.norm(np.diff(world[..., :2], axis=1), axis=-1)
    expected = np.where(loaded[:, 1:] & loaded[:, :-1], step, 0.0)
    np.testing.assert_allclose(loaded_steps_m(qpos, feet, loaded), expected, rtol=1e-12, atol=1e-12)


def test_holding_a_pose_does_no_work_and_a_dragged_foot_loses_some_to_friction():
    import numpy as np

    from hexagait import states as st
    from hexagait.sim.sensing import SensorLayout
    from hexagait.sim.simulator import TransitionSimulator

    sim = TransitionSimulator(2)
    sim.reset(np.arange(2), np.full(2, st.parse_state("FBFBFB")))
    held = sim.step(np.full(2, st.parse_state("FBFBFB")))
    for work in (held.actuator_work_j, held.positive_work_j, held.friction_work_j):
        np.testing.assert_allclose(work, 0.0, atol=1e-3)
    # Holding is not free for a battery: every torque costs its copper loss, (tau / k)^2 R.
    torque = sim.last_sensordata[0][:, SensorLayout.of(sim.model).actuator_force]
    copper_j = float(np.sum(torque**2) * 8.0 * sim.model.opt.timestep)  # k = 1 N·m/A, R = 8 ohm
    assert held.electrical_energy_j[0] == pytest.approx(copper_j, rel=0.02)
    assert held.electrical_energy_j[0] > 1.0  # 7.5 W standing on six feet: 3 J in 0.4 s
    dragged = sim.step(np.array([st.parse_state("FFFBFB"), st.parse_state("FBFBFB")]))
    assert dragged.friction_work_j[0] > 0.05  # L2 dragged BACK -> FRONT under load
    assert dragged.positive_work_j[0] > dragged.friction_work_j[0]
    assert dragged.positive_work_j[0] >= dragged.actuator_work_j[0] > 0.0
    np.testing.assert_allclose(dragged.positive_work_j[1], 0.0, atol=1e-3)  # still holding


def test_servo_work_standing_up_is_the_weight_raised_plus_the_losses():
    """Lifting the robot off its belly onto six feet: the servos' net work is m g dh of
    every body plus what the joints' damping and the feet's friction took, within 5%
    (at a 1 ms physics step; the implicit integrator's damping error grows with the step,
    to 7% at the default 5 ms)."""
    import mujoco
    import numpy as np

    from hexagait import states as st
    from hexagait.sim.config import SimConfig
    from hexagait.sim.sensing import SensorLayout
    from hexagait.sim.simulator import TransitionSimulator

    sim = TransitionSimulator(1, SimConfig(timestep_s=0.001))
    model, data = sim.model, mujoco.MjData(sim.model)

    def potential_j(qpos: np.ndarray) -> float:
        data.qpos[:] = qpos
        mujoco.mj_kinematics(model, data)
        return float(np.sum(model.body_mass * -model.opt.gravity[2] * data.xipos[:, 2]))

    sim.reset(np.array([0]), np.array([0]))  # s0: on the belly, every leg lifted
    before = sim.physics[0, 1 : 1 + model.nq].copy()
    m = sim.step(np.array([st.parse_state("FFFFFF")]))
    after = sim.last_trajectory[0, -1, 1 : 1 + model.nq]
    raised_j = potential_j(after) - potential_j(before)
    assert raised_j > 0.9  # the body rose about 5 cm: 2 kg g 0.05 m
    velocity = sim.last_sensordata[0][:, SensorLayout.of(model).actuator_velocity]
    damping = model.dof_damping[model.jnt_dofadr[model.actuator_trnid[:, 0]]]  # by actuator
    damped_j = float(np.sum(damping * velocity**2) * model.opt.timestep)
    expected_j = raised_j + damped_j + m.friction_work_j[0]
    assert m.actuator_work_j[0] == pytest.approx(expected_j, rel=0.05)
    assert m.electrical_energy_j[0] > m.positive_work_j[0]  # the work plus copper losses


def test_the_heading_gathered_counts_from_the_reset_and_only_where_the_command_holds_it():
    import numpy as np

    from hexagait import states as st
    from hexagait.gaits import GAITS, cycle_states
    from hexagait.robot.command import WalkCommand
    from hexagait.scenario import Scenario
    from hexagait.sim.simulator import TransitionSimulator

    tripod = cycle_states(GAITS["tripod"])
    for command, holds in (
        (WalkCommand.parse("forward"), True),
        (WalkCommand.parse("turn-left"), False),
    ):
        sim = TransitionSimulator(1, scenario=Scenario().with_command(command))
        sim.reset(np.array([0]), np.array([st.parse_state("FBFBFB")]))
        for action in tripod * 2:
            m = sim.step(np.array([action]))
            expected = wrap_deg(m.yaw_deg) if holds else np.zeros(1)
            np.testing.assert_allclose(m.heading_error_deg, expected)
        assert holds or abs(m.yaw_deg[0]) > 5.0  # it did turn, and no heading error was counted


def test_the_ground_slope_is_the_plane_through_the_loaded_feet():
    from scipy.spatial.transform import Rotation

    from hexagait.sim.sensing import ground_slope_deg, rotate_by_quat

    turns = Rotation.random(4, random_state=1)
    vectors = np.random.default_rng(0).normal(size=(4, 6, 3))
    wxyz = np.roll(turns.as_quat(), 1, axis=1)
    expected = np.stack([turns[i].apply(vectors[i]) for i in range(4)])
    np.testing.assert_allclose(rotate_by_quat(wxyz, vectors), expected, atol=1e-12)
    # Feet on a plane rising 10 deg along x; one foot off it and unloaded does not count.
    xy = np.array([[0.2, 0.15], [0.0, 0.2], [-0.2, 0.15], [0.2, -0.15], [0.0, -0.2], [-0.2, -0.15]])
    z = np.tan(np.radians(10.0)) * xy[:, 0] - 0.07
    feet = np.concatenate([xy, z[:, None]], axis=1)[None].copy()
    feet[0, 5, 2] += 0.05
    loaded = np.array([[True] * 5 + [False]])
    level = np.array([[0.0, 0.0, 0.08, 1.0, 0.0, 0.0, 0.0]])
    assert ground_slope_deg(level, feet, loaded)[0] == pytest.approx(10.0, abs=1e-9)
    assert ground_slope_deg(level, feet, np.zeros((1, 6), dtype=bool))[0] == 0.0


def test_work_and_slip_read_after_the_next_step_are_their_own_transitions():
    """They are computed where first read, from arrays the simulator's next step
    overwrites: a measurement still held then is settled first."""
    from dataclasses import fields

    from hexagait.facts import SLIP_THRESHOLD_M
    from hexagait.sim.sensing import WorkAndSlip
    from hexagait.sim.simulator import TransitionSimulator

    names = [f.name for f in fields(WorkAndSlip)]
    hold, drag = st.parse_state("FBFBFB"), np.array([st.parse_state("FFFBFB")] * 2)
    read_at_once, read_after = TransitionSimulator(2), TransitionSimulator(2)
    for sim in (read_at_once, read_after):
        sim.reset(np.arange(2), np.full(2, hold))
    dragged = read_at_once.step(drag)
    expected = {name: getattr(dragged, name).copy() for name in names}
    held = read_after.step(drag)
    assert not held.work.settled
    read_after.step(np.full(2, hold))  # its rollout overwrites the arrays of the drag
    assert held.work.settled
    for name in names:
        np.testing.assert_array_equal(getattr(held, name), expected[name])
    assert expected["foot_slip_m"].max() > SLIP_THRESHOLD_M  # the drag's, not the hold's
