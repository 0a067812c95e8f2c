"""The ``hexagait`` commands that study many walks or runs: robustness, terrain, the gait
library, paths, adaptation, the search and sweeps."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from hexagait.cli_io import console, opt, say, user_errors
from hexagait.cli_options import (
    CommandOption,
    FaultOption,
    MarginOption,
    PlaybackOption,
    RewardOption,
    RunArgument,
    playback_of,
    with_settings,
)
from hexagait.facts import ADAPT_BELIEF
from hexagait.scenario import Physics, Scenario

if TYPE_CHECKING:
    from hexagait.experiments.sweep import SweepSpec
    from hexagait.recovery.adapt import Adaptation

app = typer.Typer()
"""This module's commands, which ``hexagait.cli`` adds to the command line."""


@app.command()
def robustness(
    runs: Annotated[list[Path] | None, typer.Argument(help="Runs whose gaits to test.")] = None,
    variations: Annotated[int, opt("Physics variations drawn.")] = 200,
    seed: Annotated[int, opt("Seed of the draws.")] = 0,
    transitions: Annotated[int, opt("Transitions of each walk from s0.")] = 120,
    out: Annotated[Path, opt("Folder for robustness.json and robustness.png.")] = Path(
        "robustness"
    ),
) -> None:
    """Walk the scripted tripod and each run's gait under many physics variations."""
    from hexagait.analysis import robustness as rb
    from hexagait.viz import text
    from hexagait.viz.robustness import plot_robustness

    with user_errors("variations", "transitions"), console.status("walking the variations"):
        gaits = [rb.scripted_gait(), *(rb.gait_of_run(run) for run in runs or [])]
        result = rb.robustness(gaits, variations, seed, transitions)
        out.mkdir(parents=True, exist_ok=True)
        rb.save_robustness(result, out / "robustness.json")
        plot_robustness(result, out / "robustness.png")
    for line in text.describe_robustness(result):
        say(line)
    say(f"wrote {out / 'robustness.json'} and {out / 'robustness.png'}")


@app.command()
def terrain(
    runs: Annotated[list[Path] | None, typer.Argument(help="Runs whose gaits to walk.")] = None,
    gait: Annotated[
        list[str] | None, opt("Scripted gaits to walk beside them (default: tripod, wave).")
    ] = None,
    kind: Annotated[
        list[str] | None, opt("Kinds of ground (default: every kind but flat).")
    ] = None,
    levels: Annotated[str, opt("Comma-separated difficulties in [0, 1].")] = "0.2,0.4,0.6,0.8,1",
    seeds: Annotated[int, opt("Draws of each kind at each level.")] = 20,
    transitions: Annotated[int, opt("Transitions of each walk from s0.")] = 120,
    playback: Annotated[
        bool, opt("Also walk each scripted gait played back at servo speed.", "--playback")
    ] = False,
    servo_margin: MarginOption = None,
    footholds: Annotated[
        str, opt("Footholds of the scripted gaits, comma-separated: fixed, chosen, masked.")
    ] = "fixed",
    out: Annotated[Path, opt("Folder for terrain.json, terrain.md and terrain.png.")] = Path(
        "terrain"
    ),
) -> None:
    """Walk scripted gaits and each run's gait over every kind of ground, level by level."""
    from hexagait.analysis import terrain as tr
    from hexagait.viz.progress import counting_bar
    from hexagait.viz.terrain import write_terrain_study

    with user_errors("seeds", "transitions", "levels", "servo_margin", "footholds"):
        kinds, difficulties, ways = tr.study_grid(kind, levels, footholds)
        played = playback_of(servo_margin) if playback else None
        gaits = tr.study_gaits(gait or ["tripod", "wave"], ways, played, runs or [])
        with counting_bar(console, "walking the terrains") as progress:
            result = tr.terrain_table(gaits, kinds, difficulties, seeds, transitions, progress)
        table, written = write_terrain_study(result, out)
    say(table)
    say(f"wrote {', '.join(str(p) for p in written[:-1])} and {written[-1]}")


@app.command()
def library(
    out: Annotated[Path, opt("Folder for a run a gait and library.json.")] = Path("library"),
    preset: Annotated[str, opt("paper or default (default).")] = "default",
    seed: Annotated[int, opt("Random seed.")] = 0,
    iterations: Annotated[int | None, opt("Iteration budget of each gait.")] = None,
    command: Annotated[
        list[str] | None, opt("Only these library commands (forward, left, turn-left, ...).")
    ] = None,
    force: Annotated[bool, opt("Replace runs already in the library's folders.")] = False,
) -> None:
    """Learn the gait library: forward, backward, crab, diagonals, turns and arcs; mirror
    images and reversals start from the gait they are a symmetry of."""
    from hexagait.robot.command import COMMAND_NAMES
    from hexagait.steering import library as lib
    from hexagait.viz import text
    from hexagait.viz.progress import counting_bar
    from hexagait.viz.steering import plot_library

    rows: list[dict] = []
    names = tuple(command) if command else COMMAND_NAMES
    with user_errors():
        lib.check_library(out, names, force)  # before the bar: a refusal is its sentence alone
    with user_errors("seed", "iterations"), counting_bar(console, "gaits learned") as progress:

        def show(row: dict) -> None:
            rows.append(row)
            say(text.describe_row(row, rows[0]["speed_m_s"]))
            progress(len(rows), len(names))

        progress(0, len(names))
        done = lib.train_library(out, preset, seed, iterations, names, show, force)
        plot_library(lib.library_tracks(out, done), out / "library.png")
    say(f"{len(done)} gaits; wrote {out / lib.LIBRARY_FILE} and {out / 'library.png'}")


