"""Every input a user types or writes either runs or is refused in one sentence (exit code 2
at the CLI), never a traceback: a property over configuration files and the ``--physics``,
``--command``, ``--terrain`` and ``--fault`` texts."""

import dataclasses
import math

import tomli_w
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from hexagait.cli import app
from hexagait.facts import PHYSICS_RANGES
from hexagait.learning.config import TrainConfig
from hexagait.robot.command import COMMAND_NAMES
from hexagait.robot.legs import LEGS
from hexagait.scenario import FAULT_KINDS
from hexagait.sim.config import SimConfig
from hexagait.terrain import TERRAIN_KINDS

runner = CliRunner()

TRAIN_KEYS = [f.name for f in dataclasses.fields(TrainConfig) if f.name not in ("sim", "scenario")]
SIM_KEYS = [f.name for f in dataclasses.fields(SimConfig)]

values = st.one_of(
    st.booleans(),
    st.integers(min_value=-(2**70), max_value=2**70),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0, 1, 2, 8, 64, 2048, 8192, 0.5, "false", "true", "many", "", "fuzzy"]),
    st.text(max_size=8),
    st.lists(st.integers(-3, 3), max_size=3),
)


def table(keys):
    names = st.one_of(st.sampled_from(keys), st.text(min_size=1, max_size=6))
    return st.dictionaries(names, values, max_size=4)


def number_text():
    return st.one_of(
        st.floats(allow_nan=True, allow_infinity=True).map(repr),
        st.integers(-5, 5).map(str),
        st.sampled_from(["", "x", "1e400", "-0", "0.5", "2", ".."]),
    )


def pairs(names):
    pair = st.tuples(st.one_of(st.sampled_from(names), st.text(max_size=4)), number_text())
    return st.lists(pair.map(lambda p: f"{p[0]}={p[1]}"), max_size=4).map(",".join)


physics_texts = st.one_of(pairs(list(PHYSICS_RANGES)), st.text(max_size=12))
command_texts = st.one_of(
    st.sampled_from(COMMAND_NAMES),
    pairs(["vx", "vy", "yaw", "heading", "turn", "trim"]),
    st.tuples(st.sampled_from(COMMAND_NAMES), pairs(["trim", "vx"])).map(",".join),
    st.text(max_size=12),
)
terrain_texts = st.one_of(
    st.tuples(st.sampled_from([*TERRAIN_KINDS, "ice"]), number_text(), number_text()).map(":".join),
    st.tuples(st.sampled_from(TERRAIN_KINDS), number_text()).map(":".join),
    st.text(max_size=12),
)
fault_texts = st.one_of(
    st.tuples(
        st.sampled_from([*LEGS, "L9", ""]),
        st.sampled_from([*FAULT_KINDS, "weak:0.3", "weak:x", "stuck:L", "stuck:Q", "gone"]),
    ).map(":".join),
    st.text(max_size=10),
)


def one_sentence(message: str) -> bool:
    return bool(message.strip()) and "\n" not in message.strip() and "Traceback" not in message


def refusal(**given_inputs) -> str | None:
    """None where the inputs make a configuration, else its one-sentence refusal."""
    try:
        config = TrainConfig.resolve(**given_inputs)
    except ValueError as exc:
        assert one_sentence(str(exc)), repr(str(exc))
        return str(exc)
    for field in dataclasses.fields(config.sim):  # what was accepted is what it declares
        value = getattr(config.sim, field.name)
        assert not isinstance(value, float) or math.isfinite(value)
    assert isinstance(config.learning.mirror, bool) and isinstance(config.seed, int)
    return None


@settings(
    max_examples=150,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow],
)
@given(train=table(TRAIN_KEYS), sim=table(SIM_KEYS))
def test_a_config_file_is_a_configuration_or_one_sentence(tmp_path_factory, train, sim):
    file = tmp_path_factory.mktemp("config") / "c.toml"
    file.write_text(tomli_w.dumps({"train": train, "sim": sim}))
    message = refusal(file=file)
    if message is not None:
        result = runner.invoke(
            app, ["train", "--out", str(file.parent / "run"), "--config", str(file)]
        )
        assert result.exit_code == 2 and "Traceback" not in result.output
        assert not (file.parent / "run").exists()


@settings(max_examples=200, deadline=None, derandomize=True, database=None)
@given(physics=physics_texts, command=command_texts, terrain=terrain_texts, fault=fault_texts)
def test_the_scenario_texts_make_a_scenario_or_one_sentence(physics, command, terrain, fault):
    for given_inputs, flag, text in (
        ({"physics": physics}, "--physics", physics),
        ({"command": command}, "--command", command),
        ({"terrain": terrain}, "--terrain", terrain),
        ({"faults": [fault]}, "--fault", fault),
    ):
        message = refusal(**given_inputs)
        if message is not None and not text.startswith("-"):
            result = runner.invoke(app, ["train", "--out", "/nonexistent/run", flag, text])
            assert result.exit_code == 2, result.output
            assert "Traceback" not in result.output and "error:" in result.output
