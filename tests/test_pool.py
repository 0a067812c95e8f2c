"""A local sweep that a signal stops as a whole: checkpoints, one sentence, no worker left."""

import os
import pickle
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from hexagait import pool
from hexagait.learning.trainer import TrainingStoppedError
from hexagait.pool import PoolStoppedError, call_unless_stopped


def test_stops_cross_processes_with_their_signal():
    stop = pickle.loads(pickle.dumps(TrainingStoppedError(signal.SIGTERM, 1234)))
    assert (stop.signum, stop.iteration, str(stop)) == (
        15,
        1234,
        "stopped by SIGTERM at iteration 1,234",
    )
    assert pickle.loads(pickle.dumps(PoolStoppedError(signal.SIGINT))).signum == signal.SIGINT


def test_a_stopped_worker_starts_no_task_after_it(monkeypatch):
    monkeypatch.setattr(pool, "_STOPPED", [])
    calls = []

    def stopped(name):
        calls.append(name)
        raise TrainingStoppedError(signal.SIGINT, 10)

    assert call_unless_stopped(calls.append, "first", stops=(TrainingStoppedError,)) is None
    with pytest.raises(TrainingStoppedError):
        call_unless_stopped(stopped, "second", stops=(TrainingStoppedError,))
    with pytest.raises(PoolStoppedError, match="SIGINT"):
        call_unless_stopped(calls.append, "third", stops=(TrainingStoppedError,))
    assert calls == ["first", "second"]


def _children(pid):
    """The processes ``pid`` started (Linux's /proc)."""
    found = []
    for task in Path(f"/proc/{pid}/task").iterdir():
        found += [int(p) for p in (task / "children").read_text().split()]
    return found


def _alive(pid):
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except FileNotFoundError:
        return False
    return state != "Z"


def start_sweep(out):
    """A sweep of two long runs on two workers, once both are training."""
    command = [sys.executable, "-m", "hexagait", "sweep", "--out", str(out), "--seeds", "0,1"]
    command += ["--robots", "8", "--iterations", "1000000", "--workers", "2"]
    process = subprocess.Popen(  # SIGINT ignored, as a background job's (and pytest-xdist's) is
        command,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_IGN),
    )
    deadline = time.time() + 120
    runs = [out / f"default-fuzzy-reduced-healthy-seed{s}" for s in (0, 1)]
    while not all((r / "metrics.csv").exists() for r in runs) and time.time() < deadline:
        time.sleep(0.1)
    time.sleep(1.0)  # into the training loops
    workers = [p for p in _children(process.pid) if "spawn_main" in _command(p)]
    assert len(workers) == 2
    return process, workers, runs


def _command(pid):
    return Path(f"/proc/{pid}/cmdline").read_bytes().decode(errors="replace")


def _gone_within(pids, seconds):
    deadline = time.time() + seconds
    while any(_alive(p) for p in pids) and time.time() < deadline:
        time.sleep(0.1)
    return not any(_alive(p) for p in pids)


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGINT])
def test_a_signal_to_the_sweep_stops_every_worker_with_a_checkpoint(tmp_path, signum):
    process, workers, runs = start_sweep(tmp_path / "sweep")
    process.send_signal(signum)  # to the sweep alone, not its process group
    output, _ = process.communicate(timeout=120)
    assert process.returncode == 128 + signum, output
    assert output.strip().splitlines()[0] == (
        f"sweep stopped by {signal.Signals(signum).name}; its runs saved checkpoints: "
        "run the same command to go on"
    )
    assert "Traceback" not in output
    assert _gone_within(workers, 30)
    assert all((r / "agent.npz").is_file() for r in runs)  # each run's checkpoint


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_workers_of_a_killed_sweep_stop_instead_of_running_on(tmp_path):
    process, workers, runs = start_sweep(tmp_path / "sweep")
    os.kill(process.pid, signal.SIGKILL)
    process.communicate(timeout=60)
    assert _gone_within(workers, 60)
    assert all((r / "agent.npz").is_file() for r in runs)  # they checkpointed first
