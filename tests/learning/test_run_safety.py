"""A run folder no one can corrupt: locks, stop signals, bad numbers, resumes from anywhere."""

import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from typer.testing import CliRunner

from hexagait.checkpoint import load_checkpoint
from hexagait.cli import app
from hexagait.learning.config import preset_config
from hexagait.learning.rundir import RunDir, RunLockedError
from hexagait.learning.trainer import NotFiniteError, Trainer

SMALL = {"robots": 8, "eval_every": 256, "checkpoint_every": 512, "eval_transitions": 8}
runner = CliRunner()


def small(**kw):
    return preset_config("default", **{**SMALL, **kw})


def start_training(run, *extra):
    command = [sys.executable, "-m", "hexagait", "train", "--out", str(run), "--robots", "8"]
    process = subprocess.Popen(
        [*command, *extra], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True
    )
    deadline = time.time() + 120
    while not (run / "metrics.csv").exists() and time.time() < deadline:
        time.sleep(0.05)
    time.sleep(1.0)  # into the training loop
    return process


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM])
def test_a_stop_signal_checkpoints_and_resume_finishes_the_same_run(tmp_path, signum):
    run = tmp_path / "run"
    process = start_training(run, "--iterations", "4096")  # no checkpoint before 8,192
    process.send_signal(signum)
    output, _ = process.communicate(timeout=120)
    assert process.returncode == 128 + signum, output
    assert "checkpoint saved, continue: hexagait train --resume" in output
    stopped_at = int(load_checkpoint(run / "agent.npz")["iteration"])
    assert 0 < stopped_at < 4096
    Trainer.resume(run).run()
    Trainer.create(preset_config("default", robots=8, iterations=4096), tmp_path / "whole").run()
    assert (run / "agent.npz").read_bytes() == (tmp_path / "whole" / "agent.npz").read_bytes()
    rows = [RunDir(p).read_metrics(("iteration", "mean_reward")) for p in (run, tmp_path / "whole")]
    np.testing.assert_array_equal(rows[0]["mean_reward"], rows[1]["mean_reward"])


def test_two_trainings_into_one_folder_one_refuses_and_the_other_is_intact(tmp_path):
    run = tmp_path / "run"
    first = start_training(run, "--iterations", "1000000", "--seed", "0")
    try:
        second = runner.invoke(app, ["train", "--out", str(run), "--seed", "1", "--force"])
        assert second.exit_code == 2
        assert f"is being written by another hexagait process (pid {first.pid})" in second.output
        assert len(second.output.strip().splitlines()) == 1
    finally:
        first.send_signal(signal.SIGTERM)
        first.communicate(timeout=120)
    agent, config = RunDir(run).load_agent()
    assert config.seed == 0 and agent.iteration > 0


def test_a_run_killed_before_its_first_checkpoint_starts_over_on_resume(tmp_path):
    run = tmp_path / "run"
    process = start_training(run, "--iterations", "4096")  # its only checkpoint at the end
    process.kill()
    process.wait()
    assert not (run / "agent.npz").exists()
    (run / ".agent.npz.x1y2.tmp").write_bytes(b"half a checkpoint")
    trainer = Trainer.resume(run)
    assert trainer.lock.stale_pid == process.pid  # the killed writer, reported as such
    assert not list(run.glob(".*.tmp"))
    assert trainer.run().iterations == 4096
    assert RunDir(run).load_config().iterations == 4096


def test_the_lock_is_released_when_a_run_ends(tmp_path):
    run = RunDir(tmp_path / "run")
    trainer = Trainer.create(small(iterations=256), run.path)
    with pytest.raises(RunLockedError, match="being written by another hexagait process"):
        run.lock()
    trainer.run()
    run.lock().release()  # free again


def test_a_nan_reward_stops_the_run_and_the_last_checkpoint_stays(tmp_path):
    run = tmp_path / "run"
    Trainer.create(small(iterations=512), run).run()
    before = (run / "agent.npz").read_bytes()
    trainer = Trainer.resume(run, iterations=1024)
    trainer.env.reward_function = lambda m: {"poison": np.full(len(m.x), np.nan)}
    with pytest.raises(NotFiniteError, match="reward of robot 0 is nan at iteration 512"):
        trainer.run()
    assert (run / "agent.npz").read_bytes() == before
    assert "nan" not in (run / "metrics.csv").read_text()


def test_resume_keeps_the_wall_time_and_survives_an_empty_metrics_file(tmp_path):
    run = tmp_path / "run"
    Trainer.create(small(iterations=512), run).run()
    last_wall_s = RunDir(run).read_metrics(("wall_s",))["wall_s"][-1]
    resumed = Trainer.resume(run, iterations=1024)
    assert resumed.wall_s == last_wall_s > 0
    resumed.run()
    assert np.all(np.diff(RunDir(run).read_metrics(("wall_s",))["wall_s"]) > 0)
    (run / "metrics.csv").write_text("")
    Trainer.resume(run, iterations=1280).run()
    assert (run / "metrics.csv").read_text().startswith("iteration,epsilon")


def test_a_full_disk_during_training_is_one_sentence(tmp_path, monkeypatch):
    def full(self, arrays):
        raise OSError(28, "No space left on device", str(self.agent_path))

    monkeypatch.setattr(RunDir, "save_checkpoint", full)
    run = tmp_path / "run"
    result = runner.invoke(app, ["train", "--out", str(run), "--robots", "8", "--iterations", "64"])
    assert result.exit_code == 2
    assert f"cannot use {run / 'agent.npz'}: No space left on device" in result.output
    assert "Traceback" not in result.output


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--seed", "-1"], "--seed must be at least 0, got -1"),
        (["--seed", str(2**64)], "--seed must be below 9,223,372,036,854,775,808"),
        (["--robots", "100000"], "--robots must be at most 4,096"),
        (["--reward", "nice"], "unknown reward 'nice'"),
        (["--reward", "/nonexistent.toml"], "cannot read the rule file"),
    ],
)
def test_bad_numbers_leave_no_folder_behind(tmp_path, args, message):
    run = tmp_path / "run"
    result = runner.invoke(app, ["train", "--out", str(run), *args])
    assert result.exit_code == 2 and message in result.output
    assert not run.exists()


def test_a_run_keeps_its_own_checked_copy_of_its_rule_file(tmp_path, monkeypatch):
    from hexagait.reward import DEFAULT_RULES

    mine = tmp_path / "mine.toml"
    mine.write_bytes(DEFAULT_RULES.read_bytes())
    monkeypatch.chdir(tmp_path)
    Trainer.create(small(iterations=256, reward="mine.toml"), tmp_path / "run").run()
    mine.write_text("edited after training")  # the user's file changes; the run's copy does not
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    run = RunDir(tmp_path / "run")
    (copy,) = run.path.glob("rules-*.toml")
    assert copy.read_bytes() == DEFAULT_RULES.read_bytes()
    assert run.load_config().reward == str(copy)
    Trainer.resume(run.path, iterations=512).run()
    assert f'reward = "{copy.name}"' in run.config_path.read_text()
    copy.write_text(copy.read_text().replace("[[rules]]", "# edited\n[[rules]]", 1))
    with pytest.raises(ValueError, match="has changed since the run began"):
        run.load_config()
