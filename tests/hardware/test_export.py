import json
import subprocess
import sys

import numpy as np
import pytest
from typer.testing import CliRunner

from hexagait.cli import app
from hexagait.gaits import GAITS, cycle_states
from hexagait.hardware.calibration import Calibration
from hexagait.hardware.export import export_run, learned_gait, replay_file
from hexagait.learning.rundir import RunDir
from hexagait.outputs import check_belongs
from hexagait.states import state_string

runner = CliRunner()


def test_the_learned_gait_is_the_stand_up_and_one_cycle(tripod_run):
    agent, config = RunDir(tripod_run).load_agent()
    standup, cycle = learned_gait(agent, config)
    tripod = cycle_states(GAITS["tripod"])
    assert standup == [tripod[-1]]
    assert [state_string(s) for s in cycle] == [state_string(s) for s in tripod]


@pytest.fixture(scope="module")
def exported(tripod_run, tmp_path_factory):
    out = tmp_path_factory.mktemp("exported")
    return export_run(tripod_run, out, rate_hz=50.0, cycles=3), out


def test_export_writes_every_file_and_its_checks(exported):
    summary, out = exported
    for name in summary["files"]:
        assert (out / name).is_file()
    saved = json.loads((out / "export.json").read_text())
    assert saved["round_trip"]["distance_ratio"] >= 0.95
    assert abs(saved["round_trip"]["heading_difference_deg"]) < 2.0
    assert len(saved["torques"]) == 18
    assert all(row["max_speed_deg_s"] <= row["speed_limit_deg_s"] for row in saved["joints"])


def test_replaying_the_csv_walks_the_round_trips_distance(exported):
    summary, out = exported
    replayed = replay_file(out / "gait.csv")
    assert replayed.distance_m == pytest.approx(summary["round_trip"]["replayed_distance_m"])
    assert replayed.distance_m > 0.2


def test_a_trajectory_beyond_a_limit_is_refused_and_nothing_written(tripod_run, tmp_path):
    calibration = tmp_path / "narrow.toml"
    narrow = "limits_deg = [-72.0, 100.0]"  # a lifted femur reaches -73.8 deg
    calibration.write_text(Calibration.load().text.replace("limits_deg = [-100.0, 100.0]", narrow))
    out = tmp_path / "out"
    with pytest.raises(ValueError) as refused:
        export_run(tripod_run, out, calibration_path=calibration, cycles=1)
    message = str(refused.value)
    assert message.startswith("L1_femur (servo 3) at 0.000 s: -73.8 deg is beyond its range")
    assert "--clip" in message
    assert not out.exists()


def test_clip_clips_and_lists_the_frames(tripod_run, tmp_path):
    calibration = tmp_path / "narrow.toml"
    narrow = "limits_deg = [-9.0, 75.0]"  # the coxae swing 10 deg either way
    calibration.write_text(Calibration.load().text.replace("limits_deg = [-75.0, 75.0]", narrow))
    out = tmp_path / "out"
    clipped = export_run(tripod_run, out, calibration_path=calibration, cycles=1, allow_clip=True)
    assert clipped["clipped_frames"]["50 Hz"] and clipped["clipped_frames"]["30 Hz"]
    coxae = [row for row in clipped["joints"] if row["joint"].endswith("coxa")]
    assert all(row["min_servo_deg"] >= -9.0 for row in coxae)
    assert (out / "gait.csv").is_file()


def test_cli_export_and_replay(tripod_run, tmp_path):
    out = tmp_path / "cli"
    result = runner.invoke(app, ["export", str(tripod_run), "--out", str(out), "--cycles", "2"])
    assert result.exit_code == 0, result.output
    assert "of the simulator's" in result.output and "L2_femur" in result.output
    result = runner.invoke(app, ["replay", str(out / "gait.yaml")])
    assert result.exit_code == 0, result.output
    assert "no fall" in result.output
    for bad in (["export", str(tripod_run), "--rate", "0"], ["replay", str(out / "export.json")]):
        result = runner.invoke(app, bad)
        assert result.exit_code == 2
        assert "Traceback" not in result.output


