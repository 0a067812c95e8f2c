import json
import os
import re
import shutil
import subprocess

import matplotlib.image
import pytest

from hexagait.analysis.evaluate import evaluate_run
from hexagait.learning.config import preset_config
from hexagait.learning.trainer import Trainer
from hexagait.sim.playback import Playback
from hexagait.viz.figures import tripod_label
from hexagait.viz.report import FIGURES, write_report

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
HEADLESS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking"]


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    run = tmp_path_factory.mktemp("report") / "run"
    config = preset_config(
        "default",
        robots=8,
        iterations=2048,
        eval_every=256,
        checkpoint_every=512,
        eval_transitions=8,
    )
    Trainer.create(config, run).run()
    evaluate_run(run, transitions=24, starts=2)
    write_report(run)
    return run


def test_evaluation_has_the_gait_analysis(run):
    evaluation = json.loads((run / "evaluation.json").read_text())
    learned = evaluation["learned"]
    for key in (
        "distance_m",
        "speed_m_s",
        "heading_drift_deg",
        "sideways_drift_m",
        "mean_tilt_deg",
        "max_tilt_deg",
        "falls",
        "cycle",
    ):
        assert key in learned
    assert evaluation["tripod"]["gait"]["gait_class"] == "tripod"
    assert evaluation["tripod"]["gait"]["duty_factor"] == [0.5] * 6
    assert len(evaluation["from_random_stable_states"]) == 2
    assert evaluation["speed_ratio"] == pytest.approx(
        learned["speed_m_s"] / evaluation["tripod"]["speed_m_s"]
    )


@pytest.mark.parametrize("name", [name for name, _ in FIGURES])
def test_each_figure_is_drawn_with_labelled_axes(run, name):
    pixels = matplotlib.image.imread(run / "figures" / f"{name}.png")
    assert pixels.std() > 0.02, f"{name} looks blank"
    svg = (run / "figures" / f"{name}.svg").read_text()
    labels = {
        "reward_surface": ["forward (m)", "tilt (deg)", "reward"],
        "q_table": ["state index", "target state index", "visits"],
        "trajectory": ["x (m)", "y (m)"],
        "gait_diagram": ["time (s)", "leg"],
        "learning_curve": ["iterations", "speed (m/s)", "mean reward"],
        "cycle_footprints": ["x (m)", "y (m)"],
        "foot_slip": ["slide while loaded (mm a cycle)", "R3", "scripted tripod"],
    }[name]
    for label in labels:
        assert label in svg, f"{name}: no {label!r}"


def test_report_is_self_contained(run):
    page = (run / "report.html").read_text()
    assert page.count("data:image/png;base64,") == len(FIGURES)
    assert not re.search(r"""src=['"](?!data:)""", page)  # nothing loaded from elsewhere
    assert "150,000" in page and "Key numbers" in page


@pytest.mark.skipif(CHROMIUM is None and not os.environ.get("CI"), reason="needs Debian's chromium")
def test_report_renders_in_headless_chromium_with_every_image(run):
    assert CHROMIUM is not None, "CI installs chromium (.ci/run)"
    url = (run / "report.html").resolve().as_uri()
    profile = run / "chromium-profile"
    common = [CHROMIUM, *HEADLESS, f"--user-data-dir={profile}", "--virtual-time-budget=5000"]
    dom = subprocess.run([*common, "--dump-dom", url], capture_output=True, text=True, timeout=120)
    assert 'data-images="loaded"' in dom.stdout, dom.stderr[-2000:]
    shot = run / "report.png"
    subprocess.run(
        [*common, f"--screenshot={shot}", "--window-size=1200,2400", url],
        capture_output=True,
        timeout=120,
        check=True,
    )
    assert shot.stat().st_size > 10_000


