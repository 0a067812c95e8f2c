import json

import numpy as np
import pytest
from typer.testing import CliRunner

from hexagait.analysis.robustness import (
    breaking_factor,
    draw_variations,
    robustness,
    scripted_gait,
    walk_variations,
)
from hexagait.cli import app
from hexagait.scenario import Physics


def test_the_nominal_robot_walks_as_the_single_env_does():
    from hexagait.env import HexapodGaitEnv
    from hexagait.gaits import tripod_from_s0
    from hexagait.walk import walk_policy

    walked = walk_variations(scripted_gait(), [Physics(friction=0.6)], transitions=9)
    walk = walk_policy(HexapodGaitEnv("forward"), tripod_from_s0(), 9)
    assert walked["speed_m_s"][0] == pytest.approx(walk.speed_m_s(), abs=1e-12)
    assert walked["speed_m_s"][1] != walked["speed_m_s"][0]


def test_a_robot_too_weak_to_stand_fails():
    weak = Physics(strength=0.05)
    result = robustness([scripted_gait()], count=2, seed=0, transitions=9)
    assert result["gaits"][0]["success_rate"] == 1.0  # realistic draws: the tripod walks
    walked = walk_variations(scripted_gait(), [weak], transitions=9)
    assert walked["speed_m_s"][1] < 0.8 * walked["speed_m_s"][0]


def test_draws_are_seeded_and_cover_the_ranges():
    assert draw_variations(5, 1) == draw_variations(5, 1)
    assert draw_variations(5, 1) != draw_variations(5, 2)
    with pytest.raises(ValueError, match="variations must be a whole number from 1 to 10,000"):
        draw_variations(0, 0)


def test_the_breaking_factor_finds_the_failing_bin():
    result = {
        "factors": {"mass": [0.9, 1.0, 1.25, 1.29], "friction": [0.5, 1.2, 0.5, 1.2]},
        "ranges": {"mass": {"low": 0.9, "high": 1.3}, "friction": {"low": 0.5, "high": 1.25}},
    }
    where, rate = breaking_factor(result, {"success": [True, True, False, False]})
    assert where.startswith("mass in 1.22..1.3") and rate == 0.0
    assert breaking_factor(result, {"success": [True] * 4}) == ("", 1.0)


def test_cli_writes_json_and_figure(tmp_path):
    out = tmp_path / "rb"
    args = ["robustness", "--variations", "3", "--transitions", "9", "--out", str(out)]
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 0, result.output
    saved = json.loads((out / "robustness.json").read_text())
    assert len(saved["gaits"][0]["success"]) == 3
    assert (out / "robustness.png").stat().st_size > 10_000
    assert "scripted tripod" in result.output
    bad = CliRunner().invoke(app, ["robustness", "--variations", "0", "--out", str(out)])
    assert (
        bad.exit_code == 2 and "--variations must be a whole number from 1 to 10,000" in bad.output
    )
    assert np.isfinite(saved["gaits"][0]["nominal_speed_m_s"])


def test_a_run_is_named_by_what_differs_from_its_preset(tmp_path):
    from hexagait.analysis.robustness import gait_of_run
    from hexagait.learning.config import preset_config
    from hexagait.learning.trainer import Trainer
    from hexagait.scenario import Scenario

    small = {"robots": 2, "iterations": 2, "eval_every": 2, "checkpoint_every": 2}
    names = {}
    for label, settings in {
        "plain": {},
        "full": {"space": "full", "reward": "efficient", "randomize_physics": True},
        "broken": {"planner": "search", "scenario": Scenario.build(["L2:missing", "R3:weak"])},
    }.items():
        run = tmp_path / label
        trainer = Trainer.create(preset_config("default", **small, **settings), run)
        trainer.run()
        names[label] = gait_of_run(run).name
    assert names["plain"] == f"default preset ({tmp_path / 'plain'})"
    full = "default preset, full space, efficient reward, domain-randomised"
    assert names["full"] == f"{full} ({tmp_path / 'full'})"
    broken = "default preset, L2:missing, R3:weak, search planner"
    assert names["broken"] == f"{broken} ({tmp_path / 'broken'})"