def test_the_default_export_folder_is_the_runs(tripod_run):
    summary = export_run(tripod_run, cycles=1)
    assert summary["out"] == str(RunDir(tripod_run).export_dir)
    assert np.isfinite(summary["round_trip"]["distance_ratio"])


def test_the_report_shows_the_export(tripod_run, tmp_path):
    import shutil

    from hexagait.viz.report import _export_html

    run = tmp_path / "run"
    shutil.copytree(tripod_run, run, ignore=shutil.ignore_patterns("export", ".lock"))
    assert "Not exported yet" in _export_html(RunDir(run))
    export_run(run, cycles=1)
    section = _export_html(RunDir(run))
    assert "of the simulator&#x27;s distance" in section
    assert "over the continuous-load advice" in section


def test_a_playback_exports_at_servo_speed_and_replays_as_the_simulator_walks(tripod_run, tmp_path):
    from hexagait.sim.playback import Playback

    paper = export_run(tripod_run, tmp_path / "paper", cycles=4)
    fast = export_run(tripod_run, tmp_path / "fast", cycles=4, playback=Playback())
    assert fast["playback"]["servo_margin"] == Playback().servo_margin
    assert paper["playback"] is None
    assert fast["duration_s"] < 0.6 * paper["duration_s"]
    trip = fast["round_trip"]
    assert not trip["replayed_fallen"] and 0.9 < trip["distance_ratio"] < 1.1
    assert trip["replayed_distance_m"] > 0.9 * paper["round_trip"]["replayed_distance_m"]
    result = runner.invoke(
        app,
        [
            "export",
            str(tripod_run),
            "--out",
            str(tmp_path / "cli"),
            "--playback",
            "--servo-margin",
            "2",
        ],
    )
    assert result.exit_code == 2 and "servo margin must be in" in result.output


def test_an_edited_calibration_copy_is_used_and_kept_not_replaced(tripod_run, tmp_path):
    out = tmp_path / "export"
    export_run(tripod_run, out, rate_hz=50.0, cycles=1)
    default_csv = (out / "gait.csv").read_text()
    copy = out / "calibration.toml"
    edited = copy.read_text().replace("offset_deg = 0.0", "offset_deg = 2.0", 1)
    assert edited != copy.read_text()
    copy.write_text(edited)
    summary = export_run(tripod_run, out, rate_hz=50.0, cycles=1)
    assert copy.read_text() == edited  # the user's edits are kept ...
    assert summary["calibration"] == str(copy)  # ... used, and named
    assert (out / "gait.csv").read_text() != default_csv  # the coxa offsets moved the ticks
    result = runner.invoke(app, ["export", str(tripod_run), "--out", str(out), "--cycles", "1"])
    assert result.exit_code == 0 and f"calibration: {copy}" in result.output
    # Another calibration given would replace the edited copy: refused, nothing written.
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    given = tmp_path / "mine.toml"
    given.write_text(Calibration.load().text)
    args = ["export", str(tripod_run), "--out", str(out), "--calibration", str(given)]
    result = runner.invoke(app, args)
    assert result.exit_code == 2 and "has been edited" in result.output
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before


def test_an_export_that_fails_midway_leaves_the_last_one_whole(tripod_run, tmp_path, monkeypatch):
    from hexagait.hardware import formats

    out = tmp_path / "export"
    summary = export_run(tripod_run, out, rate_hz=7.3, cycles=1)  # frames round past the end
    assert summary["frames"] == 15 and (out / "gait_poses.h").is_file()
    before = {p.name: p.read_bytes() for p in out.iterdir()}

    def broken(*args, **kwargs):
        raise ValueError("the pose header cannot be made")

    monkeypatch.setattr(formats, "write_pose_header", broken)
    with pytest.raises(ValueError, match="cannot be made"):
        export_run(tripod_run, out, rate_hz=50.0, cycles=2)
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before  # no staging left either


KILLED_EXPORT = """
import os, signal, sys
from hexagait import outputs
from hexagait.hardware.export import export_run
point = sys.argv[3]
outputs.FAULT_HOOK = lambda at: os.kill(os.getpid(), signal.SIGKILL) if at == point else None
export_run(sys.argv[1], sys.argv[2], rate_hz=float(sys.argv[4]), cycles=1)
"""