def test_report_names_the_broken_legs_and_the_healthy_reference(run, tmp_path):
    html_text = (run / "report.html").read_text()
    assert re.search(r"broken legs</th><td>none<", html_text)
    faulted = tmp_path / "faulted"
    shutil.copytree(run, faulted)
    evaluation = json.loads((faulted / "evaluation.json").read_text())
    evaluation["faults"] = ["L2:missing"]
    (faulted / "evaluation.json").write_text(json.dumps(evaluation))
    page = write_report(faulted).read_text()
    assert re.search(r"broken legs</th><td>L2:missing<", page)
    assert "the tripod walked on the healthy robot" in page
    assert tripod_label(evaluation) == "scripted tripod, healthy robot"


def test_the_report_plays_the_video_beside_it_or_inside_it(run):
    import base64

    (run / "walk.mp4").write_bytes(b"not really an mp4, but bytes")
    try:
        page = write_report(run).read_text()
        assert "<video" in page and "src='walk.mp4'" in page
        inside = write_report(run, embed_video=True).read_text()
        encoded = base64.b64encode(b"not really an mp4, but bytes").decode()
        assert f"src='data:video/mp4;base64,{encoded}'" in inside
    finally:
        (run / "walk.mp4").unlink()
    assert "No video yet" in write_report(run).read_text()


def test_the_evaluation_and_report_play_the_cycle_back_at_servo_speed(run):
    evaluation = json.loads((run / "evaluation.json").read_text())
    played = evaluation["playback"]
    if not evaluation["learned"]["cycle"]:
        assert played is None
        return
    assert played["servo_margin"] == Playback().servo_margin
    assert played["transition_s"] < evaluation["transition_s"]
    # Open loop, the tripod's cycle commanded (sensed without a settle, a foot may read
    # otherwise now and then, so the sensed cycle need not class as a tripod).
    commanded = played["tripod"]["trajectory"]["commanded"]
    assert commanded[:8] == 2 * ["BLBLBL", "BFBFBF", "LBLBLB", "FBFBFB"]
    assert played["tripod"]["speed_m_s"] > 2 * evaluation["tripod"]["speed_m_s"]
    assert played["tripod"]["stride_efficiency"] > 0.9
    page = (run / "report.html").read_text()
    assert "Played back at servo speed" in page and "hexagait render RUN --playback" in page


def test_the_report_says_what_the_planner_kept_why_and_what_it_expects_under_drawn_physics():
    from hexagait.viz.report import _plan_text

    plan = {
        "chosen": "search, fastest straight",
        "planning_transitions": 77125,
        "learned_iterations": 50048,
        "candidates": [
            {"name": "learned", "straight": False},
            {"name": "search, fastest straight", "straight": True},
        ],
    }
    kept = (
        "kept search, fastest straight: the fastest straight walk from s0 (1 of 2 walk "
        "straight) (77,125 transitions simulated after 50,048 learned)"
    )
    assert _plan_text(None) == "none" and _plan_text(plan) == kept
    framed = plan | {"chosen": "learned, free frame", "sim": {"state": "commanded"}}
    assert _plan_text(framed).startswith("kept learned, free frame (sim: state commanded): the")
    plan["candidates"][1]["expected_speed_m_s"] = 0.0234
    assert _plan_text(plan).endswith("learned); 0.0234 m/s expected under drawn physics")


def test_the_figures_are_written_as_one_unit_keeping_a_users_files(run, monkeypatch):
    from hexagait.outputs import check_belongs
    from hexagait.viz import report

    figures = run / "figures"
    (figures / "notes.txt").write_text("mine")
    report.make_figures(run)
    before = {p.name: p.read_bytes() for p in figures.iterdir()}
    assert before["notes.txt"] == b"mine" and "figures.json" in before

    def broken(*args, **kwargs):
        raise ValueError("the foot-slip figure cannot be drawn")

    monkeypatch.setattr(report, "plot_foot_slip", broken)
    with pytest.raises(ValueError, match="cannot be drawn"):
        report.make_figures(run)  # the PNGs were drawn anew before it failed ...
    assert {p.name: p.read_bytes() for p in figures.iterdir()} == before  # ... none landed
    for name in before:
        if name != "figures.json":
            check_belongs(figures / name, "figures.json")
    assert sorted(p.name for p in run.iterdir() if p.name.startswith(".figures")) == []
