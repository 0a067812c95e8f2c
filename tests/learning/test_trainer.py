import csv
import os
import signal
import subprocess
import sys
import time

import pytest

from hexagait.checkpoint import load_checkpoint
from hexagait.learning.agent import make_agent
from hexagait.learning.config import TrainConfig, preset_config
from hexagait.learning.trainer import Trainer, cycle_text
from hexagait.scenario import Scenario

SMALL = {
    "robots": 8,
    "iterations": 1024,
    "eval_every": 256,
    "checkpoint_every": 512,
    "eval_transitions": 8,
}


def read_metrics(run):
    with open(run / "metrics.csv", newline="") as handle:
        return list(csv.reader(handle))


def small(**kw):
    return preset_config("default", **{**SMALL, **kw})


def test_same_seed_gives_a_byte_identical_agent(tmp_path):
    for name in ("a", "b"):
        Trainer.create(small(seed=5), tmp_path / name).run()
    assert (tmp_path / "a" / "agent.npz").read_bytes() == (
        tmp_path / "b" / "agent.npz"
    ).read_bytes()
    Trainer.create(small(seed=6), tmp_path / "c").run()
    assert (tmp_path / "c" / "agent.npz").read_bytes() != (
        tmp_path / "a" / "agent.npz"
    ).read_bytes()


def test_resume_equals_an_uninterrupted_run(tmp_path):
    Trainer.create(small(seed=2), tmp_path / "whole").run()
    Trainer.create(small(seed=2, iterations=512), tmp_path / "split").run()
    Trainer.resume(tmp_path / "split", iterations=1024).run()
    whole, split = tmp_path / "whole", tmp_path / "split"
    assert (whole / "agent.npz").read_bytes() == (split / "agent.npz").read_bytes()
    rows = [read_metrics(run)[1:] for run in (whole, split)]
    assert [r[:8] for r in rows[0]] == [r[:8] for r in rows[1]]  # all but wall time


def test_a_run_resumed_after_it_converged_trains_no_further(tmp_path):
    # A sweep's worker killed after its run converged, before the evaluation, leaves a
    # checkpoint that says so; the uninterrupted run had stopped there, so must this.
    run = tmp_path / "run"
    Trainer.create(small(seed=2, iterations=512), run).run()
    trainer = Trainer.resume(run, iterations=1024)
    trainer.monitor.converged_at = 256  # what a converged run's checkpoint holds
    trainer.checkpoint()
    trainer.release()
    saved = (run / "agent.npz").read_bytes()
    result = Trainer.resume(run).run()
    assert result.iterations == 512 and result.converged_at == 256
    assert (run / "agent.npz").read_bytes() == saved
    assert len(read_metrics(run)) == 1 + 2  # the header and its two evaluations
    onward = Trainer.resume(run)  # where the run goes on past convergence, it trains on
    onward.config = onward.config.replaced(stop_on_convergence=False)
    assert onward.run().iterations == 1024


def test_resume_of_a_randomised_noisy_run_equals_an_uninterrupted_one(tmp_path):
    # each episode draws its robot's physics, touch noise among them
    noisy = {"randomize_physics": True, "horizon": 8}
    Trainer.create(small(seed=3, **noisy), tmp_path / "whole").run()
    Trainer.create(small(seed=3, iterations=512, **noisy), tmp_path / "split").run()
    Trainer.resume(tmp_path / "split", iterations=1024).run()
    whole, split = tmp_path / "whole", tmp_path / "split"
    assert (whole / "agent.npz").read_bytes() == (split / "agent.npz").read_bytes()
    plain = tmp_path / "plain"
    Trainer.create(small(seed=3, horizon=8), plain).run()
    assert (plain / "agent.npz").read_bytes() != (whole / "agent.npz").read_bytes()


def test_resume_of_a_terrain_curriculum_run_equals_an_uninterrupted_one(tmp_path):
    # each robot's tile and level at a checkpoint come back with it
    ground = {"terrain_curriculum": "rough,steps", "horizon": 4}
    Trainer.create(small(seed=4, **ground), tmp_path / "whole").run()
    Trainer.create(small(seed=4, iterations=512, **ground), tmp_path / "split").run()
    Trainer.resume(tmp_path / "split", iterations=1024).run()
    whole, split = tmp_path / "whole", tmp_path / "split"
    assert (whole / "agent.npz").read_bytes() == (split / "agent.npz").read_bytes()
    assert load_checkpoint(whole / "agent.npz")["terrain_level"].shape == (8,)
    assert TrainConfig.load(whole / "config.toml").curriculum.terrains.kinds == ("rough", "steps")
    with pytest.raises(ValueError, match="give the run a horizon"):
        small(terrain_curriculum="rough", horizon=0)


