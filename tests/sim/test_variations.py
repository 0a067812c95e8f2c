"""Physics variations change the physics they claim, per robot, deterministically."""

import numpy as np
import pytest

from hexagait.env import HexapodGaitVectorEnv
from hexagait.facts import PHYSICS_RANGES
from hexagait.learning.config import TrainConfig
from hexagait.robot.tables import ik_table
from hexagait.scenario import Physics, Scenario
from hexagait.sim.simulator import TransitionSimulator
from hexagait.states import parse_state

STAND = parse_state("FBFBFB")


def _height_at_rest(simulator, robots):
    physics, _ = simulator.rest_states(
        np.full(len(robots), STAND), [simulator.physics_of[r] for r in robots]
    )
    return physics[:, 3]  # qpos z


def test_a_heavier_robot_sinks_more_and_a_servo_past_its_torque_gives_way():
    simulator = TransitionSimulator(4)
    variations = [Physics(mass=1.5), Physics(strength=0.6), Physics(strength=0.15)]
    simulator.set_physics(np.array([1, 2, 3]), variations)
    nominal, heavy, strong_enough, weak = _height_at_rest(simulator, [0, 1, 2, 3])
    assert heavy < nominal - 1e-4
    # on six feet a femur needs about 0.35 N·m: 0.6 of stall (0.9) holds like a full
    # servo, 0.15 of stall (0.225) gives way
    assert strong_enough == pytest.approx(nominal, abs=1e-5)
    assert weak < nominal - 0.005


def test_lower_friction_slides_further():
    simulator = TransitionSimulator(2)
    simulator.set_physics(np.array([1]), [Physics(friction=0.3)])
    simulator.reset(np.arange(2), np.full(2, STAND))
    nq = simulator.model.nq
    simulator.physics[:, 1 + nq] = 0.5  # pushed forward at 0.5 m/s, standing on six feet
    result = simulator.step(np.full(2, STAND))
    assert result.x[1] > result.x[0] + 0.002


def test_latency_holds_the_old_targets_first():
    simulator = TransitionSimulator(2)
    simulator.set_physics(np.array([1]), [Physics(latency_s=0.04)])
    simulator.reset(np.arange(2), np.full(2, STAND))
    simulator.step(np.full(2, parse_state("BLBLBL")))
    joints = simulator.last_trajectory[:, :, 1 + 7 : 1 + 25]
    moved = np.abs(joints - joints[:, :1]).max(axis=2)
    assert moved[1, 6] < 0.2 * moved[0, 6]  # 30 ms in, the delayed robot has barely moved
    target = ik_table()[parse_state("BLBLBL")]
    assert np.abs(joints[:, -1] - target).max() < 0.02  # both arrive by the end


def test_sensor_noise_changes_what_is_sensed_and_is_seeded():
    def sensed(seed):
        scenario = Scenario(physics=Physics(sensor_noise_n=5.0))
        simulator = TransitionSimulator(16, scenario=scenario, seed=seed)
        simulator.reset(np.arange(16), np.full(16, STAND))
        return simulator.step(np.full(16, parse_state("BLBLBL"))).sensed_state

    assert np.array_equal(sensed(0), sensed(0))
    assert not np.array_equal(sensed(0), sensed(1))
    clean = TransitionSimulator(1)
    clean.reset(np.arange(1), np.array([STAND]))
    assert np.any(sensed(0) != clean.step(np.array([parse_state("BLBLBL")])).sensed_state[0])


def test_physics_strings_and_bounds():
    assert Physics.parse("friction=0.7, mass=1.2") == Physics(friction=0.7, mass=1.2)
    assert str(Physics(friction=0.7)) == "friction=0.7" and str(Physics()) == "nominal"
    with pytest.raises(ValueError, match=r"physics friction must be within 0\.05\.\.3"):
        Physics.parse("friction=9")
    with pytest.raises(ValueError, match="names friction, mass"):
        Physics.parse("gravity=2")
    with pytest.raises(ValueError, match="must be a number"):
        Physics.parse("mass=heavy")
    for span in PHYSICS_RANGES.values():
        assert span.bounds[0] <= span.low < span.high <= span.bounds[1] and span.source


def test_the_scenario_carries_physics_into_config_toml(tmp_path):
    config = TrainConfig.resolve("default", physics="friction=0.6", randomize_physics=True)
    assert config.scenario.physics == Physics(friction=0.6) and config.curriculum.randomize_physics
    path = tmp_path / "config.toml"
    config.save(path)
    assert TrainConfig.load(path) == config


def test_domain_randomisation_draws_per_robot_and_episode():
    def run():
        env = HexapodGaitVectorEnv(4, "forward", max_episode_steps=1, randomize_physics=True)
        env.reset(seed=3)
        first = list(env.simulator.physics_of)
        env.step(np.full(4, STAND))  # every episode ends: each robot draws again
        second = list(env.simulator.physics_of)
        arrays = env.state_arrays()
        env.close()
        return first, second, arrays

    first, second, arrays = run()
    assert len(set(first)) == 4 and not set(first) & set(second)
    for p in first:
        for name, span in PHYSICS_RANGES.items():
            assert span.low <= getattr(p, name) <= span.high
    again, _, _ = run()
    assert again == first  # the same seed draws the same
    restored = HexapodGaitVectorEnv(4, "forward", max_episode_steps=1, randomize_physics=True)
    restored.reset(seed=3)
    restored.load_state(arrays)
    assert restored.simulator.physics_of == second  # a resumed run has the same robots


def test_old_checkpoints_without_the_new_counters_load():
    env = HexapodGaitVectorEnv(2, "forward")
    env.reset(seed=0)
    arrays = env.state_arrays()
    old = {k: v for k, v in arrays.items() if k not in ("simulator_steps", "episode_count")}
    env.load_state(old)
    assert env.simulator.steps == 0


def test_a_reset_can_give_each_robot_its_physics():
    env = HexapodGaitVectorEnv(2, "forward")
    env.reset(seed=0, options={"physics": [Physics(), Physics(mass=1.2)]})
    assert env.simulator.physics_of == [Physics(), Physics(mass=1.2)]
    env.reset(seed=0, options={"physics": Physics(friction=0.8)})
    assert env.simulator.physics_of == [Physics(friction=0.8)] * 2
    env.reset(seed=0)
    assert env.simulator.physics_of == [Physics()] * 2
    with pytest.raises(ValueError, match=r"a Physics or 2 of them"):
        env.reset(options={"physics": [Physics()]})
    env.close()
