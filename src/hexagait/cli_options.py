"""The options that several ``hexagait`` commands share, each declared once."""

from __future__ import annotations

import inspect
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from hexagait.cli_io import opt

if TYPE_CHECKING:
    from hexagait.sim.playback import Playback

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
ConfigOption = Annotated[
    Path | None,
    opt(
        "TOML with [train], [learning], [curriculum], [evaluation], [planner], [sim] "
        "and [scenario] tables."
    ),
]
ForceOption = Annotated[
    bool, opt("Write into an --out holding other files (those of the same names replaced).")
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


SETTINGS: dict[str, tuple[type, str, *tuple[str, ...]]] = {
    "iterations": (int, "Iteration budget."),
    "robots": (int, "Robots sharing the table."),
    "space": (str, "full, stable or reduced."),
    "reward": (str, "A reward kind or a rule file."),
    "epsilon": (float, "(Starting) exploration rate."),
    "alpha": (float, "Learning rate, (0, 1]."),
    "gamma": (float, "Discount, [0, 1)."),
    "seed": (int, "Random seed."),
    "randomize_physics": (
        bool,
        "Draw each robot's physics anew every episode (and plan for drawn physics).",
        "--randomize-physics",
    ),
    "kalman": (bool, "Kalman-filtered Q-learning: a gain a pair instead of alpha.", "--kalman"),
    "neighbour_optimism": (
        float,
        "Raise untried pairs next to a good one this far above the initial value (0: off).",
    ),
    "planner": (
        str,
        "search: once learned, adopt the search's gait where it walks better; none: the "
        "learned gait as it is; default (the default preset's auto): search where a leg "
        "is broken.",
    ),
    "warm_start": (Path, "Start from this run's Q table (flat ground first, then terrain)."),
    "terrain_curriculum": (
        str,
        "Kinds of ground (rough,gaps,... or all) each robot trains on, a tile and a "
        "level of its own, moving up as it walks (KINDS@D: held at difficulty D); "
        "--terrain is where it is evaluated.",
    ),
}
"""The options that set one setting of a run's configuration (``TrainConfig.resolve``'s
overrides): type, help and flag names where they differ from the setting's."""


def with_settings(
    names: Sequence[str] = tuple(SETTINGS), every_run: bool = False
) -> Callable[[Callable[..., None]], Callable[..., None]]:
    """A command with an option for each of the :data:`SETTINGS` ``names``, passed in its
    ``**settings`` (None where not given), so that each setting's option is declared
    once; ``every_run``: a sweep's, whose help says it sets every run's."""

    def decorate(command: Callable[..., None]) -> Callable[..., None]:
        signature = inspect.signature(command)
        kept = [p for p in signature.parameters.values() if p.kind is not p.VAR_KEYWORD]
        added = []
        for name in names:
            kind, help_text, *flags = SETTINGS[name]
            help_text = f"Every run's: {help_text}" if every_run else help_text
            option = Annotated[kind | None, opt(help_text, *flags)]
            keyword = inspect.Parameter.KEYWORD_ONLY
            added.append(inspect.Parameter(name, keyword, default=None, annotation=option))
        command.__signature__ = signature.replace(  # type: ignore[attr-defined]
            parameters=[*kept, *added]
        )
        return command

    return decorate


def playback_of(servo_margin: float | None) -> Playback:
    """A playback at ``servo_margin`` (Playback's default when not given)."""
    from hexagait.sim.playback import Playback

    return Playback() if servo_margin is None else Playback(servo_margin)
