"""The ``hexagait`` command line."""

from __future__ import annotations

import csv
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer
from rich.console import Console
from rich.table import Table

from hexagait import states as st

if TYPE_CHECKING:
    from hexagait.learning.trainer import Progress as TrainProgress
    from hexagait.learning.trainer import Trainer
    from hexagait.reward import CrispReward, FuzzyReward
from hexagait.robot.geometry import DEFAULT_GEOMETRY

app = typer.Typer(
    add_completion=False,
    no_args_is_help=True,
    help="Learn and analyse six-legged walking gaits: MuJoCo physics, Q-learning, fuzzy rewards.",
)
console = Console()
err_console = Console(stderr=True)

USAGE_ERROR = 2

FaultOption = Annotated[
    list[str] | None,
    typer.Option(help="A broken leg, LEG:stuck|weak[:F]|missing (repeatable)."),
]


@contextmanager
def user_errors() -> Iterator[None]:
    """Turn a bad input or unwritable path into one sentence on stderr and exit code 2."""
    try:
        yield
    except (ValueError, OSError) as exc:
        message = (
            str(exc)
            if isinstance(exc, ValueError)
            else f"cannot use {exc.filename}: {exc.strerror}"
        )
        err_console.print(f"[bold red]error:[/] {message}", highlight=False, soft_wrap=True)
        raise typer.Exit(USAGE_ERROR) from None


@app.command()
def model(
    out: Annotated[Path, typer.Option(help="Folder for hexapod.xml and scene.xml.")],
) -> None:
    """Write the MuJoCo model (robot and scene) that stock MuJoCo opens."""
    from hexagait.robot.mjcf import load_model, write_model

    with user_errors():
        scene = write_model(out)
    mj = load_model()
    g = DEFAULT_GEOMETRY
    console.print(f"wrote {scene.parent / 'hexapod.xml'} and {scene}")
    console.print(
        f"{mj.nu} position actuators, {mj.nsensor} foot touch sensors, "
        f"{g.total_mass_kg:.2f} kg, timestep {mj.opt.timestep * 1e3:g} ms"
    )
    console.print(f"view it: python -m mujoco.viewer --mjcf={scene}")


def _format_margin(margin_m: float) -> str:
    return "no support" if margin_m == float("-inf") else f"{margin_m * 1e3:.1f} mm"


@app.command()
def states(
    state: Annotated[
        str | None, typer.Argument(help="A state: index 0..728 or six letters of L, F, B.")
    ] = None,
    all_states: Annotated[bool, typer.Option("--all", help="Every state.")] = False,
    as_csv: Annotated[bool, typer.Option("--csv", help="CSV on stdout.")] = False,
) -> None:
    """Show a state's legs, stance set and static stability margin, or the whole table."""
    with user_errors():
        if all_states == (state is not None):
            raise ValueError("give either a state or --all")
        indices = range(st.N_STATES) if all_states else [st.parse_state(state or "")]
        rows = [st.state_info(i) for i in indices]
    if as_csv:
        writer = csv.writer(sys.stdout, lineterminator="\n")
        writer.writerow(["index", "legs", *st.LEGS, "n_stance", "stance", "stability_margin_m"])
        for row in rows:
            leg_names = [s.name for s in st.decode(row.index)]
            stance = " ".join(row.stance)
            writer.writerow(
                [row.index, row.legs, *leg_names, len(row.stance), stance, row.stability_margin_m]
            )
        return
    if not all_states:
        row = rows[0]
        legs = "  ".join(
            f"{leg} {s.name}" for leg, s in zip(st.LEGS, st.decode(row.index), strict=True)
        )
        console.print(f"state {row.index}  {row.legs}\n  {legs}")
        console.print(f"  stance: {' '.join(row.stance) or '-'} ({len(row.stance)} legs)")
        console.print(f"  static stability margin: {_format_margin(row.stability_margin_m)}")
        return
    table = Table("state", "legs", "stance legs", "margin", title="L lifted, F front, B back")
    for row in rows:
        table.add_row(
            str(row.index), row.legs, str(len(row.stance)), _format_margin(row.stability_margin_m)
        )
    console.print(table)


