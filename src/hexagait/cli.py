"""The ``hexagait`` command line: each command parses, calls one library function, prints.

The commands that make and use a run are here; those about the robot itself
(``hexagait.cli_robot``) and the studies of many walks or runs
(``hexagait.cli_studies``) join them from their own modules.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from hexagait import cli_robot, cli_studies
from hexagait.cli_io import console, opt, say, user_errors
from hexagait.cli_options import (
    SETTINGS,
    CommandOption,
    ConfigOption,
    FaultOption,
    ForceOption,
    MarginOption,
    PhysicsOption,
    RunArgument,
    RunOrSweep,
    TerrainOption,
    playback_of,
    with_settings,
)
from hexagait.scenario import Scenario

if TYPE_CHECKING:
    from hexagait.learning.trainer import Progress, Trainer
    from hexagait.pipeline import RunResult

app = typer.Typer(
    add_completion=False,
    no_args_is_help=True,
    rich_markup_mode=None,  # help texts show [train] and [[rules]] as written
    help="Learn and analyse six-legged walking gaits: MuJoCo physics, Q-learning, fuzzy rewards.",
)


@app.command()
@with_settings()
def train(
    out: Annotated[Path | None, opt("Run directory to create.")] = None,
    preset: Annotated[str | None, opt("paper, default (default) or free.")] = None,
    config: ConfigOption = None,
    fault: FaultOption = None,
    physics: PhysicsOption = None,
    command: CommandOption = None,
    terrain: TerrainOption = None,
    resume: Annotated[Path | None, opt("Continue this run from its last checkpoint.")] = None,
    force: Annotated[bool, opt("Replace a run already in --out.")] = False,
    sets: Annotated[
        list[str] | None,
        opt(
            "Any key of a --config file's tables, as sim.move_s=0.25 or "
            "planner.physics_draws=32 (repeatable).",
            "--set",
        ),
    ] = None,
    **settings: object,
) -> None:
    """Train the Q-learning agent; writes config.toml, metrics.csv and agent.npz."""
    options = {k: v for k, v in locals().items() if k not in ("out", "resume", "force", "settings")}
    from hexagait import pipeline
    from hexagait.learning.config import TrainConfig

    with user_errors(*SETTINGS, "epsilon_start=epsilon", "physics", "command", "terrain"):
        if resume is not None:
            return _resume(resume, options | settings)
        if out is None:
            raise ValueError("give --out DIR for the new run (or --resume RUN)")
        chosen = TrainConfig.resolve(
            preset, config, fault, physics, command, terrain=terrain, sets=sets or (), **settings
        )
    existing = "replace" if force else "refuse"
    _run_training(
        lambda: pipeline.run(chosen, out, existing=existing, watch=_watch, stage=console.status),
        out,
    )


def _resume(run: Path, options: dict[str, object]) -> None:
    """Continue ``run``; refused where any option but ``--iterations`` is given, since a
    resume continues a run as it was."""
    from hexagait import pipeline

    given = [k for k, v in options.items() if k != "iterations" and v is not None]
    if given:
        named = ", ".join("--" + {"sets": "set"}.get(k, k).replace("_", "-") for k in given)
        raise ValueError(f"--resume continues a run; only --iterations may change (given: {named})")
    iterations = options["iterations"]
    _run_training(
        lambda: pipeline.resume(run, iterations, watch=_watch, stage=console.status),  # type: ignore[arg-type]
        run,
    )


@contextmanager
def _watch(trainer: Trainer) -> Iterator[Callable[[Progress], None]]:
    """The notes a run starts with (a writer that died, other software), then its bar."""
    from hexagait.viz.progress import training_bar

    if trainer.lock is not None and trainer.lock.stale_pid:
        say(f"note: the last process writing {trainer.path} (pid {trainer.lock.stale_pid}) died")
    differences = trainer.run_dir.version_differences()
    if differences:  # a resume under other software
        say(
            f"note: {trainer.path} was not started under this software "
            f"({', '.join(differences)}); it goes on under this machine's, so it will not "
            "repeat an uninterrupted run bit for bit"
        )
    with training_bar(console, trainer) as on_progress:
        yield on_progress


def _run_training(start: Callable[[], RunResult], where: Path) -> None:
    """Run the pipeline and say what it did; a stop signal leaves a checkpoint to resume."""
    from hexagait.learning.trainer import TrainingStoppedError
    from hexagait.viz import text
    from hexagait.viz.text import plan_text

    try:
        with user_errors():
            result = start()
    except TrainingStoppedError as stopped:
        if stopped.kept is not None:  # --force stopped before the new run's first checkpoint
            say(f"{stopped}, before the new run's first checkpoint: {stopped.kept} is as it was")
        else:
            say(f"{stopped}; checkpoint saved, continue: hexagait train --resume {where}")
        raise typer.Exit(128 + stopped.signum) from None
    if result.training is not None:
        say(text.describe_training(result.training))
    if result.plan is not None:
        say(plan_text(result.plan))
    say(f"run: {result.path}; against the scripted tripod: hexagait evaluate {result.path}")


@app.command()
def evaluate(
    run: RunArgument,
    transitions: Annotated[int, opt("Transitions of each walk.")] = 120,
    starts: Annotated[int, opt("Also walk from this many random stable states.")] = 0,
) -> None:
    """Walk the learned greedy policy and the scripted tripod from s0; write evaluation.json."""
    from hexagait.analysis.evaluate import evaluate_run
    from hexagait.learning.rundir import RunDir
    from hexagait.viz.text import describe_evaluation

    with user_errors("transitions", "starts"):
        evaluation = evaluate_run(run, transitions, starts)
    for line in describe_evaluation(evaluation):
        say(line)
    say(f"wrote {RunDir(run).evaluation_path}")


@app.command()
def report(
    run: RunOrSweep, embed_video: Annotated[bool, opt("Put walk.mp4 inside the page.")] = False
) -> None:
    """Write a run's figures (PNG, SVG) and a self-contained report.html, or a sweep's page."""
    from hexagait.experiments.sweep import SWEEP_FILE
    from hexagait.learning.rundir import RunDir
    from hexagait.steering.library import LIBRARY_FILE
    from hexagait.viz.library_report import write_library_report
    from hexagait.viz.report import write_report
    from hexagait.viz.sweep_report import write_sweep_report
    from hexagait.viz.text import describe_evaluation

    if (run / SWEEP_FILE).is_file():
        with user_errors(), console.status("the sweep's report"):
            say(f"sweep report: {write_sweep_report(run)}")
        return
    if (run / LIBRARY_FILE).is_file():
        with user_errors(), console.status("the library's report (walking its paths)"):
            say(f"library report: {write_library_report(run)}")
        return
    with user_errors(), console.status("figures and report"):
        page = write_report(run, embed_video)
    lines = describe_evaluation(RunDir(run).load_evaluation())[:2]
    say("\n".join([f"report: {page} (figures in {RunDir(run).figures_dir})", *lines]))


@app.command()
def render(
    run: RunArgument,
    out: Annotated[Path | None, opt("Video file, .mp4 or .gif; default RUN/walk.mp4.")] = None,
    seconds: Annotated[float, opt("Length of the video.")] = 12.0,
    fps: Annotated[int, opt("Frames per second.")] = 25,
    playback: Annotated[
        bool, opt("The learned cycle at servo speed from standing; default RUN/playback.mp4.")
    ] = False,
    servo_margin: MarginOption = None,
) -> None:
    """Render the learned gait from s0 with MuJoCo's offscreen renderer."""
    from hexagait.viz.video import render_run

    with user_errors("seconds", "servo_margin"), console.status(f"rendering {seconds:g} s"):
        try:
            played = playback_of(servo_margin) if playback else None
            frames, out = render_run(run, out, seconds, fps, played)
        except RuntimeError as exc:  # no GL: the message says what to install
            raise ValueError(str(exc)) from None
    say(f"wrote {out}: {frames} frames at {fps} fps")


