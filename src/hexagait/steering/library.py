"""The gait library: one learned gait per walking command, reusing symmetric knowledge.

Five commands are learned from scratch (forward, left, forward-left,
turn-left, arc-left); the other seven are symmetries of one of them and
start from its Q table:

- a mirror image (right, forward-right, turn-right, arc-right): the robot is
  left-right symmetric, so ``Q'[s, a] = Q[m(s), m(a)]`` with ``m`` the
  mirror of the states (L and R legs swapped);
- a reversal (backward, backward-right, backward-left): reversing the
  command reverses every stroke, so a state sequence walks the reversed
  command as it walked the original; the table is taken as it is.

Each then trains on its own command until it converges (confirming the
reuse, in a fraction of the iterations), and is evaluated on the dynamic
model open loop (``hexagait evaluate``) and, for a translation, held on its
heading (``steering.follow``). ``LIBRARY/library.json`` holds the table.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any, NotRequired, TypedDict

import numpy as np

from hexagait import pipeline
from hexagait.atomic import atomic_write_text
from hexagait.env import HexapodGaitEnv
from hexagait.facts import HELD_TRANSITIONS
from hexagait.learning.agent import greedy_policy, mirror_states
from hexagait.learning.config import TrainConfig
from hexagait.learning.records import Evaluation
from hexagait.learning.rundir import RunDir
from hexagait.robot.command import COMMAND_NAMES, turn_radius_m
from hexagait.sim.playback import Playback
from hexagait.steering.follow import STANDING, follow_path, line_path, playback_env

LIBRARY_FILE = "library.json"

PLAN: tuple[tuple[str, str | None, str | None], ...] = (
    ("forward", None, None),
    ("backward", "forward", "reverse"),
    ("left", None, None),
    ("right", "left", "mirror"),
    ("forward-left", None, None),
    ("forward-right", "forward-left", "mirror"),
    ("backward-right", "forward-left", "reverse"),
    ("backward-left", "forward-right", "reverse"),
    ("turn-left", None, None),
    ("turn-right", "turn-left", "mirror"),
    ("arc-left", None, None),
    ("arc-right", "arc-left", "mirror"),
)
"""Each library command, the command its table starts from, and the symmetry."""

assert {name for name, _, _ in PLAN} == set(COMMAND_NAMES)


def reused_table(q: np.ndarray, how: str) -> np.ndarray:
    """A Q table carried over by a symmetry (``mirror`` or ``reverse``)."""
    if how == "mirror":
        m = mirror_states()
        return q[np.ix_(m, m)]
    if how == "reverse":
        return q.copy()
    raise ValueError(f"unknown symmetry {how!r}; mirror or reverse")


class HeldWalk(TypedDict):
    """A translation's gait held on its heading by the path follower."""

    transition_s: float
    speed_m_s: float
    """Along the command's heading."""
    heading_drift_deg: float
    cross_track_share: float
    """How far it strayed across the heading, as a share of how far it got along it."""
    max_tilt_deg: float
    falls: int


class PlayedWalk(TypedDict):
    """A gait's cycle played back at servo speed, open loop (from its run's evaluation)."""

    transition_s: float
    speed_m_s: float
    yaw_rate_deg_s: float
    heading_drift_deg: float
    stride_efficiency: float | None
    max_tilt_deg: float
    falls: int
    centre_moved_per_turn_m: NotRequired[float]
    """Turning in place: how far the centre moved a full turn."""


class LibraryRow(TypedDict):
    """One library gait, as ``library.json`` records it: how it was learned and walks."""

    command: str
    twist: list[float]
    reused_from: str | None
    symmetry: str | None
    """How its table came from ``reused_from``'s: ``mirror`` or ``reverse``."""
    iterations: int
    converged_at: int | None
    train_wall_s: float
    cycle: str
    gait_class: str | None
    speed_m_s: float
    heading_drift_deg: float
    yaw_rate_deg_s: float
    sideways_drift_m: float
    falls: int
    max_tilt_deg: float
    tripod_speed_m_s: float
    centre_moved_per_turn_m: NotRequired[float]
    turn_radius_m: NotRequired[float]
    held: HeldWalk | None
    playback: PlayedWalk | None
    held_playback: HeldWalk | None


