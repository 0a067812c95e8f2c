import numpy as np
import pytest

from hexagait.learning.config import TrainConfig, preset_config
from hexagait.sim.config import SimConfig


@pytest.mark.parametrize(
    ("key", "value", "message"),
    [
        ("mirror", "false", "mirror must be true or false"),
        ("mirror", 0, "mirror must be true or false"),
        ("robots", "many", "robots must be a whole number"),
        ("alpha", "half", "alpha must be a finite number"),
        ("seed", 1.5, "seed must be a whole number"),
        ("seed", True, "seed must be a whole number"),
        ("neighbour_optimism", float("inf"), "neighbour_optimism must be a finite number"),
        ("reward", 3, "reward must be text"),
    ],
)
def test_a_training_field_of_the_wrong_type_is_one_sentence(key, value, message):
    with pytest.raises(ValueError, match=message):
        preset_config("default").replaced(**{key: value})


def test_a_string_boolean_in_a_config_file_is_refused_not_taken_as_true(tmp_path):
    file = tmp_path / "c.toml"
    file.write_text('[train]\nmirror = "false"\n')
    with pytest.raises(ValueError, match=r"mirror must be true or false .*got 'false'"):
        TrainConfig.resolve(file=file)
    file.write_text("[train]\nmirror = false\n[sim]\nfall_tilt_deg = nan\n")
    with pytest.raises(ValueError, match="fall_tilt_deg must be a finite number, got nan"):
        TrainConfig.resolve(file=file)
    file.write_text("[train]\nmirror = false\n")
    assert TrainConfig.resolve(file=file).learning.mirror is False


def test_numbers_of_the_declared_kind_pass_numpy_s_among_them():
    config = preset_config("default").replaced(seed=np.int64(3), alpha=np.float64(0.5))
    assert config.seed == 3 and config.learning.alpha == 0.5
    assert SimConfig(threads=None, move_s=1).move_s == 1  # an int is a number
    with pytest.raises(ValueError, match="solver_iterations must be a whole number"):
        SimConfig(solver_iterations=2.0)


def test_the_vector_env_refuses_a_string_for_a_switch():
    from hexagait.env import HexapodGaitVectorEnv

    with pytest.raises(ValueError, match=r"randomize_physics must be true or false .*got 'no'"):
        HexapodGaitVectorEnv(2, randomize_physics="no")
    with pytest.raises(ValueError, match="num_envs must be at least 1, got 0"):
        HexapodGaitVectorEnv(0)
    with pytest.raises(ValueError, match=r"config must be a SimConfig, got \{\}"):
        HexapodGaitVectorEnv(2, config={})


def test_the_env_takes_faults_as_a_shorthand_for_its_scenario():
    import gymnasium

    from hexagait.scenario import Scenario

    env = gymnasium.make("hexagait/HexapodGait-v0", faults=["L3:missing"])
    assert env.unwrapped.scenario == Scenario.build(["L3:missing"])
    env.close()
    env = gymnasium.make("hexagait/HexapodGait-v0", faults="L3:missing,R1:weak")
    assert env.unwrapped.scenario == Scenario.build(["L3:missing", "R1:weak"])
    env.close()
    with pytest.raises(ValueError, match="not both"):
        gymnasium.make("hexagait/HexapodGait-v0", faults=["L3:missing"], scenario=Scenario())