@app.command()
def stand(
    min_margin_m: Annotated[
        float, typer.Option(help="Check the states whose stability margin exceeds this.")
    ] = 0.01,
    duration_s: Annotated[float, typer.Option(help="Simulated time to hold each pose.")] = 2.0,
) -> None:
    """Hold every stable state's pose in MuJoCo and report whether the robot stands."""
    import mujoco
    import numpy as np

    from hexagait.robot.mjcf import load_model
    from hexagait.sim.hold import hold_state

    with user_errors():
        if duration_s <= 0:
            raise ValueError(f"--duration-s must be positive, got {duration_s}")
    mj = load_model()
    data = mujoco.MjData(mj)
    g = DEFAULT_GEOMETRY
    chosen = np.flatnonzero(st.stability_margins() > min_margin_m)
    standing = 0
    worst_tilt_deg = worst_sag_m = 0.0
    start = time.perf_counter()
    with console.status(f"holding {len(chosen)} states for {duration_s:g} s each"):
        for s in chosen:
            held = hold_state(mj, data, int(s), duration_s)
            sag_m = abs(held.height_m - g.body_height_m)
            worst_tilt_deg, worst_sag_m = (
                max(worst_tilt_deg, held.tilt_deg),
                max(worst_sag_m, sag_m),
            )
            standing += held.tilt_deg < 2.0 and sag_m < 0.005
    elapsed = time.perf_counter() - start
    steps = len(chosen) * round(duration_s / mj.opt.timestep)
    console.print(
        f"{standing} of {len(chosen)} states with margin > {min_margin_m * 1e3:g} mm stand "
        f"(tilt < 2 deg, height within 5 mm); worst tilt {worst_tilt_deg:.2f} deg, "
        f"worst sag {worst_sag_m * 1e3:.2f} mm; {steps / elapsed:,.0f} mj_step/s"
    )


@app.command()
def gait(
    name: Annotated[str, typer.Argument(help="tripod, tetrapod or wave.")] = "tripod",
    cycles: Annotated[int, typer.Option(help="Gait cycles to walk.")] = 20,
    reverse: Annotated[bool, typer.Option(help="Walk the cycle backwards.")] = False,
    as_json: Annotated[bool, typer.Option("--json", help="JSON on stdout.")] = False,
    fault: FaultOption = None,
) -> None:
    """Walk a scripted reference gait in the environment and report how it went."""
    import json

    from hexagait.env import HexapodGaitEnv
    from hexagait.gaits import GAITS, run_gait

    with user_errors():
        if name not in GAITS:
            raise ValueError(f"unknown gait {name!r}; one of {', '.join(GAITS)}")
        if cycles < 1:
            raise ValueError(f"--cycles must be at least 1, got {cycles}")
        env = HexapodGaitEnv(faults=fault or None)
        with console.status(f"walking {cycles} {name} cycles"):
            summary = run_gait(env, name, cycles, reverse)
        env.close()
    if as_json:
        print(json.dumps(summary.as_dict(), indent=2))
        return
    console.print(
        f"{summary.gait}: {summary.cycles} cycles, {summary.transitions} transitions\n"
        f"  distance {summary.distance_m:+.3f} m along x, speed {summary.speed_m_s:+.4f} m/s, "
        f"{summary.body_lengths_per_cycle:+.3f} body lengths a cycle\n"
        f"  stride efficiency {summary.stride_efficiency:.3f}, heading drift "
        f"{summary.heading_drift_deg:+.2f} deg, sideways drift {summary.sideways_drift_m:+.3f} m\n"
        f"  max tilt {summary.max_tilt_deg:.2f} deg, falls {summary.falls}, "
        f"sensed != commanded {summary.sensed_mismatches} times"
    )


reward_app = typer.Typer(no_args_is_help=True, help="Inspect reward rule bases.")
app.add_typer(reward_app, name="reward")

