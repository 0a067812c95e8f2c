"""The ``hexagait`` command line: each command parses, calls one library function, prints."""

from __future__ import annotations

import os
import sys
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from hexagait import states as st
from hexagait.cli_io import console, opt, say, user_errors
from hexagait.scenario import Scenario

if TYPE_CHECKING:
    from hexagait.learning.trainer import Progress, Trainer
    from hexagait.pipeline import RunResult
    from hexagait.sim.playback import Playback

app = typer.Typer(
    add_completion=False,
    no_args_is_help=True,
    rich_markup_mode=None,  # help texts show [train] and [[rules]] as written
    help="Learn and analyse six-legged walking gaits: MuJoCo physics, Q-learning, fuzzy rewards.",
)
FaultOption = Annotated[
    list[str] | None,
    opt("A broken leg: LEG:stuck[:L|F|B] (where found, or in that state), weak[:F], missing."),
]
PhysicsOption = Annotated[
    str | None,
    opt("Physics: friction=F,mass=M,strength=S,latency_s=L,sensor_noise_n=N,height_noise_m=H."),
]
TerrainOption = Annotated[
    str | None,
    opt(
        "Ground: flat, or KIND:DIFFICULTY[:SEED] with KIND rough, steps, slope, obstacles, "
        "gaps or stones and DIFFICULTY in [0, 1].",
        "--terrain",
    ),
]
CommandOption = Annotated[
    str | None,
    opt(
        "Walking command: a name (forward, left, turn-left, arc-right, ...), "
        "heading=DEG[,turn=T] or vx=..,vy=..,yaw=..; add ,trim=T to turn the footholds "
        "only (a drag's correction)",
        "--command",
    ),
]
PlaybackOption = Annotated[
    bool, opt("Play back at servo speed: swing arcs, no settle (hexagait.sim.playback).")
]
MarginOption = Annotated[
    float | None,
    opt("Playback: the largest joint's share of the AX-12A's no-load speed (default 0.6)."),
]
RunArgument = Annotated[Path, typer.Argument(help="A training run directory.")]
RunOrSweep = Annotated[
    Path, typer.Argument(help="A training run, a sweep's folder or a gait library.")
]
RewardOption = Annotated[
    str, typer.Option(help="fuzzy, straight, efficient, crisp, forward or a rule file.")
]
RulesOption = Annotated[
    str, opt("Rule file (.toml), or fuzzy (default), straight or crisp.", "--rules")
]


def _playback(servo_margin: float | None) -> Playback:
    """A playback at ``servo_margin`` (Playback's default when not given)."""
    from hexagait.sim.playback import Playback

    return Playback() if servo_margin is None else Playback(servo_margin)


@app.command()
def model(
    out: Annotated[Path, opt("Folder for hexapod.xml, scene.xml, hexapod.urdf.")],
    terrain: TerrainOption = None,
    force: Annotated[
        bool, opt("Write into an --out holding other files (those of the same names replaced).")
    ] = False,
) -> None:
    """Write the MuJoCo model (robot and scene) that stock MuJoCo opens, and a URDF for ROS."""
    from hexagait.robot.geometry import DEFAULT_GEOMETRY
    from hexagait.robot.mjcf import DEFAULT_TIMESTEP_S, describe_model, write_model
    from hexagait.terrain import Terrain

    with user_errors("terrain"):
        ground = Terrain.parse(terrain) if terrain is not None else None
        scene = write_model(out, DEFAULT_GEOMETRY, DEFAULT_TIMESTEP_S, ground, force)
    say(f"wrote {scene.parent / 'hexapod.xml'}, {scene}, {scene.parent / 'hexapod.urdf'}")
    say(describe_model())
    say(f"view it: python -m mujoco.viewer --mjcf={scene}")


@app.command()
def states(
    state: Annotated[str | None, typer.Argument(help="Index 0..728 or six of L, F, B.")] = None,
    all_states: Annotated[bool, opt("Every state.", "--all")] = False,
    as_csv: Annotated[bool, opt("CSV on stdout.", "--csv")] = False,
) -> None:
    """Show a state's legs, stance set and static stability margin, or the whole table."""
    with user_errors():
        if all_states == (state is not None):
            raise ValueError("give either a state or --all")
        indices = range(st.N_STATES) if all_states else [st.parse_state(state or "")]
    if as_csv:
        sys.stdout.write(st.states_csv(indices))
    elif all_states:
        say(st.states_table(indices))
    else:
        say(st.describe_state(indices[0]))


