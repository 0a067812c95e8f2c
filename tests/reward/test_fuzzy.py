import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from skfuzzy_oracle import skfuzzy_simulation

from hexagait.reward import (
    DEFAULT_RULES,
    EFFICIENT_RULES,
    STRAIGHT_RULES,
    FuzzyReward,
    RuleBaseError,
    load_rules,
)

HERE = Path(__file__).parent
GAUSSIAN = HERE / "gaussian.toml"
GAPPY = HERE / "gappy.toml"


def random_inputs(reward, n, seed):
    """Uniform over each universe widened by 20% on each side: some inputs fall outside."""
    rng = np.random.default_rng(seed)
    out = {}
    for v in reward.inputs:
        lo, hi = v.universe[0], v.universe[-1]
        out[v.name] = rng.uniform(lo - 0.2 * (hi - lo), hi + 0.2 * (hi - lo), n)
    return out


def oracle_values(path, inputs):
    """skfuzzy's outputs, NaN where it drops the output (no rule fired)."""
    simulation = skfuzzy_simulation(path)
    ((name, _),) = [(k, v) for k, v in _output_names(path).items()]
    n = len(next(iter(inputs.values())))
    out = np.full(n, np.nan)
    for i in range(n):
        for key, values in inputs.items():
            simulation.input[key] = values[i]
        simulation.compute()
        if name in simulation.output:
            out[i] = simulation.output[name]
    return out


def _output_names(path):
    import tomllib

    with open(path, "rb") as handle:
        return tomllib.load(handle)["output"]


@pytest.mark.parametrize(
    ("path", "n"),
    [
        (DEFAULT_RULES, 10_000),
        (STRAIGHT_RULES, 2_000),
        (EFFICIENT_RULES, 2_000),
        (GAUSSIAN, 10_000),
        (GAPPY, 1_000),
    ],
)
def test_engine_agrees_with_skfuzzy(path, n):
    reward = FuzzyReward.from_toml(path)
    inputs = random_inputs(reward, n, seed=len(str(path)))
    expected = oracle_values(path, inputs)
    result = reward.evaluate_detailed(inputs)
    fired = ~np.isnan(expected)
    np.testing.assert_allclose(result.value[fired], expected[fired], atol=1e-6, rtol=0)
    # Where skfuzzy drops the output, hexagait reports the documented no-fire value.
    assert np.array_equal(result.no_fire, ~fired)
    assert np.all(result.value[~fired] == reward.no_fire_value)


def test_no_fire_value_and_count():
    reward = FuzzyReward.from_toml(GAPPY)
    values = reward.evaluate({"forward": np.array([0.0, 0.7, -0.7, 0.1])})
    assert values[0] == values[3] == -0.25
    assert reward.no_fire_count == 2
    default = FuzzyReward.from_toml(DEFAULT_RULES)
    assert default.no_fire_value == 0.0  # the universe's midpoint unless a file says otherwise


def test_a_sample_does_not_depend_on_its_batch():
    reward = FuzzyReward.from_toml(DEFAULT_RULES)
    inputs = random_inputs(reward, 300, seed=3)
    batch = reward.evaluate(inputs)
    one_by_one = [
        reward.evaluate({k: v[i : i + 1] for k, v in inputs.items()})[0] for i in range(300)
    ]
    np.testing.assert_array_equal(batch, one_by_one)


DEFAULT = FuzzyReward.from_toml(DEFAULT_RULES)
ROUNDING = 1e-12  # centroids are sums of floats: equal values may differ in the last bits
inputs_strategy = st.fixed_dictionaries(
    {
        "forward": st.floats(-0.09, 0.09),
        "lateral": st.floats(0.0, 0.04),
        "turn": st.floats(0.0, 20.0),
        "tilt": st.floats(0.0, 40.0),
    }
)


@settings(max_examples=300, deadline=None)
@given(inputs_strategy, st.floats(0.0, 0.05))
def test_more_forward_progress_never_earns_less(inputs, more):
    low = DEFAULT.evaluate(inputs)[0]
    high = DEFAULT.evaluate({**inputs, "forward": inputs["forward"] + more})[0]
    assert high >= low - ROUNDING


