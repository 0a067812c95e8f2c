import matplotlib.image
import pytest

from hexagait.experiments.sweep import SweepSpec, _attempt, robot_batches, run_sweep
from hexagait.viz.text import finished_text

SMALL = {
    "robots": 8,
    "iterations": 512,
    "eval_every": 256,
    "checkpoint_every": 512,
    "eval_transitions": 8,
    "planner": "none",  # the sweep's mechanics, not the search (tests/analysis/test_planner.py)
}
SPEC = SweepSpec(seeds=[0, 1], faults=[[], ["L2:missing"]], overrides=SMALL)
COMPARED = (
    "name",
    "status",
    "iterations",
    "converged_at",
    "learned_speed_m_s",
    "speed_ratio",
    "falls",
    "gait_class",
)


def essentials(rows):
    return [{k: row[k] for k in COMPARED} for row in rows]


ENDED = []
"""What the local sweep's ``on_finished`` was told: (name, ended, total)."""


@pytest.fixture(scope="module")
def local_sweep(tmp_path_factory):
    out = tmp_path_factory.mktemp("sweep") / "local"

    def on_finished(row, ended, total):
        ENDED.append((row["name"], ended, total))

    rows, ran = run_sweep(SPEC, out, backend="local", workers=2, on_finished=on_finished)
    return out, rows, ran


def test_local_sweep_runs_every_task(local_sweep):
    out, rows, ran = local_sweep
    assert ran == 4 and [r["status"] for r in rows] == ["done"] * 4
    assert (out / "sweep.csv").read_text().count("\n") == 5
    assert not (out / "sweep.png").exists()  # the library returns rows; the CLI draws


def test_the_sweep_tells_of_each_task_as_it_ends(local_sweep):
    _, rows, _ = local_sweep
    assert sorted(name for name, _, _ in ENDED) == sorted(r["name"] for r in rows)
    assert [(ended, total) for _, ended, total in ENDED] == [(1, 4), (2, 4), (3, 4), (4, 4)]
    line = finished_text(rows[0])
    assert line.startswith(f"done {rows[0]['name']}: ") and "of the tripod" in line


def test_a_robots_seeds_share_a_worker_where_there_are_robots_enough():
    spec = SweepSpec(seeds=[0, 1, 2], faults=[[], ["L2:missing"]], overrides=SMALL)
    pending = [(name, config.to_toml()) for name, config in spec.tasks()]
    batches = robot_batches(pending, workers=2)
    assert [[name[-5:] for name, _ in b] for b in batches] == [["seed0", "seed1", "seed2"]] * 2
    assert ["L2-missing" in name for name, _ in batches[1]] == [True] * 3
    assert robot_batches(pending, workers=3) == [[item] for item in pending]
    # A robot and its mirror image share one: the planner searches each for both.
    spec = SweepSpec(seeds=[0, 1], faults=[["L1:stuck:F"], ["L2:missing"], ["R1:stuck:F"]])
    pending = [(name, config.to_toml()) for name, config in spec.tasks()]
    batches = robot_batches(pending, workers=2)
    assert all(name.endswith(("-search-seed0", "-search-seed1")) for name, _ in pending)  # auto
    assert [[name.split("-")[-3] for name, _ in b] for b in batches] == [
        ["F", "F", "F", "F"],
        ["missing", "missing"],
    ]
    assert ["R1" in name for name, _ in batches[0]] == [False, False, True, True]


def test_the_sweep_figure_groups_rows_by_configuration(local_sweep, tmp_path):
    from hexagait.viz.sweep import plot_sweep

    _, rows, _ = local_sweep
    assert [r["configuration"] for r in rows] == [
        "default-fuzzy-reduced-healthy",
        "default-fuzzy-reduced-healthy",
        "default-fuzzy-reduced-L2-missing",
        "default-fuzzy-reduced-L2-missing",
    ]
    pixels = matplotlib.image.imread(plot_sweep(rows, tmp_path / "sweep.png"))
    assert pixels.std() > 0.02


def test_the_sweep_figure_takes_seeds_that_agree_to_the_last_bit(tmp_path):
    from hexagait.viz.sweep import plot_sweep

    # Five equal speeds whose mean is an ulp above them: no negative whisker.
    rows = [
        {"status": "done", "configuration": "c", "speed_ratio": 0.9350724237877682,
         "converged_at": 18432, "explored_pairs": 100}
        for _ in range(5)
    ]  # fmt: skip
    assert plot_sweep(rows, tmp_path / "sweep.png").is_file()