@pytest.mark.parametrize(
    ("table", "message"),
    [
        ("[train]\nmirror = 1\n", "c.toml: mirror must be true or false"),
        ("[train]\nmirorr = true\n", "c.toml: unknown setting mirorr"),
        ("[sim]\nmove_s = 1e9\n", "c.toml: sim.move_s must be at most 10.0, got 1000000000.0"),
        ("[sim]\nsolver_iterations = 0\n", "c.toml: sim.solver_iterations must be at least 1"),
        ("[train]\nseed = true\n", "c.toml: seed must be a whole number, got True"),
        ("[train]\neval_every = 0\n", "c.toml: eval_every must be at least 1, got 0"),
        ("[train]\niterations = 1e12\n", "c.toml: iterations must be a whole number"),
        ("[train]\niterations = 100000000\n", "c.toml: iterations must be at most 10,000,000"),
        ("[train]\nrobots = 'many'\n", "c.toml: robots must be a whole number, got 'many'"),
        ("[train]\nsim = 1\n", "c.toml: unknown setting sim (it is a table)"),
        ("[train]\nseed = 1\nseed = 2\n", "c.toml: malformed TOML in the configuration"),
    ],
)
def test_a_config_file_is_checked_against_the_schema_naming_itself(tmp_path, table, message):
    file = tmp_path / "c.toml"
    file.write_text(table)
    with pytest.raises(ValueError) as refused:
        TrainConfig.resolve(file=file)
    assert message in str(refused.value)


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (
            ["robustness", "--variations", "100000000"],
            "--variations must be a whole number from 1 to 10,000",
        ),
        (
            ["gait", "tripod", "--cycles", "100000000"],
            "--cycles must be a whole number from 1 to 5,000",
        ),
        (
            ["terrain", "--gait", "tripod", "--seeds", "5000"],
            "--seeds must be a whole number from 1 to 200",
        ),
        (
            ["adapt", "/tmp/hexagait-none", "--fault", "L1:missing", "--seeds", ""],
            "needs at least one seed",
        ),
        (["sweep", "--out", "/tmp/hexagait-none", "--seeds", "0,0"], "gives seed 0 more than once"),
    ],
)
def test_counts_have_bounds_that_the_refusal_names(args, message):
    from typer.testing import CliRunner

    from hexagait.cli import app

    result = CliRunner().invoke(app, args)
    assert result.exit_code == 2 and message in result.output, result.output
    assert "Traceback" not in result.output


def test_a_geometry_mujoco_cannot_build_is_one_sentence(tmp_path):
    file = tmp_path / "g.toml"
    file.write_text("[scenario.geometry]\nfemur_mass_kg = 0.0\n")
    with pytest.raises(
        ValueError,
        match=r"g\.toml: scenario\.geometry\.femur_mass_kg must be more than 0\.0, got 0\.0",
    ):
        TrainConfig.resolve(file=file)


def test_set_reaches_any_key_of_the_tables_and_is_checked_as_a_file_is():
    config = TrainConfig.resolve(
        sets=["alpha=0.3", "sim.move_s=0.25", "scenario.geometry.stroke_m=0.05", "mirror=false"]
    )
    assert (config.learning.alpha, config.sim.move_s, config.learning.mirror) == (0.3, 0.25, False)
    assert config.scenario.geometry.stroke_m == 0.05
    for sets, message in (
        (["mirror=nope"], "--set: mirror must be true or false"),
        (["sim.move_s=1e9"], "--set: sim.move_s must be at most 10.0"),
        (["wheels=4"], "--set: unknown setting wheels"),
        (["alpha=0.3", "train.alpha=0.4"], "--set gives train.alpha more than once"),
        (["alpha"], "--set takes KEY=VALUE"),
        (["sim=3"], "--set: sim is a table of settings, got 3"),
        (['preset="paper"', "alpha=0.2"], "--set gives a 'paper' configuration, not 'default'"),
    ):
        with pytest.raises(ValueError, match=message):
            TrainConfig.resolve("default", sets=sets)


def test_set_lies_over_a_config_file_and_under_the_flags(tmp_path):
    file = tmp_path / "c.toml"
    file.write_text("[train]\nalpha = 0.2\ngamma = 0.8\n")
    config = TrainConfig.resolve(file=file, sets=["alpha=0.3"], gamma=0.7)
    assert (config.learning.alpha, config.learning.gamma) == (0.3, 0.7)