@settings(max_examples=300, deadline=None)
@given(inputs_strategy, st.sampled_from(["lateral", "turn", "tilt"]), st.floats(0.0, 1.0))
def test_more_drift_turning_or_tilt_never_earns_more(inputs, name, fraction):
    span = {"lateral": 0.03, "turn": 15.0, "tilt": 30.0}[name]
    low = DEFAULT.evaluate(inputs)[0]
    high = DEFAULT.evaluate({**inputs, name: inputs[name] + fraction * span})[0]
    assert high <= low + ROUNDING


def test_straight_rules_only_punish_turning_sooner():
    straight = load_rules("straight")
    assert straight.kind == "fuzzy"
    walk = {"forward": 0.06, "lateral": 0.0, "tilt": 0.5}
    for turn_deg in (0.0, 0.1, 5.0):  # below both penalties, and above both in full
        case = {**walk, "turn": turn_deg}
        assert straight.evaluate(case)[0] == pytest.approx(DEFAULT.evaluate(case)[0], abs=1e-12)
    half_degree = {**walk, "turn": 0.5}
    assert straight.evaluate(half_degree)[0] < DEFAULT.evaluate(half_degree)[0] - 0.1


def test_efficient_rules_rank_a_dragging_transition_below_a_stroking_one():
    efficient = load_rules("efficient")
    stroke = {"forward": 0.06, "lateral": 0.0, "turn": 0.0, "tilt": 0.5}
    for slip_m in (0.0, 0.023, 0.042):  # still, the tripod's stroke, the wave's five feet
        case = {**stroke, "slip": slip_m}
        assert efficient.evaluate(case)[0] == pytest.approx(DEFAULT.evaluate(stroke)[0], abs=1e-12)
    dragging = efficient.evaluate({**stroke, "slip": 0.063})[0]  # the sliding gait's worst
    assert dragging < DEFAULT.evaluate(stroke)[0] - 0.1
    assert dragging > efficient.evaluate({**stroke, "forward": 0.0, "slip": 0.063})[0]


def test_default_rules_rank_the_motions_as_the_paper_does():
    def reward(**kw):
        return DEFAULT.evaluate({"forward": 0.0, "lateral": 0.0, "turn": 0.0, "tilt": 0.0, **kw})[0]

    straight = reward(forward=0.06)
    assert straight > reward(forward=0.03) > reward() > reward(forward=-0.03)
    assert straight > reward(forward=0.06, tilt=10) and straight > reward(
        forward=0.06, lateral=0.02
    )
    assert straight > reward(forward=0.06, turn=8)


BASE = """
[inputs.forward]
universe = [-1.0, 1.0, 21]
terms.ahead = { mf = "trimf", params = [0.0, 0.5, 1.0] }

[output.reward]
universe = [-1.0, 1.0, 21]
terms.good = { mf = "trimf", params = [0.0, 0.5, 1.0] }

[[rules]]
if = { forward = "ahead" }
then = "good"
"""


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        (
            'if = { forward = "ahead" }',
            'if = { forward = "behind" }',
            r"rules\[0\]\.if\.forward: unknown term 'behind'",
        ),
        (
            'if = { forward = "ahead" }',
            'if = { speed = "ahead" }',
            r"rules\[0\]\.if\.speed: unknown input",
        ),
        ('then = "good"', 'then = "great"', r"rules\[0\]\.then: unknown output term 'great'"),
        (
            'mf = "trimf", params = [0.0, 0.5, 1.0] }\n\n[output',
            'mf = "trinf", params = [0.0, 0.5, 1.0] }\n\n[output',
            r"inputs\.forward\.terms\.ahead\.mf: unknown membership function 'trinf'",
        ),
        (
            "universe = [-1.0, 1.0, 21]\nterms.ahead",
            "universe = [1.0, 1.0, 21]\nterms.ahead",
            r"inputs\.forward\.universe: min 1 must be less than max 1",
        ),
        (
            "universe = [-1.0, 1.0, 21]\nterms.ahead",
            "universe = [-1.0, 1.0, 1]\nterms.ahead",
            r"inputs\.forward\.universe: needs an integer number of points >= 2",
        ),
        (
            "params = [0.0, 0.5, 1.0] }\n\n[output",
            "params = [0.0, 0.5, 2.0] }\n\n[output",
            r"inputs\.forward\.terms\.ahead\.params: parameters must lie within the universe",
        ),
        (
            "params = [0.0, 0.5, 1.0] }\n\n[output",
            "params = [0.5, 0.0, 1.0] }\n\n[output",
            r"inputs\.forward\.terms\.ahead\.params: parameters must be in non-decreasing order",
        ),
        ("[[rules]]", "[[rules]\n", "malformed TOML"),
        (
            "params = [0.0, 0.5, 1.0] }\n\n[output",
            "params = [0.0, nan, 1.0] }\n\n[output",
            r"inputs\.forward\.terms\.ahead\.params: must be finite numbers, got nan",
        ),
        (
            'terms.good = { mf = "trimf", params = [0.0, 0.5, 1.0] }',
            'terms.good = { mf = "gaussmf", params = [0.5, nan] }',
            r"output\.reward\.terms\.good\.params: must be finite numbers, got nan",
        ),
        (
            "universe = [-1.0, 1.0, 21]\nterms.ahead",
            "universe = [-inf, 1.0, 21]\nterms.ahead",
            r"inputs\.forward\.universe: bounds must be finite numbers, got -inf",
        ),
        (
            "universe = [-1.0, 1.0, 21]\nterms.good",
            "universe = [-1.0, 1.0, 21]\nno_fire = nan\nterms.good",
            r"output\.reward\.no_fire: must be a number within \[-1, 1\]",
        ),
    ],
)
def test_bad_rule_files_name_the_file_and_the_key(tmp_path, old, new, message):
    path = tmp_path / "bad.toml"
    assert old in BASE
    path.write_text(BASE.replace(old, new, 1))
    with pytest.raises(RuleBaseError, match=message) as error:
        FuzzyReward.from_toml(path)
    assert str(error.value).startswith(str(path))