@app.command()
def follow(
    path: Annotated[
        str,
        typer.Argument(
            help="square, figure-eight, or a CSV of x,y waypoints in metres, one a row (a header "
            "line allowed), in the frame the robot starts in: at the origin, heading +x."
        ),
    ],
    library_dir: Annotated[
        Path | None,
        opt("A gait library (hexagait library); the scripted tripod without.", "--library"),
    ] = None,
    max_transitions: Annotated[int, opt("Give up after this many transitions.")] = 600,
    out: Annotated[Path, opt("Folder for path.json, path.png and the video.")] = Path("follow"),
    playback: PlaybackOption = False,
    servo_margin: MarginOption = None,
    video: Annotated[bool, opt("Also write OUT/path.mp4 (needs offscreen GL).")] = False,
) -> None:
    """Walk a path closed loop: the robot aims ahead on the path, holding its heading."""
    from hexagait.steering.library import library_gaits
    from hexagait.viz import text
    from hexagait.viz.steering import walk_path

    with user_errors("max_transitions", "servo_margin"), console.status(f"walking {path}"):
        gaits = library_gaits(library_dir) if library_dir is not None else None
        try:
            walk, written = walk_path(
                path,
                out,
                gaits,
                max_transitions,
                playback_of(servo_margin) if playback else None,
                video,
            )
        except RuntimeError as exc:  # no GL: the message says what to install
            raise ValueError(str(exc)) from None
    say(text.describe_path_walk(walk))
    say(f"wrote {' and '.join(str(p) for p in written)}")


@app.command()
def adapt(
    run: RunArgument,
    fault: Annotated[
        list[str], opt("The leg that fails: LEG:KIND, or LEG:missing,LEG:missing (repeatable).")
    ],
    seeds: Annotated[str, opt("Comma-separated seeds of the unknown physics.")] = "0",
    budget: Annotated[int, opt("Transitions the damaged robot may walk.")] = 300,
    physics: Annotated[
        str | None,
        opt(
            "The damaged robot's true physics, e.g. friction=0.5,latency_s=0.03 (default: "
            "drawn by each seed from what the robot believes possible: "
            + ", ".join(f"{k} {lo:g}..{hi:g}" for k, (lo, hi) in ADAPT_BELIEF.items())
            + ")."
        ),
    ] = None,
    out: Annotated[Path, opt("Folder for a JSON a fault and seed, adapt.json, adapt.png.")] = Path(
        "adapt"
    ),
    workers: Annotated[int | None, opt("Local processes; default half the cores.")] = None,
) -> None:
    """A healthy run's robot loses a leg: it diagnoses the fault and identifies its physics
    on its onboard model, plans a gait there and walks it, within a budget; beside it,
    learning from scratch."""
    import json

    from hexagait import fields
    from hexagait.atomic import atomic_write_text
    from hexagait.pool import default_workers
    from hexagait.viz.adapt import plot_adaptation

    with user_errors("budget", "seeds", "physics", "workers"):
        if workers is not None:
            fields.check_count("workers", workers, 256, "processes on this machine")
        seed_list = fields.seed_list(seeds, most=100)
        true_physics = None if physics is None else Physics.parse(physics)
        for one in fault:  # every fault checked before anything runs
            Scenario.build(one)
        out.mkdir(parents=True, exist_ok=True)
        study = (run, fault, seed_list, budget, out, true_physics, workers or default_workers())
        rows = _adaptation_study(*study)
        atomic_write_text(out / "adapt.json", json.dumps(rows, indent=1))
        plot_adaptation(rows, out / "adapt.png")
    say(f"wrote {out / 'adapt.json'} and {out / 'adapt.png'}")


def _adaptation_study(
    run: Path,
    faults: list[str],
    seeds: list[int],
    budget: int,
    out: Path,
    physics: Physics | None,
    workers: int,
) -> list[dict]:
    """The study under a bar, each robot told as it ends; a stop signal says where the
    robots that ended are and exits with its code."""
    from hexagait.pool import PoolStoppedError
    from hexagait.recovery.adapt import adaptation_study
    from hexagait.viz.progress import counting_bar
    from hexagait.viz.text import describe_adaptation

    total, ended = len(faults) * len(seeds), []
    with counting_bar(console, "robots adapted") as progress:

        def show(adaptation: Adaptation, scratch: list[tuple[int, float]]) -> None:
            say("\n".join(describe_adaptation(adaptation, scratch)))
            ended.append(adaptation)
            progress(len(ended), total)

        progress(0, total)
        try:
            return adaptation_study(run, faults, seeds, budget, out, show, physics, workers)
        except PoolStoppedError as stopped:
            say(f"adaptation {stopped}; the robots that ended are in {out}")
            raise typer.Exit(128 + stopped.signum) from None