def _held(run: Path, config: TrainConfig, playback: Playback | None = None) -> HeldWalk | None:
    """The run's gait held on its heading by the follower, for a translation; at the
    paper's pace from s0, or played back at servo speed from standing."""
    command = config.scenario.command
    if command.yaw:
        return None
    agent, _ = RunDir(run).load_agent()
    if playback is None:
        env, start = HexapodGaitEnv(config.reward, config.sim, config.scenario), 0
    else:
        env, start = playback_env(playback, None, config.scenario, config.reward), STANDING
    walk = follow_path(
        env,
        line_path(command.heading_deg, 100.0),
        gaits={str(command): greedy_policy(agent, config.seed)},
        max_transitions=HELD_TRANSITIONS,
        start_state=start,
    )
    env.close()
    along, across = walk.along_across_m(command.heading_deg)
    return {
        "transition_s": walk.transition_s,
        "speed_m_s": float(along / (walk.transitions * walk.transition_s)),
        "heading_drift_deg": float(walk.yaw_deg[-1] - walk.yaw_deg[0]),
        "cross_track_share": float(abs(across) / max(abs(along), 1e-9)),
        "max_tilt_deg": float(walk.tilt_deg.max()),
        "falls": walk.falls,
    }


def _centre_per_turn(walked: dict[str, Any]) -> float:
    """How far a walk turning in place moved its centre, per full turn (its start at the
    origin)."""
    x, y = walked["trajectory"]["x"][-1], walked["trajectory"]["y"][-1]
    turns = abs(walked["heading_drift_deg"]) / 360.0
    return float(math.hypot(x, y) / max(turns, 1e-9))


def _played(evaluation: Evaluation) -> PlayedWalk | None:
    """The run's cycle played back at servo speed, open loop (from its evaluation)."""
    played = evaluation.get("playback")
    if not played:
        return None
    learned = played["learned"]
    keys = ("speed_m_s", "yaw_rate_deg_s", "heading_drift_deg", "stride_efficiency")
    return {
        "transition_s": played["transition_s"],
        **{key: learned[key] for key in keys},
        "max_tilt_deg": learned["max_tilt_deg"],
        "falls": learned["falls"],
    }


def library_row(
    name: str, source: str | None, how: str | None, run: Path, wall_s: float
) -> LibraryRow:
    """One library gait: how it was learned and how it walks."""
    evaluation = RunDir(run).load_evaluation()
    config = RunDir(run).load_config()
    learned = evaluation["learned"]
    command = config.scenario.command
    turns_in_place = bool(command.yaw and not command.translates)
    in_place = {}
    if turns_in_place:
        in_place["centre_moved_per_turn_m"] = _centre_per_turn(learned)
        in_place["turn_radius_m"] = turn_radius_m(config.scenario.geometry)
    playback = _played(evaluation)
    if turns_in_place and playback:
        playback["centre_moved_per_turn_m"] = _centre_per_turn(evaluation["playback"]["learned"])
    return {
        "command": name,
        "twist": [command.vx, command.vy, command.yaw],
        "reused_from": source,
        "symmetry": how,
        "iterations": evaluation["iterations"],
        "converged_at": RunDir(run).converged_at(),
        "train_wall_s": wall_s,
        "cycle": evaluation["learned_cycle_text"],
        "gait_class": learned.get("gait", {}).get("gait_class"),
        "speed_m_s": learned["speed_m_s"],
        "heading_drift_deg": learned["heading_drift_deg"],
        "yaw_rate_deg_s": learned["yaw_rate_deg_s"],
        "sideways_drift_m": learned["sideways_drift_m"],
        "falls": learned["falls"],
        "max_tilt_deg": learned["max_tilt_deg"],
        "tripod_speed_m_s": evaluation["tripod"]["speed_m_s"],
        **in_place,  # type: ignore[typeddict-item]
        "held": _held(run, config),
        "playback": playback,
        "held_playback": _held(run, config, Playback()),
    }


