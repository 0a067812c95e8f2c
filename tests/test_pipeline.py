"""One pipeline: the same configuration gives the same run from Python as from the CLI."""

import dataclasses
from contextlib import contextmanager

import pytest
from typer.testing import CliRunner

from hexagait import pipeline
from hexagait.cli import app
from hexagait.learning.config import preset_config
from hexagait.learning.planning import PlannerConfig
from hexagait.learning.rundir import RunDir

runner = CliRunner()
SMALL = {"robots": 8, "iterations": 512, "eval_every": 256, "checkpoint_every": 512}


def test_python_and_the_cli_make_the_same_run_byte_for_byte(tmp_path):
    args = ["--robots", "8", "--iterations", "512", "--seed", "3"]
    assert runner.invoke(app, ["train", "--out", str(tmp_path / "cli"), *args]).exit_code == 0
    config = preset_config("default", robots=8, iterations=512, seed=3)
    result = pipeline.run(config, tmp_path / "python")
    assert result.path == tmp_path / "python" and result.training.iterations == 512
    assert result.plan is None and result.evaluation is None  # the default plans nothing
    for name in ("agent.npz", "config.toml"):
        assert (tmp_path / "cli" / name).read_bytes() == (tmp_path / "python" / name).read_bytes()


def test_a_run_already_there_is_refused_replaced_or_continued(tmp_path):
    config = preset_config("default", **SMALL)
    first = pipeline.run(config, tmp_path / "run")
    with pytest.raises(ValueError, match="already holds a run"):
        pipeline.run(config, tmp_path / "run")
    again = pipeline.run(config, tmp_path / "run", existing="continue", evaluate=True)
    assert again.training.iterations == first.training.iterations  # nothing left to learn
    assert again.evaluation["learned"]["speed_m_s"] >= 0.0
    other = preset_config("default", **SMALL, seed=1)
    replaced = pipeline.run(other, tmp_path / "run", existing="continue")  # another config
    assert replaced.training is not None and replaced.path == tmp_path / "run"
    with pytest.raises(ValueError, match="existing must be one of refuse, replace, continue"):
        pipeline.run(config, tmp_path / "run", existing="overwrite")


class PlannedError(Exception):
    """The planner was asked to plan."""


def test_the_default_plans_a_broken_robot_and_leaves_a_healthy_one_as_learned(
    tmp_path, monkeypatch
):
    from hexagait.analysis import planner
    from hexagait.experiments.sweep import configuration_label
    from hexagait.scenario import Scenario

    def plan(agent, config, free=()):
        # Learned in the free frame first: the robot, and its mirror image.
        assert [(learner.iteration > 0, image) for learner, image in free] == [
            (True, False),
            (True, True),
        ]
        raise PlannedError(config.scenario.fault_strings)

    monkeypatch.setattr(planner, "plan", plan)
    healthy = preset_config("default", **SMALL)
    assert (healthy.planner.kind, healthy.planner_used) == ("auto", "none")
    assert pipeline.run(healthy, tmp_path / "healthy").plan is None
    broken = preset_config("default", **SMALL, scenario=Scenario.build(["L3:missing"]))
    assert broken.planner_used == "search"
    given = dataclasses.replace(broken, planner=PlannerConfig(kind="search"))
    assert configuration_label(broken) == configuration_label(given)  # named as --planner search
    with pytest.raises(PlannedError, match="L3:missing"):
        pipeline.run(broken, tmp_path / "broken")
    framed = RunDir(tmp_path / "broken").free_frame().load_config()
    assert framed == broken.in_free_frame() and framed.sim.state == "commanded"
    image = RunDir(tmp_path / "broken").free_frame(mirrored=True).load_config()
    assert image.scenario.fault_strings == ("R3:missing",) and image.sim == framed.sim
    opted_out = preset_config("default", **SMALL, planner="none", scenario=broken.scenario)
    assert pipeline.run(opted_out, tmp_path / "none").plan is None
    assert not RunDir(tmp_path / "none").free_frame().path.exists()
    paper = preset_config("paper", **SMALL, scenario=broken.scenario)
    assert paper.planner_used == "none"  # the paper's learner, alone