@app.command()
def optimum(
    space: Annotated[str, opt("full, stable or reduced.")] = "reduced",
    reward: RewardOption = "fuzzy",
    fault: FaultOption = None,
    fault_aware: Annotated[bool, opt("Keep missing legs LIFTED: rules count real legs.")] = False,
    max_tilt_deg: Annotated[float | None, opt("Leave out transitions tilting more.")] = None,
    repeats: Annotated[int, opt("Cycles walked on the dynamic model.")] = 20,
    command: CommandOption = None,
    out: Annotated[Path | None, opt("Write the result as JSON here.")] = None,
) -> None:
    """Search a space for its fastest, most rewarded and fastest straight gait cycle (a
    ceiling for learning)."""
    from hexagait.analysis.optimum import SearchQuery
    from hexagait.viz import text
    from hexagait.viz.progress import run_search

    with user_errors("repeats", "max_tilt_deg", "command"):
        scenario = Scenario.build(fault, command=command)
        query = SearchQuery(space, reward, scenario, fault_aware, max_tilt_deg, repeats)
        result = run_search(console, query)
        for line in text.describe_search(result):
            say(line)
        if out is not None:
            result.save(out)
            say(f"wrote {out}")


SWEEP_SETTINGS = (
    "iterations",
    "robots",
    "kalman",
    "randomize_physics",
    "neighbour_optimism",
    "planner",
)
"""The settings a sweep gives every one of its runs (``train``'s options of the same names)."""


@app.command()
@with_settings(SWEEP_SETTINGS, every_run=True)
def sweep(
    out: Annotated[Path, opt("Folder of the sweep (one run directory a task).")],
    seeds: Annotated[str, opt("Comma-separated seeds, e.g. 0,1,2,3,4.")] = "0,1,2,3,4",
    preset: Annotated[list[str] | None, opt("A preset (repeatable).")] = None,
    fault: Annotated[list[str] | None, opt("none, or LEG:KIND[,LEG:KIND] (repeatable).")] = None,
    reward: Annotated[list[str] | None, opt("A reward (repeatable); default the preset's.")] = None,
    space: Annotated[list[str] | None, opt("A space (repeatable); default the preset's.")] = None,
    epsilon: Annotated[
        list[float] | None, opt("An exploration rate (repeatable); default the preset's.")
    ] = None,
    terrain: Annotated[
        list[str] | None, opt("Ground, flat or KIND:DIFFICULTY[:SEED] (repeatable).")
    ] = None,
    backend: Annotated[str, opt("local (process pool) or ray.")] = "local",
    address: Annotated[str | None, opt("Ray cluster address (ray backend).")] = None,
    workers: Annotated[int | None, opt("Local processes; default half the cores.")] = None,
    **settings: object,
) -> None:
    """Train and evaluate a grid of runs in parallel; write sweep.csv and sweep.png."""
    from hexagait.experiments import sweep as sw
    from hexagait.viz import text

    with user_errors("seeds", "fault", "epsilon", "terrain"):
        grid = [preset or ["default"], fault or ["none"], reward or [None], space or [None]]
        spec = sw.SweepSpec.from_text(
            seeds,
            *grid,
            overrides=settings,
            epsilons=epsilon or [None],
            terrains=terrain or ["flat"],
        )
        spec.tasks()  # check the whole grid before anything runs
        rows, ran = _swept(spec, out, backend, workers, address)
    say(text.summary_table(rows))
    say(f"{len(rows)} runs ({ran} run now, {len(rows) - ran} before); see {out / sw.SWEEP_FILE}")
    failed = [r for r in rows if r["status"] != "done"]
    for row in failed:
        say(text.finished_text(row))
    if failed:
        raise typer.Exit(1)


def _swept(
    spec: SweepSpec, out: Path, backend: str, workers: int | None, address: str | None
) -> tuple[list[dict[str, object]], int]:
    """Run the sweep under a bar, a line a run as it ends, and draw its figure: its rows and
    the runs run now. A stop signal leaves every run's checkpoint to go on from."""
    from hexagait.experiments import sweep as sw
    from hexagait.pool import PoolStoppedError
    from hexagait.viz import text
    from hexagait.viz.progress import counting_bar
    from hexagait.viz.sweep import plot_sweep

    with counting_bar(console, "runs ended") as progress:

        def on_finished(row: dict[str, object], ended: int, total: int) -> None:
            say(text.finished_text(row))
            progress(ended, total)

        try:
            rows, ran = sw.run_sweep(spec, out, backend, workers, address, on_finished=on_finished)
        except PoolStoppedError as stopped:
            say(f"sweep {stopped}; its runs saved checkpoints: run the same command to go on")
            raise typer.Exit(128 + stopped.signum) from None
    if any(r["status"] == "done" for r in rows):
        plot_sweep(rows, out / sw.SWEEP_FIGURE)
    return rows, ran
