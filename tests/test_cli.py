import csv
import io
import json
import os
import shutil
import subprocess
import sys

import pytest
from typer.testing import CliRunner

from hexagait.cli import app

runner = CliRunner()


def test_states_shows_one_state():
    result = runner.invoke(app, ["states", "364"])
    assert result.exit_code == 0
    assert "FFFFFF" in result.output and "stance: L1 L2 L3 R1 R2 R3 (6 legs)" in result.output
    assert "mm" in result.output


def test_states_all_csv_is_the_whole_table():
    result = runner.invoke(app, ["states", "--all", "--csv"])
    assert result.exit_code == 0
    rows = list(csv.DictReader(io.StringIO(result.output)))
    assert len(rows) == 729
    assert rows[455]["legs"] == "FBFBFB" and rows[455]["n_stance"] == "6"
    assert float(rows[0]["stability_margin_m"]) == float("-inf")


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["states", "729"], "out of range"),
        (["states", "FBFBFX"], "six letters"),
        (["states"], "either a state or --all"),
        (["model", "--out", "/proc/hexagait-not-writable"], "cannot use"),
        (["gait", "tripod", "--command", "sideways"], "unknown walking command"),
        (["train", "--out", "/tmp/x", "--command", "vx=0"], "needs a direction"),
        (["follow", "circle"], "unknown path"),
        (["library", "--command", "moonwalk"], "unknown library command"),
        (["gait", "tripod", "--terrain", "lava:1"], "unknown terrain"),
        (["train", "--out", "/tmp/x", "--terrain", "rough:3"], "difficulty must be in"),
        (["terrain", "--levels", "easy"], "levels must be numbers"),
        (["terrain", "--levels", "0.2,2"], "difficulty must be in"),
        (["train", "--out", "/tmp/x", "--terrain-curriculum", "gaps@2"], "held difficulty"),
        (["terrain", "--kind", "flat"], "flat is always walked"),
        (["terrain", "--gait", "gallop"], "unknown gait"),
        (["terrain", "--playback", "--servo-margin", "2"], "servo margin must be in"),
    ],
)
def test_bad_input_exits_2_with_one_sentence(args, message):
    result = runner.invoke(app, args)
    assert result.exit_code == 2
    assert message in result.output
    assert "Traceback" not in result.output
    assert len(result.output.strip().splitlines()) == 1  # the sentence alone, no bar before it


def test_reward_eval_prints_the_value_and_the_fired_rules():
    from hexagait.reward import DEFAULT_RULES, FuzzyReward

    result = runner.invoke(app, ["reward", "eval", "forward=0.02", "tilt=3", "lateral=0"])
    assert result.exit_code == 0, result.output
    inputs = {"forward": 0.02, "lateral": 0.0, "turn": 0.0, "tilt": 3.0}
    expected = FuzzyReward.from_toml(DEFAULT_RULES).evaluate(inputs)[0]
    assert f"reward {expected:+.6f}" in result.output
    assert "0.500  forward is slow -> good" in result.output


def test_reward_surface_writes_the_figure_and_grid(tmp_path):
    out, grid = tmp_path / "fig.png", tmp_path / "grid.csv"
    result = runner.invoke(
        app,
        [
            "reward",
            "surface",
            "--fix",
            "lateral=0",
            "--out",
            str(out),
            "--csv",
            str(grid),
            "--points",
            "5",
        ],
    )
    assert result.exit_code == 0, result.output
    assert out.stat().st_size > 1000
    assert grid.read_text().splitlines()[0] == "forward,tilt,reward"
    assert len(grid.read_text().splitlines()) == 26
    rows = list(csv.DictReader(io.StringIO(grid.read_text())))
    assert len({float(r["forward"]) for r in rows}) == 5  # plain numbers, not np.float64(...)


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["reward", "eval", "speed=1"], "unknown input speed"),
        (["reward", "eval", "forward"], "NAME=NUMBER"),
        (["reward", "eval", "--rules", "/nonexistent.toml", "forward=0"], "cannot read"),
        (["reward", "surface", "--out", "x.gif"], "must end in .png"),
        (["gait", "trot"], "unknown gait"),
        (["sweep", "--out", "/tmp/hexagait-sweep", "--fault", "L7:missing"], "unknown leg 'L7'"),
        (["sweep", "--out", "/tmp/hexagait-sweep", "--seeds", ","], "--seeds"),
        (["sweep", "--out", "/tmp/hexagait-sweep", "--backend", "slurm"], "unknown backend"),
    ],
)
def test_bad_reward_and_gait_input_exits_2(args, message):
    result = runner.invoke(app, args)
    assert result.exit_code == 2
    assert message in result.output and "Traceback" not in result.output