def test_ray_sweep_gives_the_same_results(local_sweep, tmp_path):
    _, local_rows, _ = local_sweep
    ended = []
    rows, ran = run_sweep(
        SPEC, tmp_path / "ray", backend="ray", on_finished=lambda *told: ended.append(told)
    )
    assert ran == 4
    assert essentials(rows) == essentials(local_rows)
    assert sorted(row["name"] for row, _, _ in ended) == sorted(r["name"] for r in rows)
    assert [n for _, n, _ in ended] == [1, 2, 3, 4]


def test_restarted_sweep_finishes_only_the_missing_runs(local_sweep):
    out, rows, _ = local_sweep
    (out / rows[2]["name"] / "evaluation.json").unlink()  # as if killed before it finished
    ended = []
    again, ran = run_sweep(
        SPEC, out, backend="local", workers=1, on_finished=lambda *told: ended.append(told)
    )
    assert ran == 1
    assert essentials(again) == essentials(rows)
    assert [(row["name"], n, total) for row, n, total in ended] == [(rows[2]["name"], 4, 4)]


def test_a_second_sweep_into_a_folder_being_swept_is_refused_and_marks_nothing(local_sweep):
    from hexagait.learning.rundir import RunDir, RunLockedError

    out, rows, _ = local_sweep
    before = {str(p.relative_to(out)): p.read_bytes() for p in out.rglob("sweep-row.json")}
    with RunDir(out).lock(), pytest.raises(RunLockedError, match="being written by another"):
        run_sweep(SPEC, out, backend="local", workers=1)
    assert {str(p.relative_to(out)): p.read_bytes() for p in out.rglob("sweep-row.json")} == before
    assert all(row["status"] != "failed" for row in rows)


def test_a_failed_task_is_retried_once_then_reported(tmp_path):
    calls = []

    def flaky(name, toml, sweep_dir):
        calls.append(name)
        if len(calls) == 1:
            raise RuntimeError("first try fails")
        (tmp_path / name).mkdir(exist_ok=True)
        return {"name": name, "status": "done"}

    assert _attempt(flaky, "task", "", str(tmp_path))["status"] == "done"
    assert calls == ["task", "task"]

    def broken(name, toml, sweep_dir):
        raise RuntimeError("always fails")

    row = _attempt(broken, "bad", "", str(tmp_path))
    assert row["status"] == "failed" and "always fails" in row["error"]
    assert finished_text(row) == f"failed twice: bad: {row['error']}"


@pytest.mark.parametrize(
    ("spec", "message"),
    [
        (SweepSpec(seeds=[0], faults=[["L7:missing"]]), "unknown leg 'L7'"),
        (SweepSpec(seeds=[0], faults=[["L2:gone"]]), "unknown fault 'gone'"),
        (SweepSpec(seeds=[]), "the sweep grid is empty"),
        (SweepSpec(seeds=[0], presets=["fast"]), "unknown preset 'fast'"),
    ],
)
def test_bad_sweep_specifications(spec, message):
    with pytest.raises(ValueError, match=message):
        spec.tasks()


def test_summary_table_has_a_row_a_configuration(local_sweep):
    from hexagait.viz.text import summary_table

    _, rows, _ = local_sweep
    table = summary_table(rows).splitlines()
    assert len(table) == 2 + 2
    assert table[2].startswith("| default-fuzzy-reduced-healthy | 2 |")
    assert table[3].startswith("| default-fuzzy-reduced-L2-missing | 2 |")


def test_a_task_stopped_with_a_checkpoint_continues_where_it_stopped(tmp_path):
    import os
    import signal

    from hexagait.experiments.sweep import run_task
    from hexagait.learning.trainer import Trainer, TrainingStoppedError

    name, config = SPEC.tasks()[0]
    trainer = Trainer.create(config, tmp_path / "sweep" / name)
    with pytest.raises(TrainingStoppedError):
        trainer.run(lambda progress: os.kill(os.getpid(), signal.SIGINT))
    stopped = (tmp_path / "sweep" / name / "metrics.csv").read_text().count("\n")
    row = run_task(name, config.to_toml(), str(tmp_path / "sweep"))
    assert row["iterations"] == 512 and stopped == 2  # header and the first evaluation
    Trainer.create(config, tmp_path / "whole").run()
    assert (tmp_path / "sweep" / name / "agent.npz").read_bytes() == (
        tmp_path / "whole" / "agent.npz"
    ).read_bytes()


