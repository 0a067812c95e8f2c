import pytest

from hexagait.learning.config import preset_config
from hexagait.learning.rundir import RunDir

FILES = ("config.toml", "agent.npz", "metrics.csv", "evaluation.json", "report.html", "walk.mp4")


def test_clear_deletes_the_runs_files_and_nothing_else(tmp_path):
    run = RunDir(tmp_path / "run")
    run.figures_dir.mkdir(parents=True)
    for name in FILES:
        (run.path / name).write_text("x")
    (run.figures_dir / "q_table.png").write_text("x")
    (run.figures_dir / "notes.txt").write_text("mine")
    (run.path / "my-video.mp4").write_text("mine")
    run.clear()
    assert sorted(p.name for p in run.path.rglob("*")) == ["figures", "my-video.mp4", "notes.txt"]


def test_a_folder_that_is_no_run_says_so(tmp_path):
    with pytest.raises(ValueError, match="is not a training run"):
        RunDir(tmp_path).load_config()
    with pytest.raises(ValueError, match=r"has no evaluation\.json"):
        RunDir(tmp_path).load_evaluation()


def test_create_refuses_a_run_already_there(tmp_path):
    run = RunDir(tmp_path / "run")
    run.create(preset_config("default"), ("iteration", "epsilon"))
    assert run.metrics_path.read_bytes() == b"iteration,epsilon\r\n"  # as csv writes rows
    assert run.load_config() == preset_config("default")
    with pytest.raises(ValueError, match="already holds a run"):
        run.create(preset_config("default"), ("iteration",))


def test_a_planned_trim_and_frame_are_what_the_run_walks_with(tmp_path):
    import json

    import numpy as np

    from hexagait.learning.agent import make_agent
    from hexagait.learning.rundir import PLAN_KEY
    from hexagait.scenario import Scenario

    config = preset_config("default", scenario=Scenario.build(["L1:stuck:F"]))
    run = RunDir(tmp_path / "run")
    run.create(config, ("iteration",))
    arrays = make_agent(config).state_arrays()
    run.save_checkpoint(arrays | {PLAN_KEY: np.array(json.dumps({"trim": -0.1}))})
    _, walking = run.load_agent()
    assert walking.scenario.command == config.scenario.command.trimmed(-0.1)
    assert run.load_config() == config  # what it was trained with stays as it was
    run.save_checkpoint(arrays)
    assert run.load_agent()[1] == config
    # A gait kept from the free gait's frame walks in that frame.
    frame = {"state": "commanded", "footholds": "masked"}
    run.save_checkpoint(arrays | {PLAN_KEY: np.array(json.dumps({"trim": 0.0, "sim": frame}))})
    _, walking = run.load_agent()
    assert walking.sim == config.in_free_frame().sim and walking.reward == config.reward


def test_a_run_records_the_software_it_was_made_under_and_keeps_it(tmp_path):
    import dataclasses
    import tomllib

    from hexagait.learning.config import TrainConfig
    from hexagait.provenance import software_versions

    run = RunDir(tmp_path / "run")
    run.create(preset_config("default"), ("iteration",))
    recorded = tomllib.loads(run.config_path.read_text())["versions"]
    assert recorded == software_versions()
    assert run.version_differences() == []
    # a run's config.toml is a configuration file too: the table is passed over
    assert TrainConfig.load(run.config_path) == preset_config("default")
    edited = run.config_path.read_text().replace(
        f'mujoco = "{recorded["mujoco"]}"', 'mujoco = "3.3.0"'
    )
    run.config_path.write_text(edited)
    assert run.version_differences() == [f"mujoco 3.3.0 -> {recorded['mujoco']}"]
    run.save_config(dataclasses.replace(preset_config("default"), iterations=9))  # a resume
    assert run.recorded_versions()["mujoco"] == "3.3.0"  # what it was made under stays
    assert run.load_config().iterations == 9