def check_library(out: str | Path, names: tuple[str, ...], force: bool = False) -> None:
    """Refuse (one sentence) a command the library does not know, or a folder of ``out``
    that already holds a run, unless ``force`` replaces it: checked before anything is
    trained."""
    unknown = set(names) - set(COMMAND_NAMES)
    if unknown:
        raise ValueError(f"unknown library command {sorted(unknown)[0]!r}; one of {COMMAND_NAMES}")
    taken = [Path(out) / name for name in names if RunDir(Path(out) / name).holds_run()]
    if taken and not force:
        raise ValueError(
            f"{taken[0]} already holds a run ({len(taken)} of the library's folders do); "
            "pass --force to replace them, or use another --out"
        )


def train_library(
    out: str | Path,
    preset: str = "default",
    seed: int = 0,
    iterations: int | None = None,
    names: tuple[str, ...] = COMMAND_NAMES,
    on_gait: Callable[[LibraryRow], None] | None = None,
    force: bool = False,
) -> list[LibraryRow]:
    """Learn every library gait into ``out/<command>`` and write ``library.json``.

    A command whose source is not in ``names`` is learned from scratch. A
    folder that already holds a run is refused before anything is trained,
    or with ``force`` replaced, as ``train --out`` does.
    """
    check_library(out, names, force)
    if TrainConfig.resolve(preset).sim.state != "sensed":
        raise ValueError(
            f"the {preset} preset's gaits act on the state last commanded; a library's are "
            "followed closed loop on the sensed state (hexagait follow): use default or paper"
        )
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    rows: list[LibraryRow] = []
    learned: dict[str, Path] = {}
    for name, source, how in PLAN:
        if name not in names:
            continue
        if source not in learned:
            source = how = None
        config = TrainConfig.resolve(preset, command=name, seed=seed, iterations=iterations)
        run = out / name
        start_q = None
        if source is not None and how is not None:
            given = reused_table(RunDir(learned[source]).load_agent()[0].q, how)
            start_q = (given, str(learned[source]))
        result = pipeline.run(config, run, existing="replace", start_q=start_q, evaluate=True)
        assert result.training is not None  # a replaced run learns
        learned[name] = run
        row = library_row(name, source, how, run, result.training.wall_s)
        rows.append(row)
        if on_gait is not None:
            on_gait(row)
    atomic_write_text(
        out / LIBRARY_FILE, json.dumps({"preset": preset, "seed": seed, "gaits": rows}, indent=1)
    )
    return rows


def library_gaits(library: str | Path) -> dict[str, Callable[[int], int]]:
    """The greedy policy of every gait a library folder holds, by command name."""
    library = Path(library)
    gaits = {}
    for name in COMMAND_NAMES:
        run = RunDir(library / name)
        if run.agent_path.exists():
            agent, config = run.load_agent()
            gaits[name] = greedy_policy(agent, config.seed)
    if not gaits:
        raise ValueError(f"{library} holds no library gait: make one with hexagait library")
    return gaits


def load_library(library: str | Path) -> list[LibraryRow]:
    """The rows of a library's ``library.json``."""
    path = Path(library) / LIBRARY_FILE
    if not path.is_file():
        raise ValueError(f"{library} has no {LIBRARY_FILE}: make it with hexagait library")
    return json.loads(path.read_text(encoding="utf-8"))["gaits"]


def library_tracks(
    library: str | Path, rows: list[LibraryRow]
) -> list[tuple[str, np.ndarray, np.ndarray]]:
    """Each gait's open-loop body-centre track from its evaluation: (command, x, y)."""
    tracks = []
    for row in rows:
        trajectory = RunDir(Path(library) / row["command"]).load_evaluation()["learned"][
            "trajectory"
        ]
        tracks.append((row["command"], np.array(trajectory["x"]), np.array(trajectory["y"])))
    return tracks