@app.command()
def stand(
    min_margin_m: Annotated[float, opt("Check the states whose margin exceeds this.")] = 0.01,
    duration_s: Annotated[float, opt("Simulated time to hold each pose.")] = 2.0,
    command: CommandOption = None,
) -> None:
    """Hold every stable state's pose in MuJoCo and report whether the robot stands."""
    from hexagait.sim.hold import stand_check

    with user_errors("duration_s", "command"), console.status("holding the stable states' poses"):
        walking = Scenario.build(command=command)
        check = stand_check(min_margin_m, duration_s, walking.geometry, walking.command)
    say(check.describe())


@app.command()
def gait(
    name: Annotated[str, typer.Argument(help="tripod, tetrapod or wave.")] = "tripod",
    cycles: Annotated[int, opt("Gait cycles to walk.")] = 20,
    reverse: Annotated[bool, opt("Walk the cycle backwards.")] = False,
    as_json: Annotated[bool, opt("JSON on stdout.", "--json")] = False,
    fault: FaultOption = None,
    physics: PhysicsOption = None,
    command: CommandOption = None,
    terrain: TerrainOption = None,
    playback: PlaybackOption = False,
    servo_margin: MarginOption = None,
) -> None:
    """Walk a scripted reference gait in the environment and report how it went."""
    import json

    from hexagait.env import HexapodGaitEnv
    from hexagait.walk import walk_gait

    with (
        user_errors("cycles", "physics", "command", "terrain", "servo_margin"),
        console.status(f"walking {cycles} {name} cycles"),
    ):
        scenario = Scenario.build(fault, physics=physics, command=command, terrain=terrain)
        if playback:
            played = _playback(servo_margin)
            env = HexapodGaitEnv(config=played.config(scenario), scenario=played.scenario(scenario))
        else:
            env = HexapodGaitEnv(scenario=scenario)
        walked = walk_gait(env, name, cycles, reverse)
        env.close()
    if as_json:
        print(json.dumps(walked.as_dict(), indent=2))
    else:
        say(walked.describe())


reward_app = typer.Typer(no_args_is_help=True, rich_markup_mode=None, help="Inspect rule bases.")
app.add_typer(reward_app, name="reward")


@reward_app.command("surface")
def reward_surface_command(
    out: Annotated[Path, opt("Figure file (.png, .svg or .pdf).")],
    rules: RulesOption = "fuzzy",
    fix: Annotated[list[str] | None, opt("Hold an input: NAME=VALUE (repeatable); else 0.")] = None,
    x: Annotated[str, opt("Input on the x axis.")] = "forward",
    y: Annotated[str, opt("Input on the y axis.")] = "tilt",
    points: Annotated[int, opt("Grid points per axis.")] = 61,
    csv_path: Annotated[Path | None, opt("Also write the grid as CSV.", "--csv")] = None,
) -> None:
    """Draw the reward over two inputs (forward x tilt: the paper's Fig. 4)."""
    from hexagait.reward import load_rules
    from hexagait.reward.explain import parse_assignments
    from hexagait.viz.reward_surface import write_reward_surface

    with user_errors("points", "out", "fix"):
        held = parse_assignments(fix or [], "fix")
        surface = write_reward_surface(load_rules(rules), out, x, y, held, points, csv_path)
    say(f"wrote {out}" + (f" and {csv_path}" if csv_path else "") + f"\n{surface.describe()}")


@reward_app.command("eval")
def reward_eval_command(
    values: Annotated[list[str], typer.Argument(help="Inputs NAME=VALUE; unnamed inputs are 0.")],
    rules: RulesOption = "fuzzy",
) -> None:
    """Evaluate the reward of one set of inputs and show which rules fired."""
    from hexagait.reward import load_rules
    from hexagait.reward.explain import explain, parse_assignments

    with user_errors():
        say(explain(load_rules(rules), parse_assignments(values, "an input")).describe())