@app.command()
def view(
    run: RunArgument,
    transitions: Annotated[int | None, opt("Stop after this many (default: when closed).")] = None,
) -> None:
    """Watch the learned gait live in MuJoCo's viewer, from s0 and then cycling."""
    from hexagait.viz.viewer import view_run

    with user_errors("transitions"):
        say(f"walked {view_run(run, transitions)} transitions")
    # MuJoCo's viewer (GLFW on GLX) can crash in the interpreter's teardown under
    # Xvfb; the walk is over and nothing is left to write, so leave at once.
    sys.stdout.flush()
    os._exit(0)


@app.command()
def export(
    run: RunArgument,
    out: Annotated[Path | None, opt("Folder for the files; default RUN/export.")] = None,
    rate: Annotated[float, opt("Frames per second of the CSV and YAML.")] = 50.0,
    cycles: Annotated[int, opt("Gait cycles after the stand-up.")] = 10,
    calibration: Annotated[Path | None, opt("Servo calibration (.toml); default PhantomX.")] = None,
    clip: Annotated[
        bool, opt("Clip frames beyond a limit (each is listed) instead of refusing.")
    ] = False,
    playback: Annotated[
        bool, opt("The cycle at servo speed, after a stand-up at the paper's pace.")
    ] = False,
    servo_margin: MarginOption = None,
    force: ForceOption = False,
) -> None:
    """Write the learned gait as servo trajectories (CSV, ROS 2 YAML, ArbotiX poses), checked."""
    from hexagait.hardware.export import export_run
    from hexagait.viz.text import describe_export

    with (
        user_errors("rate", "cycles", "servo_margin"),
        console.status("checking and writing the gait"),
    ):
        played = playback_of(servo_margin) if playback else None
        summary = export_run(run, out, rate, cycles, calibration, clip, played, force)
    for line in describe_export(summary):
        say(line)


@app.command()
def replay(
    trajectory: Annotated[Path, typer.Argument(help="An exported gait.csv or gait.yaml.")],
    calibration: Annotated[
        Path | None,
        opt("Servo calibration (.toml); default the export's beside the file, else PhantomX."),
    ] = None,
    from_angles: Annotated[bool, opt("Play the CSV's radians columns, not its ticks.")] = False,
    fault: FaultOption = None,
) -> None:
    """Play an exported trajectory on the dynamic model from s0, frame by frame at its rate."""
    from hexagait.hardware.export import replay_file
    from hexagait.viz.text import describe_replay

    with user_errors(), console.status(f"replaying {trajectory}"):
        replayed = replay_file(trajectory, calibration, Scenario.build(fault), from_angles)
    say(describe_replay(replayed))


app.add_typer(cli_robot.app)
app.add_typer(cli_studies.app)


def main() -> None:
    """Entry point of the ``hexagait`` console script: MuJoCo's offscreen backend chosen
    before anything imports it, then the command."""
    from hexagait.glbackend import choose_gl_backend
    from hexagait.pool import search_on_every_core

    choose_gl_backend()
    search_on_every_core()
    app(prog_name="hexagait")