def test_an_output_term_no_rule_uses_warns(tmp_path):
    path = tmp_path / "unused.toml"
    path.write_text(
        BASE.replace(
            "terms.good =", 'terms.bad = { mf = "trimf", params = [-1.0, -0.5, 0.0] }\nterms.good ='
        )
    )
    with pytest.warns(UserWarning, match=r"output\.reward\.terms\.bad: no rule uses this term"):
        FuzzyReward.from_toml(path)


def test_the_default_rules_load_without_warnings():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        FuzzyReward.from_toml(DEFAULT_RULES)


def test_missing_or_unknown_inputs_are_refused():
    with pytest.raises(ValueError, match=r"missing \['tilt'\]"):
        DEFAULT.evaluate({"forward": 0.0, "lateral": 0.0, "turn": 0.0})
    with pytest.raises(ValueError, match="NaN"):
        DEFAULT.evaluate({"forward": np.nan, "lateral": 0.0, "turn": 0.0, "tilt": 0.0})


def test_rule_files_that_are_no_utf8_text_or_too_large_are_refused(tmp_path):
    latin = tmp_path / "latin.toml"
    latin.write_bytes(BASE.replace("ahead", "voil\xe0").encode("latin-1"))
    with pytest.raises(RuleBaseError, match=r"latin\.toml: the rule file is not UTF-8 text"):
        FuzzyReward.from_toml(latin)
    bom = tmp_path / "bom.toml"
    bom.write_bytes(b"\xef\xbb\xbf" + BASE.encode())
    assert FuzzyReward.from_toml(bom).input_names == ("forward",)
    huge = tmp_path / "huge.toml"
    huge.write_text(
        BASE
        + "\n".join('[[rules]]\nif = { forward = "ahead" }\nthen = "good"' for _ in range(40_000))
    )
    with pytest.raises(RuleBaseError, match="is over 1,000,000 bytes"):
        FuzzyReward.from_toml(huge)


def test_a_file_with_crisp_and_fuzzy_tables_is_refused(tmp_path):
    both = tmp_path / "both.toml"
    both.write_text("[crisp]\nforward_gain = 5.0\n" + BASE)
    with pytest.raises(RuleBaseError, match="has a \\[crisp\\] table and fuzzy tables"):
        load_rules(both)
    nan = tmp_path / "nan.toml"
    nan.write_text("[crisp]\nforward_gain = nan\n")
    with pytest.raises(
        RuleBaseError, match=r"crisp\.forward_gain: must be a finite number, got nan"
    ):
        load_rules(nan)