RulesOption = Annotated[
    str | None,
    typer.Option("--rules", help="Rule file (.toml), or fuzzy (default), straight or crisp."),
]


def _load_rules(rules: str | None) -> FuzzyReward | CrispReward:
    from hexagait.reward import load_rules

    return load_rules(rules or "fuzzy")


def _assignments(pairs: list[str], option: str) -> dict[str, float]:
    values = {}
    for pair in pairs:
        name, sep, text = pair.partition("=")
        try:
            if not sep:
                raise ValueError
            values[name.strip()] = float(text)
        except ValueError:
            raise ValueError(f"{option} takes NAME=NUMBER, got {pair!r}") from None
    return values


@reward_app.command("surface")
def reward_surface_command(
    out: Annotated[Path, typer.Option(help="Figure file (.png, .svg or .pdf).")],
    rules: RulesOption = None,
    fix: Annotated[
        list[str] | None, typer.Option(help="Hold an input: NAME=VALUE (repeatable); default 0.")
    ] = None,
    x: Annotated[str, typer.Option(help="Input on the x axis.")] = "forward",
    y: Annotated[str, typer.Option(help="Input on the y axis.")] = "tilt",
    points: Annotated[int, typer.Option(help="Grid points per axis.")] = 61,
    csv_path: Annotated[
        Path | None, typer.Option("--csv", help="Also write the grid as CSV.")
    ] = None,
) -> None:
    """Draw the reward over two inputs (forward x tilt: the paper's Fig. 4)."""
    from hexagait.atomic import atomic_write_text
    from hexagait.reward.surface import reward_surface
    from hexagait.viz.reward_surface import plot_reward_surface

    with user_errors():
        if points < 2:
            raise ValueError(f"--points must be at least 2, got {points}")
        if out.suffix.lower() not in (".png", ".svg", ".pdf"):
            raise ValueError(f"--out must end in .png, .svg or .pdf, got {out.name}")
        evaluator = _load_rules(rules)
        surface = reward_surface(evaluator, x, y, _assignments(fix or [], "--fix"), points)
        out.parent.mkdir(parents=True, exist_ok=True)
        plot_reward_surface(surface, out)
        if csv_path is not None:
            lines = [f"{x},{y},reward"]
            for i, y_value in enumerate(surface.y):
                for j, x_value in enumerate(surface.x):
                    lines.append(f"{x_value!r},{y_value!r},{surface.values[i, j]!r}")
            atomic_write_text(csv_path, "\n".join(lines) + "\n")
    console.print(f"wrote {out}" + (f" and {csv_path}" if csv_path else ""))
    console.print(
        f"reward from {surface.values.min():+.3f} to {surface.values.max():+.3f}; "
        f"held: {', '.join(f'{k}={v:g}' for k, v in surface.fixed.items()) or 'nothing'}"
    )


@reward_app.command("eval")
def reward_eval_command(
    values: Annotated[list[str], typer.Argument(help="Inputs NAME=VALUE; unnamed inputs are 0.")],
    rules: RulesOption = None,
) -> None:
    """Evaluate the reward of one set of inputs and show which rules fired."""
    import numpy as np

    with user_errors():
        evaluator = _load_rules(rules)
        given = _assignments(values, "an input")
        unknown = set(given) - set(evaluator.input_names)
        if unknown:
            raise ValueError(
                f"unknown input {', '.join(sorted(unknown))}; "
                f"inputs are {', '.join(evaluator.input_names)}"
            )
        inputs = {name: np.array([given.get(name, 0.0)]) for name in evaluator.input_names}
        shown = ", ".join(f"{k}={float(v[0]):g}" for k, v in inputs.items())
        if evaluator.kind == "fuzzy":
            result = evaluator.evaluate_detailed(inputs)
            console.print(f"reward {result.value[0]:+.6f}  ({shown})")
            if result.no_fire[0]:
                console.print("no rule fired: the rule base's no-fire value")
            for rule, strength in zip(evaluator.rules, result.firing[:, 0], strict=True):
                if strength > 0:
                    console.print(f"  {strength:.3f}  {rule.text}")
        else:
            console.print(f"reward {evaluator.evaluate(inputs)[0]:+.6f}  ({shown}, crisp)")


