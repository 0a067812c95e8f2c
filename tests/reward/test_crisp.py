import numpy as np
import pytest

from hexagait.reward import DEFAULT_CRISP, CrispReward, RuleBaseError, load_rules


def test_crisp_reward_is_the_weighted_sum_clipped():
    crisp = CrispReward.from_toml(DEFAULT_CRISP)
    value = crisp.evaluate({"forward": 0.06, "lateral": 0.01, "turn": 2.0, "tilt": 5.0})[0]
    assert value == pytest.approx(10 * 0.06 - 20 * 0.01 - 0.05 * 2 - 0.02 * 5)
    assert crisp.evaluate({"forward": -1.0, "lateral": 0, "turn": 0, "tilt": 0})[0] == -1.0
    assert crisp.output_range == (-1.0, 1.0)


def test_load_rules_tells_crisp_from_fuzzy():
    assert load_rules(DEFAULT_CRISP).kind == "crisp"


def test_bad_crisp_file(tmp_path):
    path = tmp_path / "c.toml"
    path.write_text("[crisp]\nforward_gain = 'fast'\n")
    with pytest.raises(RuleBaseError, match=r"crisp\.forward_gain: must be a number"):
        CrispReward.from_toml(path)
    path.write_text("[crisp]\nspeed = 1.0\n")
    with pytest.raises(RuleBaseError, match=r"crisp\.speed: unknown key"):
        CrispReward.from_toml(path)
    assert np.isfinite(
        CrispReward().evaluate({"forward": 0, "lateral": 0, "turn": 0, "tilt": 0})
    ).all()