def whole_export(out):
    """The export's files, checked to be the set its export.json records."""
    summary = json.loads((out / "export.json").read_text())
    assert sorted(p.name for p in out.iterdir()) == sorted(summary["files"])
    for name in summary["files"]:
        check_belongs(out / name, "export.json")
    return summary


@pytest.mark.parametrize("point", ["staged gait.csv", "staged gait_poses.h", "swapped"])
def test_an_export_killed_at_any_step_leaves_one_whole_set(tripod_run, tmp_path, point):
    out = tmp_path / "export"
    export_run(tripod_run, out, rate_hz=50.0, cycles=1)
    args = [sys.executable, "-c", KILLED_EXPORT, str(tripod_run), str(out), point, "20"]
    assert subprocess.run(args, capture_output=True).returncode == -9
    rate = 20.0 if point == "swapped" else 50.0
    assert whole_export(out)["rate_hz"] == rate
    assert replay_file(out / "gait.csv").distance_m > 0.05  # replay takes it
    export_run(tripod_run, out, rate_hz=50.0, cycles=1)  # clears what the kill left
    assert sorted(p.name for p in tmp_path.iterdir()) == ["export"]


def test_exports_into_one_folder_at_once_leave_one_of_them_whole(tripod_run, tmp_path):
    out = tmp_path / "export"
    script = "import sys; from hexagait.hardware.export import export_run; " + (
        "export_run(sys.argv[1], sys.argv[2], rate_hz=float(sys.argv[3]), cycles=1)"
    )
    writers = [
        subprocess.Popen([sys.executable, "-c", script, str(tripod_run), str(out), rate])
        for rate in ("20", "50")
    ]
    assert [writer.wait() for writer in writers] == [0, 0]
    assert whole_export(out)["rate_hz"] in (20.0, 50.0)


def test_replay_refuses_files_of_two_exports_and_reads_the_calibration_beside(tripod_run, tmp_path):
    first, second = tmp_path / "first", tmp_path / "second"
    export_run(tripod_run, first, rate_hz=50.0, cycles=1)
    export_run(tripod_run, second, rate_hz=20.0, cycles=1)
    (first / "gait.csv").write_bytes((second / "gait.csv").read_bytes())
    result = runner.invoke(app, ["replay", str(first / "gait.csv")])
    assert result.exit_code == 2 and "is not the file that" in result.output
    # The ticks came from the calibration beside them: replay reads it, not the defaults.
    copy = second / "calibration.toml"
    copy.write_text(copy.read_text().replace("offset_deg = 0.0", "offset_deg = 2.0", 1))
    with pytest.raises(ValueError, match=r"calibration\.toml is not the file"):
        replay_file(second / "gait.csv")
    export_run(tripod_run, second, rate_hz=20.0, cycles=1)  # made again from the edited copy
    beside = replay_file(second / "gait.csv")
    assert beside.distance_m == replay_file(second / "gait.csv", copy).distance_m
    assert beside.calibration == str(copy)  # and says so
    said = runner.invoke(app, ["replay", str(second / "gait.csv")])
    assert said.exit_code == 0 and f"ticks read through {copy}" in said.output
    assert replay_file(second / "gait.yaml").calibration == ""  # radians: none needed


def test_an_export_into_a_folder_of_other_files_is_refused_unless_forced(tripod_run, tmp_path):
    out = tmp_path / "robot"
    out.mkdir()
    (out / "gait.csv").write_text("my own trajectory")
    args = ["export", str(tripod_run), "--out", str(out), "--cycles", "1"]
    result = runner.invoke(app, args)
    assert result.exit_code == 2 and "did not write there (gait.csv)" in result.output
    assert (out / "gait.csv").read_text() == "my own trajectory"
    result = runner.invoke(app, ["export", str(tripod_run), "--out", str(tripod_run)])
    assert result.exit_code == 2 and "agent.npz, config.toml" in result.output  # a run
    assert runner.invoke(app, [*args, "--force"]).exit_code == 0
    whole_export(out)