def test_run_directory_files(tmp_path):
    result = Trainer.create(small(), tmp_path / "run").run()
    run = tmp_path / "run"
    config = TrainConfig.load(run / "config.toml")
    assert config == small()
    arrays = load_checkpoint(run / "agent.npz")
    assert int(arrays["iteration"]) == result.iterations == 1024
    header, *rows = read_metrics(run)
    assert header[:3] == ["iteration", "epsilon", "mean_reward"] and len(rows) == 4
    with pytest.raises(ValueError, match="already holds a run"):
        Trainer.create(small(), run)


def test_a_refused_run_leaves_a_users_folder_as_it_was(tmp_path):
    folder = tmp_path / "mine"
    folder.mkdir()
    (folder / "metrics.csv").write_text("a user's own metrics\n")
    with pytest.raises(ValueError, match="already holds a run"):
        Trainer.create(small(), folder)
    assert [p.name for p in folder.iterdir()] == ["metrics.csv"]  # no .lock left behind


def test_killed_run_leaves_a_loadable_checkpoint(tmp_path):
    run = tmp_path / "run"
    command = [
        sys.executable,
        "-m",
        "hexagait",
        "train",
        "--out",
        str(run),
        "--robots",
        "8",
        "--iterations",
        "1000000",
    ]
    process = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.time() + 120
        while not (run / "agent.npz").exists() and time.time() < deadline:
            time.sleep(0.2)
        time.sleep(0.5)
    finally:
        os.kill(process.pid, signal.SIGKILL)
        process.wait()
    arrays = load_checkpoint(run / "agent.npz")
    assert int(arrays["iteration"]) >= 8192
    resumed = Trainer.resume(run, iterations=int(arrays["iteration"]) + 64)
    assert resumed.agent.iteration == int(arrays["iteration"])


def test_default_preset_learns_the_tripod_from_s0(tmp_path):
    from hexagait.analysis.evaluate import evaluate_agent
    from hexagait.gaits import GAITS, cycle_states

    trainer = Trainer.create(preset_config("default", iterations=30_000, seed=0), tmp_path / "run")
    result = trainer.run()
    tripod = tuple(sorted(cycle_states(GAITS["tripod"])))
    assert tuple(sorted(result.greedy_cycle)) == tripod, cycle_text(result.greedy_cycle)
    assert result.converged_at is not None and result.converged_at <= 30_000
    evaluation = evaluate_agent(result.agent, trainer.config, transitions=120)
    learned = evaluation["learned"]
    assert evaluation["speed_ratio"] >= 1.0 - 1e-9
    assert abs(learned["heading_drift_deg"]) <= 5.0
    assert learned["falls"] == 0 and learned["body_contacts_after_standing"] == 0


@pytest.mark.parametrize(
    ("faults", "mirrored"),
    [((), True), (("L2:missing",), False), (("L2:missing", "R2:missing"), True)],
)
def test_mirror_images_are_learned_only_while_the_robot_is_symmetric(faults, mirrored):
    config = preset_config("default", scenario=Scenario.build(faults))
    assert config.learning.mirror
    assert make_agent(config).mirror is mirrored


def test_a_planned_run_refuses_more_learning(tmp_path):
    import json

    import numpy as np

    from hexagait.learning.rundir import PLAN_KEY, RunDir

    Trainer.create(small(iterations=256), tmp_path / "run").run()
    run = RunDir(tmp_path / "run")
    arrays = run.load_checkpoint()
    arrays[PLAN_KEY] = np.array(json.dumps({"chosen": "learned"}))
    run.save_checkpoint(arrays)
    assert run.planned()
    with pytest.raises(ValueError, match="was planned"):
        Trainer.resume(run.path, iterations=512)


