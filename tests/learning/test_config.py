import dataclasses
import tomllib

import pytest
import tomli_w

from hexagait.learning.config import PRESETS, TrainConfig, preset_config
from hexagait.learning.groups import LearningConfig
from hexagait.scenario import Scenario


def test_a_partial_file_keeps_the_presets_other_settings(tmp_path):
    path = tmp_path / "c.toml"
    path.write_text("[train]\nstop_on_convergence = false\niterations = 100000\n")
    config = TrainConfig.resolve(None, path)
    expected = preset_config("default", stop_on_convergence=False, iterations=100_000)
    assert config == expected and config.preset == "default"
    assert config.learning.alpha == PRESETS["default"]["alpha"] and config.learning.mirror


def test_a_file_names_its_preset_and_flags_come_last(tmp_path):
    path = tmp_path / "c.toml"
    path.write_text('[train]\npreset = "paper"\nseed = 3\n[sim]\nmove_s = 0.25\n')
    config = TrainConfig.resolve(None, path, seed=7, robots=None)
    assert config.preset == "paper" and config.space == "full"
    assert config.seed == 7 and config.sim.move_s == 0.25
    with pytest.raises(ValueError, match="gives a 'paper' configuration, not 'default'"):
        TrainConfig.resolve("default", path)


def test_epsilon_sets_the_end_rate_only_where_the_preset_does_not_decay():
    assert TrainConfig.resolve("paper", epsilon=0.4).learning.epsilon_end == 0.4
    default = TrainConfig.resolve("default", epsilon=0.4)
    assert default.learning.epsilon_start == 0.4 and default.learning.epsilon_end == 0.0


def test_the_scenario_is_written_and_read_with_the_config(tmp_path):
    config = preset_config("default", scenario=Scenario.build(["L2:missing"]))
    config.save(tmp_path / "config.toml")
    assert TrainConfig.load(tmp_path / "config.toml") == config
    assert "[scenario]" in (tmp_path / "config.toml").read_text()


def test_a_config_written_before_the_scenario_table_still_loads(tmp_path):
    text = preset_config("default").to_toml().split("[scenario]")[0]
    text = text.replace("[train]\n", '[train]\nfaults = ["R1:stuck"]\n')
    old = TrainConfig.loads(text)
    assert old.scenario == Scenario.build(["R1:stuck"])


def test_every_reward_kind_trains_and_a_bad_one_is_refused():
    assert preset_config("default", reward="forward").reward == "forward"
    with pytest.raises(ValueError, match="unknown reward 'nice'"):
        preset_config("default", reward="nice")
    with pytest.raises(ValueError, match="unknown table extra"):
        TrainConfig.from_dict({"extra": {}})
    assert dataclasses.replace(preset_config("paper")).preset == "paper"


def test_faults_from_the_flags_keep_the_files_geometry(tmp_path):
    longer = dataclasses.replace(Scenario().geometry, tibia_length_m=0.14)
    path = tmp_path / "c.toml"
    preset_config("default", scenario=Scenario(geometry=longer)).save(path)
    config = TrainConfig.resolve(None, path, faults=["L2:missing"])
    assert config.scenario == Scenario.build(["L2:missing"], longer)


def test_the_planners_numbers_are_recorded_and_a_set_reaches_them(tmp_path):
    from hexagait.learning.planning import PlannerConfig

    sets = ["planner.physics_draws=32", "planner.search.refine_rounds=5", "planner=search"]
    config = TrainConfig.resolve("default", sets=sets)
    assert config.planner == PlannerConfig(
        kind="search",
        physics_draws=32,
        free_frame=True,  # the default preset's, kept where only the kind is given
        search=dataclasses.replace(PlannerConfig().search, refine_rounds=5),
    )
    assert TrainConfig.resolve("default", sets=["planner.trim_step=0.02"]).planner.kind == "auto"
    config.save(tmp_path / "config.toml")
    text = (tmp_path / "config.toml").read_text()
    assert "[planner]" in text and "physics_draws = 32" in text and "[planner.search]" in text
    assert TrainConfig.load(tmp_path / "config.toml") == config
    with pytest.raises(ValueError, match=r"unknown setting planner\.draws"):
        TrainConfig.resolve("default", sets=["planner.draws=3"])
    with pytest.raises(ValueError, match=r"planner\.search\.agreement must be at most 1\.0"):
        TrainConfig.resolve("default", sets=["planner.search.agreement=2.0"])


def test_a_config_written_before_the_planner_table_reads_its_kind(tmp_path):
    from hexagait.learning.planning import PlannerConfig

    text = preset_config("default").to_toml().split("[planner]")[0]
    assert TrainConfig.loads(
        text.replace("[train]\n", '[train]\nplanner = "search"\n')
    ).planner == PlannerConfig(kind="search")  # as such a run was planned: no free frame


def test_the_settings_come_in_groups_and_a_flat_name_or_an_older_file_reaches_them(tmp_path):
    config = preset_config("default", alpha=0.3, horizon=10, eval_every=1024)
    assert (config.learning.alpha, config.curriculum.horizon) == (0.3, 10)
    assert config.evaluation.eval_every == 1024 and config.learning.mirror  # the rest kept
    text = config.to_toml()
    assert "[learning]" in text and "[curriculum]" in text and "[evaluation]" in text
    assert TrainConfig.loads(text) == config
    # A run written before the groups has them in [train]; --set takes either name.
    tables = tomllib.loads(text)
    for group in ("learning", "curriculum", "evaluation"):
        tables["train"] |= tables.pop(group)
    assert TrainConfig.loads(tomli_w.dumps(tables)) == config
    flat = tmp_path / "flat.toml"
    flat.write_text("[train]\nalpha = 0.3\nhorizon = 10\neval_every = 1024\n")
    assert TrainConfig.resolve("default", flat) == config
    assert TrainConfig.resolve("default", sets=["learning.alpha=0.3", "horizon=10"]) == (
        preset_config("default", alpha=0.3, horizon=10)
    )
    with pytest.raises(ValueError, match=r"alpha is given in \[train\] and in \[learning\]"):
        TrainConfig.loads("[train]\nalpha = 0.3\n[learning]\nalpha = 0.4\n")
    with pytest.raises(ValueError, match=r"unknown setting learning\.alfa"):
        TrainConfig.loads("[learning]\nalfa = 0.3\n")
    assert config.replaced(alpha=0.4).learning == dataclasses.replace(config.learning, alpha=0.4)
    # A group given whole replaces the preset's, flat names on top of it.
    whole = preset_config("default", learning=LearningConfig(), gamma=0.5).learning
    assert whole == LearningConfig(gamma=0.5)