@app.command()
def train(
    out: Annotated[Path | None, opt("Run directory to create.")] = None,
    preset: Annotated[str | None, opt("paper, default (default) or free.")] = None,
    config: Annotated[Path | None, opt("TOML with [train], [sim], [scenario] tables.")] = None,
    iterations: Annotated[int | None, opt("Iteration budget.")] = None,
    robots: Annotated[int | None, opt("Robots sharing the table.")] = None,
    space: Annotated[str | None, opt("full, stable or reduced.")] = None,
    reward: Annotated[str | None, opt("A reward kind or a rule file.")] = None,
    epsilon: Annotated[float | None, opt("(Starting) exploration rate.")] = None,
    alpha: Annotated[float | None, opt("Learning rate, (0, 1].")] = None,
    gamma: Annotated[float | None, opt("Discount, [0, 1).")] = None,
    seed: Annotated[int | None, opt("Random seed.")] = None,
    fault: FaultOption = None,
    physics: PhysicsOption = None,
    command: CommandOption = None,
    terrain: TerrainOption = None,
    randomize_physics: Annotated[
        bool | None,
        opt(
            "Draw each robot's physics anew every episode (and plan for drawn physics).",
            "--randomize-physics",
        ),
    ] = None,
    kalman: Annotated[
        bool | None, opt("Kalman-filtered Q-learning: a gain a pair instead of alpha.", "--kalman")
    ] = None,
    neighbour_optimism: Annotated[
        float | None,
        opt("Raise untried pairs next to a good one this far above the initial value (0: off)."),
    ] = None,
    planner: Annotated[
        str | None,
        opt(
            "search: once learned, adopt the search's gait where it walks better; none: the "
            "learned gait as it is; default (the default preset's auto): search where a leg "
            "is broken."
        ),
    ] = None,
    warm_start: Annotated[
        Path | None, opt("Start from this run's Q table (flat ground first, then terrain).")
    ] = None,
    terrain_curriculum: Annotated[
        str | None,
        opt(
            "Kinds of ground (rough,gaps,... or all) each robot trains on, a tile and a "
            "level of its own, moving up as it walks (KINDS@D: held at difficulty D); "
            "--terrain is where it is evaluated."
        ),
    ] = None,
    resume: Annotated[Path | None, opt("Continue this run from its last checkpoint.")] = None,
    force: Annotated[bool, opt("Replace a run already in --out.")] = False,
    sets: Annotated[
        list[str] | None,
        opt("Any key of a --config file's tables, as sim.move_s=0.25 (repeatable).", "--set"),
    ] = None,
) -> None:
    """Train the Q-learning agent; writes config.toml, metrics.csv and agent.npz."""
    # Every option but these sets the new run's configuration, which a resume keeps.
    given = [k for k, v in locals().items() if k not in _RESUME_KEEPS and v is not None]
    from hexagait import pipeline
    from hexagait.learning.config import TrainConfig

    with user_errors(
        *("seed", "robots", "iterations", "alpha", "gamma", "epsilon_start=epsilon", "epsilon"),
        *("physics", "command", "terrain", "neighbour_optimism"),
    ):
        if resume is not None:
            if given:
                named = ", ".join("--" + {"sets": "set"}.get(k, k).replace("_", "-") for k in given)
                raise ValueError(
                    f"--resume continues a run; only --iterations may change (given: {named})"
                )
            _run_training(
                lambda: pipeline.resume(resume, iterations, watch=_watch, stage=console.status),
                resume,
            )
            return
        if out is None:
            raise ValueError("give --out DIR for the new run (or --resume RUN)")
        settings = {"iterations": iterations, "robots": robots, "space": space}
        settings |= {"reward": reward, "epsilon": epsilon, "alpha": alpha, "gamma": gamma}
        settings |= {"seed": seed, "randomize_physics": randomize_physics, "kalman": kalman}
        settings |= {"planner": planner, "neighbour_optimism": neighbour_optimism}
        settings |= {"warm_start": None if warm_start is None else str(warm_start)}
        settings |= {"terrain_curriculum": terrain_curriculum}
        chosen = TrainConfig.resolve(
            preset, config, fault, physics, command, terrain=terrain, sets=sets or (), **settings
        )
    existing = "replace" if force else "refuse"
    _run_training(
        lambda: pipeline.run(chosen, out, existing=existing, watch=_watch, stage=console.status),
        out,
    )