def test_the_free_preset_walks_a_robot_missing_a_hind_leg_with_the_learner_alone(tmp_path):
    """The target last commanded holds the pose the sensed state loses: with L3 missing
    the default's learner alone crawls at 0.018 of the tripod (docs/results.md); the free
    preset's walks, straight, at over a quarter of it (0.294 measured; the search
    planner's gait: 0.366)."""
    from hexagait.scenario import Scenario

    config = preset_config("free", scenario=Scenario.build(["L3:missing"]))
    assert (config.planner_used, config.sim.state) == ("none", "commanded")
    result = pipeline.run(config, tmp_path / "free", evaluate=True)
    learned, tripod = result.evaluation["learned"], result.evaluation["tripod"]
    assert result.plan is None
    assert learned["falls"] == 0 and abs(learned["heading_drift_deg"]) <= 5.0
    assert learned["speed_m_s"] >= 0.25 * tripod["speed_m_s"]


def test_a_planned_run_is_the_same_bytes_with_its_search_cached_or_made_anew(tmp_path, monkeypatch):
    from hexagait.analysis import planner
    from hexagait.scenario import Scenario

    # Two legs left (L2, R2): nine states to search, so the real search takes seconds.
    robot = Scenario.build(["L1:missing", "R1:missing", "L3:missing", "R3:missing"])
    config = preset_config("default", **SMALL, scenario=robot)
    assert config.planner_used == "search"
    monkeypatch.setattr(planner, "_searched", {})
    monkeypatch.setattr(planner, "_free_learned", {})
    pipeline.run(config, tmp_path / "first")  # searches, and keeps the search
    assert len(planner._searched) == 2 and len(planner._free_learned) == 1  # sensed, framed
    pipeline.run(config, tmp_path / "cached")  # takes the kept search and learner
    planner._searched.clear()
    planner._free_learned.clear()
    pipeline.run(config, tmp_path / "anew")  # searches and learns again
    for name in ("agent.npz", "plan.json", "free-frame/agent.npz"):
        first = (tmp_path / "first" / name).read_bytes()
        assert first == (tmp_path / "cached" / name).read_bytes()
        assert first == (tmp_path / "anew" / name).read_bytes()


def test_a_mirror_images_free_frame_learner_is_the_images_own_run_copied(tmp_path, monkeypatch):
    """L3 missing's learner of its mirror image learns R3 missing in the free frame, which
    R3 missing's own run of the same seed learned, and the other way round: a later run
    in the process copies both (the same bytes as learning them again)."""
    from hexagait.analysis import planner
    from hexagait.scenario import Scenario

    monkeypatch.setattr(planner, "_free_learned", {})
    monkeypatch.setattr(pipeline, "plan_run", lambda path: None)  # the learners alone
    trained = []

    @contextmanager
    def watch(trainer):
        trained.append(trainer.config.scenario.fault_strings)
        yield None

    def learn(fault, folder):
        config = preset_config("default", **SMALL, scenario=Scenario.build([fault]))
        pipeline.run(config, tmp_path / folder, watch=watch)

    learn("R3:missing", "right")
    assert trained == [("R3:missing",), ("R3:missing",), ("L3:missing",)]
    learn("L3:missing", "left")  # the run's own learner alone: both free learners copied
    assert trained[3:] == [("L3:missing",)]
    left, right = tmp_path / "left", tmp_path / "right"
    copy = (left / "free-frame-mirrored" / "agent.npz").read_bytes()
    assert copy == (right / "free-frame" / "agent.npz").read_bytes()
    own = (left / "free-frame" / "agent.npz").read_bytes()
    assert own == (right / "free-frame-mirrored" / "agent.npz").read_bytes()
    assert RunDir(tmp_path / "left").free_frame(mirrored=True).load_config().scenario == (
        RunDir(tmp_path / "right").free_frame().load_config().scenario
    )
    planner._free_learned.clear()
    learn("L3:missing", "again")  # nothing kept: all three learned
    assert trained[4:] == [("L3:missing",), ("L3:missing",), ("R3:missing",)]
    assert copy == (tmp_path / "again" / "free-frame-mirrored" / "agent.npz").read_bytes()
    assert own == (tmp_path / "again" / "free-frame" / "agent.npz").read_bytes()