def test_gait_json():
    result = runner.invoke(app, ["gait", "tripod", "--cycles", "2", "--json"])
    assert result.exit_code == 0, result.output
    assert '"falls": 0' in result.output


def test_model_writes_the_files(tmp_path):
    result = runner.invoke(app, ["model", "--out", str(tmp_path / "m")])
    assert result.exit_code == 0, result.output
    assert (tmp_path / "m" / "scene.xml").is_file()


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (
            ["train", "--out", "/tmp/hexagait-x", "--epsilon", "1.5"],
            "--epsilon must be at most 1.0, got 1.5",
        ),
        (
            ["train", "--out", "/tmp/hexagait-x", "--alpha", "0"],
            "--alpha must be more than 0.0, got 0.0",
        ),
        (["train", "--out", "/tmp/hexagait-x", "--space", "tiny"], "unknown space 'tiny'"),
        (["train", "--out", "/tmp/hexagait-x", "--preset", "fast"], "unknown preset 'fast'"),
        (["train", "--out", "/tmp/hexagait-x", "--planner", "oracle"], "unknown planner 'oracle'"),
        (
            ["train", "--out", "/tmp/hexagait-x", "--neighbour-optimism", "-1"],
            "--neighbour-optimism must be at least 0.0, got -1.0",
        ),
        (
            ["train", "--out", "/tmp/hexagait-x", "--terrain-curriculum", "rough,ice"],
            "curriculum terrain 'ice' is not one of",
        ),
        (["train", "--out", "/proc/hexagait-run"], "cannot use"),
        (["train"], "give --out DIR"),
        (
            ["train", "--resume", "/tmp/hexagait-none", "--seed", "3"],
            "only --iterations may change",
        ),
    ],
)
def test_bad_training_input_exits_2(args, message):
    result = runner.invoke(app, args)
    assert result.exit_code == 2, result.output
    assert message in result.output and "Traceback" not in result.output


def test_optimum_finds_and_walks_the_five_legged_ceiling(tmp_path):
    import json

    out = tmp_path / "optimum.json"
    args = ["optimum", "--fault", "L2:missing", "--fault-aware", "--repeats", "3"]
    result = runner.invoke(app, [*args, "--out", str(out)])
    assert result.exit_code == 0, result.output
    assert "of the healthy tripod" in result.output
    saved = json.loads(out.read_text())
    assert saved["faults"] == ["L2:missing"] and saved["transitions_simulated"] > 0
    assert saved["reward"] == "fuzzy"
    for weight in ("forward", "reward"):
        best = saved["best_by"][weight]
        assert all(state[1] == "L" for state in best["cycle"])
        assert best["walked"]["transitions"] == 3 * best["length"]


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["optimum", "--space", "tiny"], "unknown space 'tiny'"),
        (["optimum", "--fault", "L9:missing"], "L9"),
        (["optimum", "--repeats", "0"], "--repeats must be at least 1"),
        (["optimum", "--max-tilt-deg", "-1"], "--max-tilt-deg must be a non-negative angle"),
        (["optimum", "--reward", "nice"], "unknown reward 'nice'"),
    ],
)
def test_bad_optimum_input_exits_2(args, message):
    result = runner.invoke(app, args)
    assert result.exit_code == 2
    assert message in result.output