_RESUME_KEEPS = ("resume", "iterations", "force")
"""``train``'s parameters that a resume takes."""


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
    from hexagait.analysis.planner import plan_text
    from hexagait.learning.trainer import TrainingStoppedError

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
        say(result.training.describe())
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
    from hexagait.analysis.evaluate import describe_evaluation, evaluate_run
    from hexagait.learning.rundir import RunDir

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
    from hexagait.analysis.evaluate import describe_evaluation
    from hexagait.experiments.sweep import SWEEP_FILE
    from hexagait.learning.rundir import RunDir
    from hexagait.steering.library import LIBRARY_FILE
    from hexagait.viz.library_report import write_library_report
    from hexagait.viz.report import write_report
    from hexagait.viz.sweep_report import write_sweep_report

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
            played = _playback(servo_margin) if playback else None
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
    force: Annotated[
        bool, opt("Write into an --out holding other files (those of the same names replaced).")
    ] = False,
) -> None:
    """Write the learned gait as servo trajectories (CSV, ROS 2 YAML, ArbotiX poses), checked."""
    from hexagait.hardware.export import describe_export, export_run

    with (
        user_errors("rate", "cycles", "servo_margin"),
        console.status("checking and writing the gait"),
    ):
        played = _playback(servo_margin) if playback else None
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
    from hexagait.hardware.export import describe_replay, replay_file

    with user_errors(), console.status(f"replaying {trajectory}"):
        replayed = replay_file(trajectory, calibration, Scenario.build(fault), from_angles)
    say(describe_replay(replayed))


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
    from hexagait.viz.robustness import plot_robustness

    with user_errors("variations", "transitions"), console.status("walking the variations"):
        if transitions < 1:
            raise ValueError(f"transitions must be at least 1, got {transitions}")
        gaits = [rb.scripted_gait(), *(rb.gait_of_run(run) for run in runs or [])]
        result = rb.robustness(gaits, variations, seed, transitions)
        out.mkdir(parents=True, exist_ok=True)
        rb.save_robustness(result, out / "robustness.json")
        plot_robustness(result, out / "robustness.png")
    for line in rb.describe_robustness(result):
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
    from hexagait.analysis import robustness as rb
    from hexagait.analysis import terrain as tr
    from hexagait.atomic import atomic_write_text
    from hexagait.sim.config import FOOTHOLDS
    from hexagait.terrain import DRAWN_KINDS, Terrain
    from hexagait.viz.progress import counting_bar
    from hexagait.viz.terrain import plot_terrain_table

    with user_errors("seeds", "transitions", "levels", "servo_margin", "footholds"):
        if transitions < 1:
            raise ValueError(f"transitions must be at least 1, got {transitions}")
        kinds = tuple(kind or DRAWN_KINDS)
        unknown = [k for k in kinds if k not in DRAWN_KINDS]
        if unknown:
            raise ValueError(f"unknown kind of ground {unknown[0]!r}; flat is always walked")
        try:
            difficulties = tuple(float(v) for v in levels.split(","))
        except ValueError:
            raise ValueError(f"levels must be numbers in [0, 1], got {levels!r}") from None
        for difficulty in difficulties:  # before the bar, not at the first walk
            Terrain(kinds[0], difficulty)
        ways = [w.strip() for w in footholds.split(",") if w.strip()]
        unknown = [w for w in ways if w not in FOOTHOLDS]
        if unknown or not ways:
            raise ValueError(f"footholds are {', '.join(FOOTHOLDS)}, got {footholds!r}")
        gaits = [rb.scripted_gait(g, footholds=w) for g in gait or ["tripod", "wave"] for w in ways]
        if playback:
            played = _playback(servo_margin)
            gaits += [rb.played_gait(g, played) for g in gait or ["tripod", "wave"]]
        gaits += [rb.gait_of_run(run) for run in runs or []]
        with counting_bar(console, "walking the terrains") as progress:
            result = tr.terrain_table(gaits, kinds, difficulties, seeds, transitions, progress)
        out.mkdir(parents=True, exist_ok=True)
        tr.save_terrain_table(result, out / "terrain.json")
        table = "\n".join(tr.describe_terrain_table(result)) + "\n"
        atomic_write_text(out / "terrain.md", table)
        plot_terrain_table(result, out / "terrain.png")
    say(table)
    say(f"wrote {out / 'terrain.json'}, {out / 'terrain.md'} and {out / 'terrain.png'}")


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
    from hexagait.viz.progress import counting_bar
    from hexagait.viz.steering import plot_library

    rows: list[dict] = []
    names = tuple(command) if command else COMMAND_NAMES
    with user_errors():
        lib.check_library(out, names, force)  # before the bar: a refusal is its sentence alone
    with user_errors("seed", "iterations"), counting_bar(console, "gaits learned") as progress:

        def show(row: dict) -> None:
            rows.append(row)
            say(lib.describe_row(row, rows[0]["speed_m_s"]))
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
    from hexagait.viz.steering import walk_path

    with user_errors("max_transitions", "servo_margin"), console.status(f"walking {path}"):
        gaits = library_gaits(library_dir) if library_dir is not None else None
        try:
            walk, written = walk_path(
                path,
                out,
                gaits,
                max_transitions,
                _playback(servo_margin) if playback else None,
                video,
            )
        except RuntimeError as exc:  # no GL: the message says what to install
            raise ValueError(str(exc)) from None
    say(walk.describe())
    say(f"wrote {' and '.join(str(p) for p in written)}")


