import dataclasses

import numpy as np
import pytest

from hexagait.env import HexapodGaitEnv
from hexagait.reward import (
    DEFAULT_RULES,
    FuzzyReward,
    MeasuredReward,
    measured_inputs,
    resolve_reward,
    total,
)
from hexagait.robot.geometry import DEFAULT_GEOMETRY
from hexagait.sim.simulator import TransitionSimulator
from hexagait.states import parse_state


@pytest.fixture(scope="module")
def standing_walk():
    sim = TransitionSimulator(2)
    sim.reset(np.arange(2), np.full(2, parse_state("FBFBFB")))
    return sim.step(np.full(2, parse_state("BLBLBL")))  # a propulsive stroke


def test_floor_applies_to_falls_unstable_steps_and_body_contact(standing_walk):
    reward = MeasuredReward(FuzzyReward.from_toml(DEFAULT_RULES))
    clean = reward(standing_walk)
    assert np.all(clean["floor"] == 0.0) and np.all(total(clean) > 0.0)
    inputs = {
        k: v for k, v in measured_inputs(standing_walk).items() if k in reward.rules.input_names
    }
    np.testing.assert_array_equal(total(clean), reward.rules.evaluate(inputs))
    fell = dataclasses.replace(standing_walk, fallen=np.array([True, False]))
    parts = reward(fell)
    assert total(parts)[0] == -1.0 and total(parts)[1] == total(clean)[1]
    dragged = dataclasses.replace(standing_walk, body_on_floor=np.array([False, True]))
    assert total(reward(dragged))[1] == -1.0


def test_env_reports_the_fuzzy_reward_and_its_parts():
    env = HexapodGaitEnv(reward="fuzzy")
    env.reset(options={"state": "FBFBFB"})
    _, reward, _, _, info = env.step(parse_state("BLBLBL"))
    assert reward == pytest.approx(info["reward_fuzzy"] + info["reward_floor"])
    assert reward > 0.0 and info["reward_floor"] == 0.0 and info["forward"] > 0.04


def test_resolve_reward_kinds_and_errors(tmp_path):
    for kind in ("fuzzy", "crisp", "forward"):
        assert callable(resolve_reward(kind, DEFAULT_GEOMETRY))
    assert callable(resolve_reward(str(DEFAULT_RULES), DEFAULT_GEOMETRY))
    with pytest.raises(ValueError, match="unknown reward 'sparkly'"):
        resolve_reward("sparkly", DEFAULT_GEOMETRY)
    with pytest.raises(ValueError, match="cannot read"):
        resolve_reward(str(tmp_path / "absent.toml"), DEFAULT_GEOMETRY)