def test_force_checks_the_new_run_before_deleting_the_old(tmp_path):
    run = tmp_path / "run"
    small = ["--robots", "8", "--iterations", "256"]
    assert runner.invoke(app, ["train", "--out", str(run), *small]).exit_code == 0
    before = (run / "agent.npz").read_bytes()
    empty = tmp_path / "empty.toml"
    empty.write_text("")
    result = runner.invoke(app, ["train", "--out", str(run), "--force", "--reward", str(empty)])
    assert result.exit_code == 2 and "at least one [inputs.NAME] table" in result.output
    assert (run / "agent.npz").read_bytes() == before


def test_force_replaces_a_run_and_names_it_not_its_staging(tmp_path):
    run = tmp_path / "run"
    small = ["--robots", "8", "--iterations", "256"]
    assert runner.invoke(app, ["train", "--out", str(run), *small]).exit_code == 0
    result = runner.invoke(app, ["train", "--out", str(run), "--force", "--seed", "3", *small])
    assert result.exit_code == 0, result.output
    assert f"run: {run};" in result.output and ".new-" not in result.output
    assert "seed = 3" in (run / "config.toml").read_text()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]


def test_train_takes_every_reward_kind(tmp_path):
    args = ["train", "--out", str(tmp_path / "r"), "--reward", "forward", "--robots", "8"]
    result = runner.invoke(app, [*args, "--iterations", "256"])
    assert result.exit_code == 0, result.output
    assert 'reward = "forward"' in (tmp_path / "r" / "config.toml").read_text()


def test_help_shows_bracketed_words():
    result = runner.invoke(app, ["train", "--help"])
    assert "[train], [learning], [curriculum]" in result.output and "[scenario]" in result.output


def test_printed_paths_and_messages_are_not_read_as_markup(tmp_path):
    run = tmp_path / "[red]dir"
    result = runner.invoke(app, ["evaluate", str(run)])
    assert result.exit_code == 2 and "[red]dir is not a training run" in result.output
    empty = tmp_path / "empty.toml"
    empty.write_text("")
    result = runner.invoke(app, ["reward", "eval", "--rules", str(empty), "forward=0"])
    assert "at least one [inputs.NAME] table is required" in result.output


def test_reward_eval_shows_a_tiny_firing_strength_as_it_is(tmp_path):
    rules = tmp_path / "r.toml"
    rules.write_text(
        "[inputs.forward]\nuniverse = [0.0, 1.0, 101]\n"
        'terms.ahead = { mf = "trimf", params = [0.0, 0.5, 1.0] }\n'
        "[output.reward]\nuniverse = [-1.0, 1.0, 21]\n"
        'terms.good = { mf = "trimf", params = [0.0, 0.5, 1.0] }\n'
        '[[rules]]\nif = { forward = "ahead" }\nthen = "good"\n'
    )
    result = runner.invoke(app, ["reward", "eval", "--rules", str(rules), "forward=0.00001"])
    assert result.exit_code == 0, result.output
    assert "  2.0e-05  forward is ahead -> good" in result.output


def test_report_draws_the_surface_of_rules_without_tilt(tmp_path):
    from hexagait.learning.config import preset_config
    from hexagait.learning.trainer import Trainer
    from hexagait.viz.report import make_figures

    rules = tmp_path / "flat.toml"
    rules.write_text(
        "[inputs.forward]\nuniverse = [-0.1, 0.1, 41]\n"
        'terms.ahead = { mf = "trimf", params = [0.0, 0.1, 0.1] }\n'
        "[inputs.lateral]\nuniverse = [0.0, 0.05, 11]\n"
        'terms.small = { mf = "trimf", params = [0.0, 0.0, 0.05] }\n'
        "[output.reward]\nuniverse = [-1.0, 1.0, 21]\n"
        'terms.good = { mf = "trimf", params = [0.0, 1.0, 1.0] }\n'
        '[[rules]]\nif = { forward = "ahead", lateral = "small" }\nthen = "good"\n'
    )
    run = tmp_path / "run"
    config = preset_config("default", robots=8, iterations=256, eval_every=256, reward=str(rules))
    Trainer.create(config, run).run()
    runner.invoke(app, ["evaluate", str(run), "--transitions", "8"])
    assert "reward_surface" in make_figures(run)


