import mujoco
import numpy as np
import pytest

from hexagait import states as st
from hexagait.robot.geometry import DEFAULT_GEOMETRY as G
from hexagait.robot.tables import ik_table
from hexagait.sim.config import SimConfig
from hexagait.sim.simulator import TransitionSimulator, interpolation_matrix

STAND = st.parse_state("FBFBFB")


@pytest.fixture(scope="module")
def sim():
    return TransitionSimulator(4)


def test_interpolation_matrix_spreads_waypoints_and_ends_on_the_last():
    w = interpolation_matrix(16, 60)
    np.testing.assert_allclose(w.sum(axis=1), 1.0)
    assert w[-1, -1] == 1.0
    assert np.all(np.diff(w @ np.arange(16)) > 0)


def test_controls_run_from_the_last_commanded_pose_to_the_target(sim):
    controls = sim.controls(np.array([STAND, 0]), np.array([0, STAND]))
    assert controls.shape == (2, sim.substeps_per_transition, 18)
    np.testing.assert_allclose(controls[:, -1], ik_table()[[0, STAND]], atol=1e-12)
    step = np.abs(np.diff(controls, axis=1)).max()
    assert step < np.radians(2.0)  # smooth servo targets, no jumps


def test_state_zero_leaves_the_body_on_the_floor_not_fallen(sim):
    sim.reset(np.arange(4), np.zeros(4, dtype=int))
    m = sim.step(np.zeros(4, dtype=int))
    np.testing.assert_allclose(m.height, G.body_thickness_m / 2, atol=0.002)
    assert not m.fallen.any() and not m.unstable.any()
    assert np.all(m.sensed_state == 0)
    assert m.body_contact.all() and m.body_on_floor.all()


def test_standing_up_from_s0_reaches_the_commanded_state(sim):
    sim.reset(np.arange(4), np.zeros(4, dtype=int))
    m = sim.step(np.full(4, STAND))
    assert np.all(m.sensed_state == STAND)
    np.testing.assert_allclose(m.height, G.body_height_m, atol=0.005)
    # It started on its belly: contact, but standing up is not lying on the floor.
    assert m.body_contact.all() and not m.body_on_floor.any()


def test_holding_a_stable_state_keeps_x_within_a_millimetre(sim):
    sim.reset(np.arange(4), np.full(4, STAND))
    for _ in range(5):
        m = sim.step(np.full(4, STAND))
        assert np.all(np.abs(m.dx) < 0.001)
        assert np.all(m.sensed_state == STAND)


def test_commanded_and_sensed_states_can_differ(sim):
    # One foot on the ground cannot carry the robot: it ends on its belly.
    sim.reset(np.arange(4), np.zeros(4, dtype=int))
    one_leg = st.parse_state("FLLLLL")
    m = sim.step(np.full(4, one_leg))
    assert np.all(m.commanded_state == one_leg)
    assert np.all(m.sensed_state != one_leg)


@pytest.mark.parametrize("poison", [np.nan, 1e12])
def test_diverged_robot_is_flagged_unstable_and_left_to_the_env(poison):
    sim = TransitionSimulator(3)
    sim.reset(np.arange(3), np.full(3, STAND))
    clean = TransitionSimulator(3)
    clean.reset(np.arange(3), np.full(3, STAND))
    sim.physics[1, 1 + sim.model.nq :] = poison  # every velocity
    m = sim.step(np.full(3, STAND))
    expected = clean.step(np.full(3, STAND))
    assert m.unstable.tolist() == [False, True, False]
    assert m.dx[1] == 0.0 and m.dy[1] == 0.0 and m.forward[1] == 0.0
    # The simulator reports; it does not reset (the environment decides that).
    rest, _ = sim.rest_states(np.array([0]))
    assert not np.array_equal(sim.physics[1], rest[0]) and sim.commanded[1] == STAND
    # The other robots are untouched, bit for bit.
    np.testing.assert_array_equal(sim.physics[[0, 2]], clean.physics[[0, 2]])
    np.testing.assert_array_equal(m.x[[0, 2]], expected.x[[0, 2]])


def test_same_actions_give_identical_physics_whatever_the_threads():
    def run(threads):
        sim = TransitionSimulator(6, SimConfig(threads=threads))
        rng = np.random.default_rng(0)
        out = []
        for _ in range(6):
            sim.step(rng.integers(0, st.N_STATES, 6))
            out.append(sim.physics.copy())
        return np.array(out)

    np.testing.assert_array_equal(run(1), run(2))


def test_rollout_equals_a_plain_mj_step_loop():
    sim = TransitionSimulator(1)
    sim.reset(np.array([0]), np.array([STAND]))
    initial = sim.physics[0].copy()
    target = st.parse_state("BLBLBL")
    controls = sim.controls(sim.commanded, np.array([target]))[0]
    sim.step(np.array([target]))
    data = mujoco.MjData(sim.model)
    mujoco.mj_setState(sim.model, data, initial, mujoco.mjtState.mjSTATE_FULLPHYSICS)
    for ctrl in controls:
        data.ctrl[:] = ctrl
        mujoco.mj_step(sim.model, data)
    final = np.empty_like(initial)
    mujoco.mj_getState(sim.model, data, final, mujoco.mjtState.mjSTATE_FULLPHYSICS)
    np.testing.assert_array_equal(sim.physics[0], final)


def test_bad_actions_are_refused(sim):
    with pytest.raises(ValueError, match="expected 4 actions"):
        sim.step(np.zeros(3, dtype=int))
    with pytest.raises(ValueError, match=r"0\.\.728"):
        sim.step(np.full(4, 729))


def test_config_validates_and_derives_substeps():
    config = SimConfig(move_s=0.3, settle_s=0.1, timestep_s=0.005)
    assert (config.move_substeps, config.settle_substeps) == (60, 20)
    assert config.transition_s == pytest.approx(0.4)
    with pytest.raises(ValueError, match="unknown integrator"):
        SimConfig(integrator="leapfrog")
    with pytest.raises(ValueError, match=r"timestep_s must be at least 1e-05, got 0\.0"):
        SimConfig(timestep_s=0.0)


def _walk_x(sim, robot, transitions=6):
    """The scripted tripod from s0 on every robot; robot ``robot``'s x after each step."""
    from hexagait.gaits import gait_from_s0

    script = gait_from_s0("tripod")
    sim.reset(np.arange(sim.n_robots), np.zeros(sim.n_robots, dtype=int))
    xs = []
    for _ in range(transitions):
        m = sim.step(np.full(sim.n_robots, script(0)))
        xs.append(m.x[robot])
    return np.array(xs)


def test_a_robot_given_its_own_ground_walks_as_on_a_simulator_built_on_it():
    from hexagait.scenario import Scenario
    from hexagait.terrain import Terrain

    base, own = Terrain("rough", 0.0, 1), Terrain("steps", 0.6, 2)
    mixed = TransitionSimulator(2, scenario=Scenario().with_terrain(base))
    mixed.set_terrain(np.array([1]), [own])
    alone = TransitionSimulator(1, scenario=Scenario().with_terrain(own))
    try:
        np.testing.assert_array_equal(_walk_x(mixed, 1), _walk_x(alone, 0))
        assert mixed.terrain_of == [base, own]
        with pytest.raises(ValueError, match="all walk a heightfield or all the plane"):
            mixed.set_terrain(np.array([0]), [Terrain()])
    finally:
        mixed.close()
        alone.close()