def test_the_sweep_report_lists_every_configuration(local_sweep):
    from hexagait.viz.sweep_report import write_sweep_report

    out, rows, _ = local_sweep
    page = write_sweep_report(out).read_text()
    for configuration in {r["configuration"] for r in rows}:
        assert f"<td>{configuration}</td>" in page
        assert f"{configuration}: gait diagram" in page
    assert page.count("data:image/png;base64,") == 1 + 2  # the curves, a diagram each
    assert "| configuration | seeds |" in page  # the markdown table for docs/results.md


def test_an_epsilon_axis_names_its_runs_and_sets_a_constant_rate_where_the_preset_has_one():
    spec = SweepSpec.from_text("0", presets=["paper", "default"], epsilons=[None, 0.05, 0.4])
    tasks = dict(spec.tasks())
    paper = tasks["paper-fuzzy-full-healthy-eps0.05-seed0"]
    assert (
        paper.learning.epsilon_start == paper.learning.epsilon_end == 0.05
    )  # the paper's is constant
    default = tasks["default-fuzzy-reduced-healthy-eps0.4-seed0"]
    assert default.learning.epsilon_start == 0.4 and default.learning.epsilon_end == 0.0  # decays
    assert "paper-fuzzy-full-healthy-seed0" in tasks  # the preset's own rate: today's name
    assert len(tasks) == 6
    with pytest.raises(ValueError, match="exploration rate is in"):
        SweepSpec.from_text("0", epsilons=[1.5])


def test_rows_count_the_explored_pairs(local_sweep):
    _, rows, _ = local_sweep
    for row in rows:
        assert 0 < int(row["explored_pairs"]) <= 729 * 729
        assert row["epsilon"] == 0.2


def test_a_terrain_axis_puts_each_run_on_its_ground_and_names_it():
    spec = SweepSpec.from_text("0,1", terrains=["flat", "rough:0.6:100"])
    tasks = dict(spec.tasks())
    assert tasks["default-fuzzy-reduced-healthy-seed0"].scenario.terrain.flat  # today's name
    rough = tasks["default-fuzzy-reduced-healthy-rough-0.6-100-seed1"]
    assert str(rough.scenario.terrain) == "rough:0.6:100"
    assert len(tasks) == 4
    with pytest.raises(ValueError, match="unknown terrain"):
        SweepSpec.from_text("0", terrains=["lava:1"])


def test_neighbour_optimism_is_set_on_every_run_and_named():
    spec = SweepSpec.from_text("0", spaces=["full"], overrides={"neighbour_optimism": 0.5})
    (name, config), *rest = spec.tasks()
    assert not rest and config.learning.neighbour_optimism == 0.5
    assert name == "default-fuzzy-full-healthy-nb0.5-seed0"


def test_a_domain_randomised_planned_sweep_names_its_runs_apart_from_nominal_ones():
    spec = SweepSpec.from_text(
        "0", faults=["L3:missing"], overrides={"randomize_physics": True, "planner": "search"}
    )
    (name, config), *rest = spec.tasks()
    assert not rest and config.curriculum.randomize_physics and config.planner.kind == "search"
    assert name == "default-fuzzy-reduced-L3-missing-dr-search-seed0"


def test_the_sweep_report_reads_the_search_beside_a_configuration(tmp_path):
    import json

    from hexagait.viz.sweep_report import _search_best

    walked = {"speed_ratio": 1.883, "walked": {"heading_drift_deg": 2.6}}
    saved = {"reward": "fuzzy", "best_by": {"forward": None, "reward": walked}}
    (tmp_path / "default-fuzzy-full-healthy.optimum.json").write_text(json.dumps(saved))
    assert _search_best(tmp_path, "default-fuzzy-full-healthy") == "1.883 (+2.6 deg)"
    (tmp_path / "old.optimum.json").write_text(json.dumps({"reward": walked}))  # before best_by
    assert _search_best(tmp_path, "old") == "1.883 (+2.6 deg)"