def test_view_without_a_display_says_so_in_one_sentence(monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    result = runner.invoke(app, ["view", "runs/none"])
    assert result.exit_code == 2
    assert result.output.strip() == (
        "error: hexagait view needs a display and DISPLAY is not set: run it on a desktop, "
        "or render a video instead (hexagait render RUN)"
    )


@pytest.mark.skipif(
    not shutil.which("xvfb-run") and not os.environ.get("CI"), reason="needs Debian's xvfb"
)
def test_view_plays_the_gait_in_mujocos_viewer_under_a_virtual_display(tmp_path):
    run = tmp_path / "run"
    args = ["train", "--out", str(run), "--robots", "8", "--iterations", "256"]
    assert runner.invoke(app, args).exit_code == 0
    environment = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "MUJOCO_GL")}
    command = ["xvfb-run", "-a", "-s", "-screen 0 1024x768x24", sys.executable, "-m", "hexagait"]
    result = subprocess.run(
        [*command, "view", str(run), "--transitions", "3"],
        capture_output=True,
        text=True,
        timeout=300,
        env=environment,
    )
    assert result.returncode == 0, result.stdout + result.stderr
    assert "walked 3 transitions" in result.stdout


def test_follow_walks_a_csv_path_and_writes_its_figure(tmp_path):
    waypoints = tmp_path / "path.csv"
    waypoints.write_text("x,y\n0,0\n0.15,0.1\n", encoding="utf-8")
    result = runner.invoke(app, ["follow", str(waypoints), "--out", str(tmp_path / "out")])
    assert result.exit_code == 0, result.output
    assert "goal reached" in result.output
    assert (tmp_path / "out" / "path.json").is_file() and (tmp_path / "out" / "path.png").is_file()


def test_gait_walks_a_command():
    result = runner.invoke(app, ["gait", "tripod", "--cycles", "3", "--command", "left"])
    assert result.exit_code == 0, result.output
    assert "walking left" in result.output


def test_gait_plays_back_at_servo_speed():
    paper = runner.invoke(app, ["gait", "tripod", "--cycles", "3", "--json"])
    fast = runner.invoke(app, ["gait", "tripod", "--cycles", "3", "--json", "--playback"])
    assert paper.exit_code == 0 and fast.exit_code == 0, paper.output + fast.output
    assert json.loads(fast.output)["speed_m_s"] > 2 * json.loads(paper.output)["speed_m_s"]
    bad = runner.invoke(app, ["gait", "--playback", "--servo-margin", "1.5"])
    assert bad.exit_code == 2 and "servo margin must be in" in bad.output


def test_follow_plays_a_path_back_at_servo_speed(tmp_path):
    waypoints = tmp_path / "path.csv"
    waypoints.write_text("x,y\n0,0\n0.3,0\n", encoding="utf-8")
    out = tmp_path / "out"
    result = runner.invoke(app, ["follow", str(waypoints), "--out", str(out), "--playback"])
    assert result.exit_code == 0, result.output
    assert "goal reached" in result.output
    # At the paper's 0.4 s a transition the tripod takes 4 s for 0.3 m.
    assert json.loads((out / "path.json").read_text())["duration_s"] < 3.0


def test_adapt_refuses_bad_faults_and_seeds_in_one_sentence(tmp_path):
    for args, words in (
        (["--fault", "L9:missing"], "unknown leg 'L9'"),
        (["--fault", "L1:missing", "--seeds", "x"], "--seeds takes whole numbers"),
        (["--fault", "L1:missing", "--seeds", ""], "--seeds needs at least one seed"),
        (["--fault", "L1:missing", "--seeds", "0,1,0"], "gives seed 0 more than once"),
        (["--fault", "L1:missing", "--seeds", "-1"], "--seeds must be at least 0"),
        (["--fault", "L1:missing", "--physics", "friction=0"], "friction must be within"),
        (["--fault", "L1:missing", "--physics", "grip=1"], "physics is NAME=VALUE"),
        (["--fault", "L1:missing,L1:weak"], "leg L1 has two faults"),
        (["--fault", "L1:missing", "--workers", "0"], "--workers must be a whole number"),
        (["--fault", "L1:missing", "--budget", "12"], "--budget (12) must exceed the diagnosis"),
    ):
        result = runner.invoke(app, ["adapt", str(tmp_path), *args, "--out", str(tmp_path)])
        assert result.exit_code == 2 and words in result.output
        assert "Traceback" not in result.output


