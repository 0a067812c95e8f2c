import numpy as np

from hexagait import states as st
from hexagait.env import HexapodGaitEnv
from hexagait.gaits import GAITS, cycle_states
from hexagait.scenario import Scenario
from hexagait.sim.simulator import TransitionSimulator

TRIPOD = cycle_states(GAITS["tripod"])


def walk(sim, start, cycles=3):
    sim.reset(np.array([0]), np.array([st.parse_state(start)]))
    out = []
    for _ in range(cycles):
        for action in TRIPOD:
            out.append(sim.step(np.array([action])))
    return out


def test_a_missing_leg_is_always_sensed_lifted():
    sim = TransitionSimulator(1, scenario=Scenario.build({"L2": "missing"}))
    leg = st.LEGS.index("L2")
    for m in walk(sim, "FBFBFB"):
        assert st.decode(int(m.sensed_state[0]))[leg] == st.LegState.LIFTED
        assert m.foot_force_n[0, leg] == 0.0
        assert (
            m.commanded_state[0] != m.sensed_state[0]
            or st.decode(int(m.commanded_state[0]))[leg] == 0
        )


def test_a_stuck_leg_holds_its_joints_whatever_is_commanded():
    sim = TransitionSimulator(1, scenario=Scenario.build({"R1": "stuck"}))
    column = 1 + 7 + 3 * st.LEGS.index("R1")
    walk(sim, "FBFBFB", cycles=1)
    held = sim.physics[0, column : column + 3].copy()
    walk_on = [sim.step(np.array([action])) for action in TRIPOD * 2]
    assert walk_on[-1].x[0] != 0.0
    np.testing.assert_allclose(sim.physics[0, column : column + 3], held, atol=0.02)


def test_a_stuck_leg_is_sensed_where_it_is_stuck_whatever_it_is_told():
    sim = TransitionSimulator(1, scenario=Scenario.build({"R1": "stuck"}))
    sim.reset(np.array([0]), np.array([st.parse_state("FBFBFB")]))  # R1 stuck at BACK
    for command in ("FBFFFB", "FBFLFB", "FBFFFB", "FBFBFB", "FBFLFB"):
        m = sim.step(np.array([st.parse_state(command)]))
        assert st.state_string(int(m.sensed_state[0]))[3] == "B", command


def test_a_leg_stuck_in_a_state_holds_that_pose_from_the_start_whatever_is_commanded():
    from hexagait.robot.footholds import leg_state_angles_rad

    for letter, state in (("F", st.LegState.FRONT), ("B", st.LegState.BACK), ("L", 0)):
        sim = TransitionSimulator(1, scenario=Scenario.build({"L1": f"stuck:{letter}"}))
        pose = leg_state_angles_rad(sim.geometry)[0, state]
        sim.reset(np.array([0]), np.array([st.parse_state("LBLBLB")]))
        assert st.state_string(int(sim.commanded[0]))[0] == letter
        steps = walk(sim, "FBFBFB", cycles=2)
        np.testing.assert_allclose(sim.physics[0, 8:11], pose, atol=0.05)
        assert sim.commanded[0] == sim.scenario.pin(np.array([TRIPOD[-1]]))[0]
        if letter != "L":  # a foot held on the ground is sensed there; a lifted one may
            # touch down as the body sags onto that corner
            assert all(st.state_string(int(m.sensed_state[0]))[0] == letter for m in steps[1:])


def test_a_weak_leg_has_a_fraction_of_the_torque():
    sim = TransitionSimulator(1, scenario=Scenario.build({"L1": "weak:0.3"}))
    forces = sim.model.actuator_forcerange[:, 1]
    np.testing.assert_allclose(forces[:3], 1.5 * 0.3)
    np.testing.assert_allclose(forces[3:], 1.5)


def test_env_takes_faults():
    env = HexapodGaitEnv(scenario=Scenario.build({"L2": "missing"}))
    env.reset(options={"state": "FBFBFB"})
    _, _, _, _, info = env.step(st.parse_state("BLBLBL"))
    assert st.state_string(info["sensed_state"])[1] == "L"


def test_the_reference_tripod_is_the_healthy_robots():
    from hexagait.analysis.evaluate import evaluate_agent
    from hexagait.gaits import tripod_from_s0
    from hexagait.learning.agent import make_agent
    from hexagait.learning.config import preset_config
    from hexagait.walk import walk_policy

    config = preset_config("default", scenario=Scenario.build(["L2:missing"]))
    evaluation = evaluate_agent(make_agent(config), config, transitions=24)
    healthy = walk_policy(HexapodGaitEnv(), tripod_from_s0(), 24).speed_m_s()
    broken = walk_policy(HexapodGaitEnv(scenario=config.scenario), tripod_from_s0(), 24)
    assert evaluation["tripod"]["speed_m_s"] == healthy > 0.05
    assert evaluation["faults"] == ["L2:missing"]
    assert broken.speed_m_s() < 0.5 * healthy  # the broken robot's own tripod
