import dataclasses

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
        dataclasses.replace(preset_config("default"), **{key: value})


def test_a_string_boolean_in_a_config_file_is_refused_not_taken_as_true(tmp_path):
    file = tmp_path / "c.toml"
    file.write_text('[train]\nmirror = "false"\n')
    with pytest.raises(ValueError, match=r"mirror must be true or false .*got 'false'"):
        TrainConfig.resolve(file=file)
    file.write_text("[train]\nmirror = false\n[sim]\nfall_tilt_deg = nan\n")
    with pytest.raises(ValueError, match="fall_tilt_deg must be a finite number, got nan"):
        TrainConfig.resolve(file=file)
    file.write_text("[train]\nmirror = false\n")
    assert TrainConfig.resolve(file=file).mirror is False


def test_numbers_of_the_declared_kind_pass_numpy_s_among_them():
    config = dataclasses.replace(preset_config("default"), seed=np.int64(3), alpha=np.float64(0.5))
    assert config.seed == 3 and config.alpha == 0.5
    assert SimConfig(threads=None, move_s=1).move_s == 1  # an int is a number
    with pytest.raises(ValueError, match="solver_iterations must be a whole number"):
        SimConfig(solver_iterations=2.0)


def test_the_vector_env_refuses_a_string_for_a_switch():
    from hexagait.env import HexapodGaitVectorEnv

    with pytest.raises(ValueError, match="randomize_physics must be True or False, got 'no'"):
        HexapodGaitVectorEnv(2, randomize_physics="no")
