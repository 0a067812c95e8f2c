"""The ``hexagait`` commands about the robot itself: its model, states, stance, scripted
gaits and reward rules."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Annotated

import typer

from hexagait import states as st
from hexagait.cli_io import console, opt, say, user_errors
from hexagait.cli_options import (
    CommandOption,
    FaultOption,
    ForceOption,
    MarginOption,
    PhysicsOption,
    PlaybackOption,
    RulesOption,
    TerrainOption,
    playback_of,
)
from hexagait.scenario import Scenario

app = typer.Typer()
"""This module's commands, which ``hexagait.cli`` adds to the command line."""


@app.command()
def model(
    out: Annotated[Path, opt("Folder for hexapod.xml, scene.xml, hexapod.urdf.")],
    terrain: TerrainOption = None,
    force: ForceOption = False,
) -> None:
    """Write the MuJoCo model (robot and scene) that stock MuJoCo opens, and a URDF for ROS."""
    from hexagait.robot.geometry import DEFAULT_GEOMETRY
    from hexagait.robot.mjcf import DEFAULT_TIMESTEP_S, write_model
    from hexagait.terrain import Terrain
    from hexagait.viz.text import describe_model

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
    from hexagait.viz import text

    with user_errors():
        if all_states == (state is not None):
            raise ValueError("give either a state or --all")
        indices = range(st.N_STATES) if all_states else [st.parse_state(state or "")]
    if as_csv:
        sys.stdout.write(st.states_csv(indices))
    elif all_states:
        say(text.states_table(indices))
    else:
        say(text.describe_state(indices[0]))


@app.command()
def stand(
    min_margin_m: Annotated[float, opt("Check the states whose margin exceeds this.")] = 0.01,
    duration_s: Annotated[float, opt("Simulated time to hold each pose.")] = 2.0,
    command: CommandOption = None,
) -> None:
    """Hold every stable state's pose in MuJoCo and report whether the robot stands."""
    from hexagait.sim.hold import stand_check
    from hexagait.viz import text

    with user_errors("duration_s", "command"), console.status("holding the stable states' poses"):
        walking = Scenario.build(command=command)
        check = stand_check(min_margin_m, duration_s, walking.geometry, walking.command)
    say(text.describe_stand_check(check))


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
    from hexagait.viz import text
    from hexagait.walk import walk_gait

    with (
        user_errors("cycles", "physics", "command", "terrain", "servo_margin"),
        console.status(f"walking {cycles} {name} cycles"),
    ):
        scenario = Scenario.build(fault, physics=physics, command=command, terrain=terrain)
        if playback:
            played = playback_of(servo_margin)
            env = HexapodGaitEnv(config=played.config(scenario), scenario=played.scenario(scenario))
        else:
            env = HexapodGaitEnv(scenario=scenario)
        walked = walk_gait(env, name, cycles, reverse)
        env.close()
    if as_json:
        print(json.dumps(walked.as_dict(), indent=2))
    else:
        say(text.describe_gait_walk(walked))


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
    from hexagait.viz import text
    from hexagait.viz.reward_surface import write_reward_surface

    with user_errors("points", "out", "fix"):
        held = parse_assignments(fix or [], "fix")
        surface = write_reward_surface(load_rules(rules), out, x, y, held, points, csv_path)
    wrote = f"wrote {out}" + (f" and {csv_path}" if csv_path else "")
    say(f"{wrote}\n{text.describe_reward_surface(surface)}")


@reward_app.command("eval")
def reward_eval_command(
    values: Annotated[list[str], typer.Argument(help="Inputs NAME=VALUE; unnamed inputs are 0.")],
    rules: RulesOption = "fuzzy",
) -> None:
    """Evaluate the reward of one set of inputs and show which rules fired."""
    from hexagait.reward import load_rules
    from hexagait.reward.explain import explain, parse_assignments
    from hexagait.viz import text

    with user_errors():
        explanation = explain(load_rules(rules), parse_assignments(values, "an input"))
        say(text.describe_explanation(explanation))