@app.command()
def adapt(
    run: RunArgument,
    fault: Annotated[list[str], opt("The leg that fails: LEG:KIND (repeatable).")],
    seeds: Annotated[str, opt("Comma-separated seeds of the unknown physics.")] = "0",
    budget: Annotated[int, opt("Transitions the damaged robot may walk.")] = 300,
    out: Annotated[Path, opt("Folder for a JSON a fault and seed, adapt.json, adapt.png.")] = Path(
        "adapt"
    ),
) -> None:
    """A healthy run's robot loses a leg: it diagnoses the fault on its onboard model, plans
    a gait there and walks it, within a budget; beside it, learning from scratch."""
    import json

    from hexagait import fields
    from hexagait.atomic import atomic_write_text
    from hexagait.recovery.adapt import adaptation_study, describe_adaptation
    from hexagait.viz.adapt import plot_adaptation

    with user_errors("budget", "seeds"):
        seed_list = fields.seed_list(seeds, most=100)
        for one in fault:  # every fault checked before anything runs
            Scenario.build([one])
        out.mkdir(parents=True, exist_ok=True)
        rows = adaptation_study(
            run,
            fault,
            seed_list,
            budget,
            out,
            on_result=lambda a, s: say("\n".join(describe_adaptation(a, s))),
        )
        atomic_write_text(out / "adapt.json", json.dumps(rows, indent=1))
        plot_adaptation(rows, out / "adapt.png")
    say(f"wrote {out / 'adapt.json'} and {out / 'adapt.png'}")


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
    from hexagait.viz.progress import run_search

    with user_errors("repeats", "max_tilt_deg", "command"):
        scenario = Scenario.build(fault, command=command)
        query = SearchQuery(space, reward, scenario, fault_aware, max_tilt_deg, repeats)
        result = run_search(console, query)
        for line in result.describe():
            say(line)
        if out is not None:
            result.save(out)
            say(f"wrote {out}")


@app.command()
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
    iterations: Annotated[int | None, opt("Iteration budget of every run.")] = None,
    robots: Annotated[int | None, opt("Robots of every run.")] = None,
    kalman: Annotated[bool, opt("Every run Kalman-filtered (train --kalman).")] = False,
    randomize_physics: Annotated[
        bool,
        opt("Every run domain-randomised (train --randomize-physics).", "--randomize-physics"),
    ] = False,
    neighbour_optimism: Annotated[
        float | None, opt("Every run's neighbour optimism (train --neighbour-optimism).")
    ] = None,
    planner: Annotated[str | None, opt("Every run planned (train --planner).")] = None,
    backend: Annotated[str, opt("local (process pool) or ray.")] = "local",
    address: Annotated[str | None, opt("Ray cluster address (ray backend).")] = None,
    workers: Annotated[int | None, opt("Local processes; default half the cores.")] = None,
) -> None:
    """Train and evaluate a grid of runs in parallel; write sweep.csv and sweep.png."""
    from hexagait.experiments import sweep as sw
    from hexagait.experiments.pool import PoolStoppedError
    from hexagait.viz.progress import counting_bar
    from hexagait.viz.sweep import plot_sweep

    with user_errors("seeds", "fault", "epsilon", "terrain"):
        overrides = {"iterations": iterations, "robots": robots, "kalman": kalman or None}
        overrides |= {"randomize_physics": randomize_physics or None}
        overrides |= {"planner": planner, "neighbour_optimism": neighbour_optimism}
        grid = [preset or ["default"], fault or ["none"], reward or [None], space or [None]]
        spec = sw.SweepSpec.from_text(
            seeds,
            *grid,
            overrides=overrides,
            epsilons=epsilon or [None],
            terrains=terrain or ["flat"],
        )
        spec.tasks()  # check the whole grid before anything runs
        with counting_bar(console, "runs ended") as progress:

            def on_finished(row: dict[str, object], ended: int, total: int) -> None:
                say(sw.finished_text(row))
                progress(ended, total)

            try:
                rows, ran = sw.run_sweep(
                    spec, out, backend, workers, address, on_finished=on_finished
                )
            except PoolStoppedError as stopped:
                say(f"sweep {stopped}; its runs saved checkpoints: run the same command to go on")
                raise typer.Exit(128 + stopped.signum) from None
        if any(r["status"] == "done" for r in rows):
            plot_sweep(rows, out / sw.SWEEP_FIGURE)
    say(sw.summary_table(rows))
    say(f"{len(rows)} runs ({ran} run now, {len(rows) - ran} before); see {out / sw.SWEEP_FILE}")
    failed = [r for r in rows if r["status"] != "done"]
    for row in failed:
        say(sw.finished_text(row))
    if failed:
        raise typer.Exit(1)


def main() -> None:
    """Entry point of the ``hexagait`` console script."""
    app(prog_name="hexagait")