@app.command()
def train(
    out: Annotated[Path | None, typer.Option(help="Run directory to create.")] = None,
    preset: Annotated[str, typer.Option(help="paper or default.")] = "default",
    config: Annotated[
        Path | None, typer.Option("--config", help="TOML with [train] / [sim] settings.")
    ] = None,
    iterations: Annotated[int | None, typer.Option(help="Iteration budget.")] = None,
    robots: Annotated[int | None, typer.Option(help="Robots sharing the table.")] = None,
    space: Annotated[str | None, typer.Option(help="full, stable or reduced.")] = None,
    reward: Annotated[
        str | None, typer.Option(help="fuzzy, straight, crisp or a rule file.")
    ] = None,
    epsilon: Annotated[float | None, typer.Option(help="(Starting) exploration rate.")] = None,
    alpha: Annotated[float | None, typer.Option(help="Learning rate, (0, 1].")] = None,
    gamma: Annotated[float | None, typer.Option(help="Discount, [0, 1).")] = None,
    seed: Annotated[int | None, typer.Option(help="Random seed.")] = None,
    fault: FaultOption = None,
    resume: Annotated[
        Path | None, typer.Option(help="Continue this run from its last checkpoint.")
    ] = None,
    force: Annotated[bool, typer.Option(help="Replace a run already in --out.")] = False,
) -> None:
    """Train the Q-learning agent; writes config.toml, metrics.csv and agent.npz."""
    from hexagait.learning.config import TrainConfig, preset_config
    from hexagait.learning.trainer import Trainer

    with user_errors():
        if resume is not None:
            others = [config, robots, space, reward, epsilon, alpha, gamma, seed, out, fault]
            if any(v is not None for v in others):
                raise ValueError(
                    "--resume continues a run with its own config.toml; "
                    "only --iterations may change"
                )
            trainer = Trainer.resume(resume, iterations)
            run_dir = resume
        else:
            if out is None:
                raise ValueError("give --out DIR for the new run (or --resume RUN)")
            settings: dict[str, object] = {}
            if config is not None:
                loaded = TrainConfig.load(config)
                settings = {k: v for k, v in loaded.__dict__.items() if k != "preset"}
            chosen = preset_config(preset, **settings)
            overrides = {
                "iterations": iterations,
                "robots": robots,
                "space": space,
                "reward": reward,
                "alpha": alpha,
                "gamma": gamma,
                "seed": seed,
                "faults": tuple(fault) if fault else None,
            }
            if epsilon is not None:
                overrides["epsilon_start"] = epsilon
                if chosen.epsilon_decay_iterations == 0:
                    overrides["epsilon_end"] = epsilon
            chosen = TrainConfig(
                **{**chosen.__dict__, **{k: v for k, v in overrides.items() if v is not None}}
            )
            if force:
                for name in (
                    "agent.npz",
                    "metrics.csv",
                    "config.toml",
                    "evaluation.json",
                    "report.html",
                ):
                    (out / name).unlink(missing_ok=True)
            trainer = Trainer.create(chosen, out)
            run_dir = out
    _run_training(trainer, run_dir)