def test_a_warm_started_run_starts_from_its_sources_values_and_resumes_exactly(tmp_path):
    import numpy as np

    Trainer.create(small(seed=1), tmp_path / "flat").run()
    source = load_checkpoint(tmp_path / "flat" / "agent.npz")["q"]
    warm = small(seed=2, warm_start=str(tmp_path / "flat"))
    started = Trainer.create(warm, tmp_path / "warm")
    mask = started.agent.mask
    np.testing.assert_array_equal(started.agent.q[mask], source[mask])
    assert np.all(np.isneginf(started.agent.q[~mask]))
    started.release()
    Trainer.create(warm, tmp_path / "whole", replace=True).run()
    Trainer.create(
        small(seed=2, warm_start=str(tmp_path / "flat"), iterations=512), tmp_path / "split"
    ).run()
    Trainer.resume(tmp_path / "split", iterations=1024).run()
    whole = (tmp_path / "whole" / "agent.npz").read_bytes()
    assert whole == (tmp_path / "split" / "agent.npz").read_bytes()
    with pytest.raises(ValueError, match="not a training run"):
        Trainer.create(small(warm_start=str(tmp_path / "nowhere")), tmp_path / "bad")


def test_a_forced_run_leaves_the_old_one_whole_until_its_first_checkpoint(tmp_path):
    run = tmp_path / "run"
    Trainer.create(small(), run).run()
    (run / "notes.txt").write_text("a user's notes")
    before = {name: (run / name).read_bytes() for name in ("agent.npz", "config.toml")}
    command = [sys.executable, "-m", "hexagait", "train", "--out", str(run), "--force"]
    command += ["--robots", "8", "--iterations", "1000000", "--seed", "1"]
    process = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)
    deadline = time.time() + 120
    while not list(tmp_path.glob(".run.new-*/metrics.csv")) and time.time() < deadline:
        time.sleep(0.05)
    time.sleep(1.0)  # training, before its first checkpoint (8,192 iterations)
    process.kill()
    process.wait()
    assert {name: (run / name).read_bytes() for name in before} == before  # the old run
    replacing = Trainer.create(small(seed=1), run, replace=True)  # clears what the kill left
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".run.new-")] == [
        replacing.run_dir.path.name
    ]
    assert (run / "agent.npz").read_bytes() == before["agent.npz"]  # still, until...
    replacing.run()  # ... its first checkpoint swaps the folders
    assert TrainConfig.load(run / "config.toml").seed == 1
    assert (run / "notes.txt").read_text() == "a user's notes"  # kept
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]


def test_a_forced_run_keeps_a_users_files_in_figures_and_the_export(tmp_path):
    run = tmp_path / "run"
    Trainer.create(small(), run).run()
    (run / "figures").mkdir()
    (run / "figures" / "q_table.png").write_bytes(b"the old run's figure")
    (run / "figures" / "my_plot.pdf").write_bytes(b"mine")
    (run / "export").mkdir()
    (run / "export" / "launch.py").write_text("mine")
    Trainer.create(small(seed=1), run, replace=True).run()
    assert (run / "figures" / "my_plot.pdf").read_bytes() == b"mine"
    assert not (run / "figures" / "q_table.png").exists()  # the old run's, replaced
    assert (run / "export" / "launch.py").read_text() == "mine"  # a robot's files stay


def test_a_stop_before_a_forced_runs_first_checkpoint_keeps_the_old_run(tmp_path):
    run = tmp_path / "run"
    Trainer.create(small(), run).run()
    before = (run / "agent.npz").read_bytes()
    command = [sys.executable, "-m", "hexagait", "train", "--out", str(run), "--force"]
    command += ["--robots", "8", "--iterations", "1000000", "--seed", "1"]
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    deadline = time.time() + 120
    while not list(tmp_path.glob(".run.new-*/metrics.csv")) and time.time() < deadline:
        time.sleep(0.05)
    time.sleep(1.0)  # training, before its first checkpoint
    process.send_signal(signal.SIGINT)
    output, _ = process.communicate(timeout=120)
    assert process.returncode == 128 + signal.SIGINT, output
    assert f"before the new run's first checkpoint: {run} is as it was" in output
    assert (run / "agent.npz").read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]


def test_training_steps_never_compute_the_work_and_slip_its_reward_does_not_read(
    tmp_path, monkeypatch
):
    """Only the greedy evaluations' walks read them (a walk keeps them): one settle per
    evaluation transition, none for the learners' steps."""
    from hexagait.sim import sensing

    computed = []
    work_and_slip = sensing.work_and_slip

    def counted(qpos, *args):
        computed.append(len(qpos))
        return work_and_slip(qpos, *args)

    monkeypatch.setattr(sensing, "work_and_slip", counted)
    Trainer.create(small(iterations=512, eval_every=256), tmp_path / "run").run()
    assert computed and set(computed) == {1}  # one robot: the evaluations' walks