def test_evaluate_warns_when_the_run_was_made_under_other_software(tmp_path):
    from hexagait.learning.config import preset_config
    from hexagait.learning.trainer import Trainer

    run = tmp_path / "run"
    Trainer.create(preset_config("default", robots=8, iterations=256, eval_every=256), run).run()
    result = runner.invoke(app, ["evaluate", str(run), "--transitions", "8"])
    assert result.exit_code == 0, result.output
    assert "warning" not in result.output
    config = run / "config.toml"
    text = config.read_text()
    numpy_line = next(line for line in text.splitlines() if line.startswith("numpy = "))
    config.write_text(text.replace(numpy_line, 'numpy = "1.26.0"'))
    result = runner.invoke(app, ["evaluate", str(run), "--transitions", "8"])
    assert result.exit_code == 0, result.output
    now = numpy_line.split('"')[1]
    assert f"warning: this machine's software is not the run's (numpy 1.26.0 -> {now})" in (
        result.output
    )
    evaluation = json.loads((run / "evaluation.json").read_text())
    assert evaluation["version_differences"] == [f"numpy 1.26.0 -> {now}"]
    assert evaluation["versions"]["numpy"] == now


def test_an_agent_with_nan_in_its_q_table_is_refused_in_one_sentence(tmp_path):
    import numpy as np

    from hexagait.learning.config import preset_config
    from hexagait.learning.rundir import RunDir
    from hexagait.learning.trainer import Trainer

    run = tmp_path / "run"
    Trainer.create(preset_config("default", robots=8, iterations=256, eval_every=256), run).run()
    arrays = RunDir(run).load_checkpoint()
    allowed = np.argwhere(arrays["mask"])[0]
    arrays["q"] = arrays["q"].copy()
    arrays["q"][tuple(allowed)] = np.nan
    RunDir(run).save_checkpoint(arrays)
    for command in (["evaluate", str(run)], ["export", str(run)], ["train", "--resume", str(run)]):
        result = runner.invoke(app, command)
        assert result.exit_code == 2, (command, result.output)
        assert "the Q table holds NaN or infinite values" in result.output
        assert "Traceback" not in result.output
    assert not (run / "export").exists() and not (run / "evaluation.json").exists()


@pytest.mark.parametrize(
    ("seeds", "message"),
    [("0,0", "--seeds gives seed 0 more than once"), (" , ", "--seeds needs at least one seed")],
)
def test_a_sweep_refuses_seeds_given_twice_or_none(tmp_path, seeds, message):
    result = runner.invoke(app, ["sweep", "--out", str(tmp_path / "s"), "--seeds", seeds])
    assert result.exit_code == 2 and message in result.output
    assert not (tmp_path / "s").exists()


def test_train_set_reaches_a_simulator_key_and_is_recorded(tmp_path):
    run = tmp_path / "run"
    args = ["train", "--out", str(run), "--robots", "8", "--iterations", "64"]
    result = runner.invoke(app, [*args, "--set", "sim.settle_s=0.12", "--set", "alpha=0.4"])
    assert result.exit_code == 0, result.output
    saved = (run / "config.toml").read_text()
    assert "settle_s = 0.12" in saved and "alpha = 0.4" in saved
    result = runner.invoke(app, ["train", "--resume", str(run), "--set", "alpha=0.5"])
    assert result.exit_code == 2 and "only --iterations may change" in result.output
    bad = runner.invoke(app, ["train", "--out", str(tmp_path / "b"), "--set", "sim.settle_s=x"])
    assert (
        bad.exit_code == 2 and "--set: sim.settle_s must be a finite number, got 'x'" in bad.output
    )