def _run_training(trainer: Trainer, run_dir: Path) -> None:
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    from hexagait.analysis.compare import compare_with_tripod
    from hexagait.learning.trainer import cycle_text, greedy_policy

    config = trainer.config
    started_at = trainer.agent.iteration
    began = time.perf_counter()
    columns = (
        TextColumn("[bold]training"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn(
            "{task.fields[rate]:>6} it/s  eps {task.fields[eps]}  reward {task.fields[reward]}"
        ),
        TextColumn("greedy {task.fields[speed]} m/s"),
        TimeElapsedColumn(),
    )
    with Progress(*columns, console=console) as bar:
        task = bar.add_task(
            "train",
            total=config.iterations,
            completed=started_at,
            rate="-",
            eps="-",
            reward="-",
            speed="-",
        )

        def report(p: TrainProgress) -> None:
            rate = (p.iteration - started_at) / max(time.perf_counter() - began, 1e-9)
            bar.update(
                task,
                completed=p.iteration,
                rate=f"{rate:,.0f}",
                eps=f"{p.epsilon:.3f}",
                reward=f"{p.mean_reward:+.3f}",
                speed=f"{p.greedy_speed_m_s:.4f}",
            )

        try:
            result = trainer.run(report)
        except KeyboardInterrupt:
            console.print(
                f"interrupted; the last checkpoint is in {run_dir / 'agent.npz'}: "
                f"hexagait train --resume {run_dir}"
            )
            raise typer.Exit(130) from None
        bar.update(task, completed=result.iterations)
    comparison = compare_with_tripod(trainer.evaluator, greedy_policy(result.agent, config.seed))
    converged = (
        f"converged at {result.converged_at:,}"
        if result.converged_at is not None
        else "not converged"
    )
    console.print(
        f"{result.iterations:,} iterations in {result.wall_s:.1f} s ({converged}); "
        f"greedy cycle {cycle_text(result.greedy_cycle) or '-'}"
    )
    learned, tripod = comparison.learned, comparison.tripod
    console.print(
        f"from s0, {learned.transitions} transitions: learned {learned.speed_m_s:.4f} m/s, "
        f"scripted tripod {tripod.speed_m_s:.4f} m/s, ratio {comparison.speed_ratio:.3f}; "
        f"heading drift {learned.heading_drift_deg:+.2f} deg, falls {learned.falls}, "
        f"body contacts after standing {learned.body_contacts_after_standing}"
    )
    console.print(f"run: {run_dir}")


@app.command()
def evaluate(
    run: Annotated[Path, typer.Argument(help="A training run directory.")],
    transitions: Annotated[int, typer.Option(help="Transitions of each walk.")] = 120,
    starts: Annotated[int, typer.Option(help="Also walk from this many random stable states.")] = 0,
) -> None:
    """Walk the learned greedy policy and the scripted tripod from s0; write evaluation.json."""
    from hexagait.analysis.evaluate import EVALUATION_FILE, evaluate_run

    with user_errors():
        result = evaluate_run(run, transitions, starts)
    learned, tripod = result["learned"], result["tripod"]
    gait = learned.get("gait", {})
    console.print(
        f"learned: {learned['speed_m_s']:.4f} m/s, {learned['distance_m']:+.3f} m in "
        f"{learned['transitions']} transitions, "
        f"heading drift {learned['heading_drift_deg']:+.2f} deg, falls {learned['falls']}; "
        f"gait {gait.get('gait_class', '-')}: {result['learned_cycle_text'] or '-'}"
    )
    console.print(
        f"tripod:  {tripod['speed_m_s']:.4f} m/s; "
        f"learned / tripod speed {result['speed_ratio']:.3f}"
    )
    for other in result["from_random_stable_states"]:
        console.print(
            f"  from {other['start']}: {other['speed_m_s']:.4f} m/s, falls {other['falls']}, "
            f"cycle {'>'.join(other['cycle']) or '-'}"
        )
    console.print(f"wrote {Path(run) / EVALUATION_FILE}")


@app.command()
def report(run: Annotated[Path, typer.Argument(help="A training run directory.")]) -> None:
    """Write the run's figures (PNG, SVG) and a self-contained report.html."""
    import json

    from hexagait.viz.report import write_report

    with user_errors():
        with console.status("figures and report"):
            page = write_report(run)
        evaluation = json.loads((Path(run) / "evaluation.json").read_text(encoding="utf-8"))
    learned = evaluation["learned"]
    console.print(f"report: {page} (figures in {Path(run) / 'figures'})")
    console.print(
        f"learned / tripod speed {evaluation['speed_ratio']:.3f}; "
        f"learned {learned['speed_m_s']:.4f} m/s, gait "
        f"{learned.get('gait', {}).get('gait_class', '-')}; "
        f"{evaluation['iterations']:,} training iterations"
    )


@app.command()
def render(
    run: Annotated[Path, typer.Argument(help="A training run directory.")],
    out: Annotated[Path, typer.Option(help="Video file, .mp4 or .gif.")] = Path("walk.mp4"),
    seconds: Annotated[float, typer.Option(help="Length of the video.")] = 12.0,
    fps: Annotated[int, typer.Option(help="Frames per second.")] = 25,
) -> None:
    """Render the learned gait from s0 with MuJoCo's offscreen renderer."""
    from hexagait.analysis.evaluate import load_agent
    from hexagait.learning.trainer import greedy_policy
    from hexagait.sim.simulator import TransitionSimulator
    from hexagait.viz.video import render_policy

    with user_errors():
        agent, config = load_agent(run)
        try:
            with console.status(f"rendering {seconds:g} s"):
                frames = render_policy(
                    TransitionSimulator(1, config.sim),
                    greedy_policy(agent, config.seed),
                    out,
                    seconds,
                    fps,
                )
        except RuntimeError as exc:
            raise ValueError(str(exc)) from None
    console.print(f"wrote {out}: {frames} frames at {fps} fps")


@app.command()
def optimum(
    space: Annotated[str, typer.Option(help="full, stable or reduced.")] = "reduced",
    reward: Annotated[str, typer.Option(help="fuzzy, straight, crisp or a rule file.")] = "fuzzy",
    fault: FaultOption = None,
    fault_aware: Annotated[
        bool, typer.Option(help="Keep missing legs LIFTED, so the rules count only real legs.")
    ] = False,
    max_tilt_deg: Annotated[
        float | None, typer.Option(help="Leave out transitions that tilt the body more.")
    ] = None,
    repeats: Annotated[int, typer.Option(help="Cycles walked on the dynamic model.")] = 20,
    out: Annotated[Path | None, typer.Option(help="Write the result as JSON here.")] = None,
) -> None:
    """Search a space for its fastest and its most rewarded gait cycle (a ceiling for learning)."""
    import json

    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TimeElapsedColumn

    from hexagait.analysis import optimum as opt
    from hexagait.atomic import atomic_write_text

    with user_errors():
        if repeats < 1:
            raise ValueError(f"--repeats must be at least 1, got {repeats}")
        if max_tilt_deg is not None and not max_tilt_deg >= 0.0:
            raise ValueError(f"--max-tilt-deg must be a non-negative angle, got {max_tilt_deg}")
        tilt = float("inf") if max_tilt_deg is None else max_tilt_deg
        faults = fault or None
        began = time.perf_counter()
        with Progress(
            "[bold]simulating transitions",
            BarColumn(),
            MofNCompleteColumn(),
            TimeElapsedColumn(),
            console=console,
        ) as bar:
            task = bar.add_task("graph", total=None)
            graph = opt.transition_graph(
                space,
                reward,
                faults,
                fault_aware=fault_aware,
                progress=lambda done, total: bar.update(task, completed=done, total=total),
            )
        console.print(
            f"{graph.edges:,} transitions from {len(graph.nodes)} states in "
            f"{time.perf_counter() - began:.1f} s"
        )
        tripod = opt.healthy_tripod(repeats=repeats)
        result: dict[str, object] = {
            "space": space,
            "reward": reward,
            "faults": list(fault or []),
            "fault_aware": fault_aware,
            "max_tilt_deg": max_tilt_deg,
            "transitions_simulated": graph.edges,
            "healthy_tripod_speed_m_s": tripod.speed_m_s,
        }
        for weight in opt.WEIGHTS:
            cycle = opt.best_cycle(graph, weight, tilt)
            if cycle is None:
                console.print(f"{weight}: no safe cycle")
                result[weight] = None
                continue
            walked = opt.walk_cycle(cycle, faults, repeats=repeats)
            record = opt.cycle_record(cycle, walked, tripod)
            result[weight] = record
            console.print(
                f"best by {weight} ({record['length']} transitions): "
                f"{'>'.join(record['cycle'])}\n"
                f"  from rest {cycle.speed_m_s:.4f} m/s, mean reward {cycle.mean_reward:+.3f}; "
                f"walked {repeats} cycles: {walked.speed_m_s:.4f} m/s = "
                f"{record['speed_ratio']:.3f} of the healthy tripod, heading drift "
                f"{walked.heading_drift_deg:+.2f} deg, max tilt {walked.max_tilt_deg:.1f} deg, "
                f"falls {walked.falls}"
            )
        if out is not None:
            atomic_write_text(out, json.dumps(result, indent=2) + "\n")
            console.print(f"wrote {out}")


def _csv_list(text: str, option: str) -> list[str]:
    items = [item.strip() for item in text.split(",") if item.strip()]
    if not items:
        raise ValueError(f"{option} needs at least one value")
    return items


@app.command()
def sweep(
    out: Annotated[Path, typer.Option(help="Folder of the sweep (one run directory a task).")],
    seeds: Annotated[
        str, typer.Option(help="Comma-separated seeds, e.g. 0,1,2,3,4.")
    ] = "0,1,2,3,4",
    preset: Annotated[list[str] | None, typer.Option(help="A preset (repeatable).")] = None,
    fault: Annotated[
        list[str] | None,
        typer.Option(help="A fault set: none, or LEG:KIND[,LEG:KIND] (repeatable)."),
    ] = None,
    reward: Annotated[
        list[str] | None, typer.Option(help="fuzzy, straight, crisp or a file (repeatable).")
    ] = None,
    space: Annotated[
        list[str] | None, typer.Option(help="A space (repeatable); default: the preset's.")
    ] = None,
    iterations: Annotated[int | None, typer.Option(help="Iteration budget of every run.")] = None,
    robots: Annotated[int | None, typer.Option(help="Robots of every run.")] = None,
    backend: Annotated[str, typer.Option(help="local (process pool) or ray.")] = "local",
    address: Annotated[str | None, typer.Option(help="Ray cluster address (ray backend).")] = None,
    workers: Annotated[
        int | None, typer.Option(help="Local processes; default: half the cores.")
    ] = None,
) -> None:
    """Train and evaluate a grid of runs in parallel; write sweep.csv and sweep.png."""
    from hexagait.experiments.sweep import SWEEP_FILE, SweepSpec, run_sweep, summary_table

    with user_errors():
        try:
            seed_list = [int(s) for s in _csv_list(seeds, "--seeds")]
        except ValueError as exc:
            raise ValueError(f"--seeds takes integers separated by commas ({exc})") from None
        fault_sets = [
            [] if f.strip() == "none" else _csv_list(f, "--fault") for f in (fault or ["none"])
        ]
        overrides = {k: v for k, v in {"iterations": iterations, "robots": robots}.items() if v}
        spec = SweepSpec(
            seeds=seed_list,
            presets=preset or ["default"],
            faults=fault_sets,
            rewards=reward or ["fuzzy"],
            spaces=space or [None],
            overrides=overrides,
        )
        spec.tasks()  # check the whole grid before anything runs
        with console.status("sweeping"):
            rows, ran = run_sweep(spec, out, backend, workers, address)
    console.print(summary_table(rows), markup=False, highlight=False, soft_wrap=True)
    failed = [r for r in rows if r["status"] != "done"]
    console.print(
        f"{len(rows)} runs ({ran} run now, {len(rows) - ran} finished before); "
        f"results in {out / SWEEP_FILE}"
    )
    for row in failed:
        console.print(f"[red]failed twice:[/] {row['name']}: {row['error']}", highlight=False)
    if failed:
        raise typer.Exit(1)


def main() -> None:
    """Entry point of the ``hexagait`` console script."""
    app(prog_name="hexagait")
