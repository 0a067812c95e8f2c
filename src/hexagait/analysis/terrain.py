"""How far each gait gets over each kind of ground, level by level.

Every gait walks ``TRANSITIONS`` from s0 (lying on its belly at the origin)
on the healthy robot, on ``seeds`` draws of each terrain at each level,
with the landing reflex. A walk succeeds when the body's centre gets
``SUCCESS_DISTANCE_M`` ahead along +x without a fall. A walk that does not
is put down to what stopped it, measured, in this order:

- ``fell``: the body tilted past the fall angle;
- ``foot in a gap``: a foot ended a transition deeper than ``GAP_FOOT_DEPTH_M``
  below the start (only gaps and the pit between stones go that deep) in the
  last ``STALL_TRANSITIONS`` and the walk stalled;
- ``stuck on its belly``: it stalled with its belly on the ground;
- ``blocked``: it stalled otherwise (a step it cannot climb);
- ``too slow``: it was still moving when the walk ended.

It stalls when it gains less than ``STALL_M`` over the last
``STALL_TRANSITIONS``. The gaits walk side by side as the robots of one
simulator, every draw of a cell at once, each robot on its own ground; gaits
carried out another way (a playback at servo speed: its own timing and
swing height, from rest standing) walk beside them in a simulator of their
own. Each gait walks its own robot and world (``GaitUnderTest.scenario``:
a run's physics and walking command, say) with the ground replaced.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TypedDict

import numpy as np

from hexagait.analysis.robustness import (
    MAX_TRANSITIONS,
    GaitUnderTest,
    gait_of_run,
    played_gait,
    scripted_gait,
)
from hexagait.atomic import atomic_write_text
from hexagait.facts import GAP_FOOT_DEPTH_M, LEVELS, STALL_M, STALL_TRANSITIONS, SUCCESS_DISTANCE_M
from hexagait.facts import SUCCESS_TRANSITIONS as TRANSITIONS
from hexagait.fields import check_count
from hexagait.robot.geometry import DEFAULT_GEOMETRY
from hexagait.scenario import Scenario
from hexagait.sim.config import FOOTHOLDS, SimConfig
from hexagait.sim.playback import Playback
from hexagait.sim.sensing import wrap_deg
from hexagait.sim.simulator import TransitionSimulator
from hexagait.terrain import DRAWN_KINDS, Terrain, level_figures

REASONS = ("fell", "foot in a gap", "stuck on its belly", "blocked", "too slow")

MAX_SEEDS = 200
"""The most draws of each kind at each level that a table walks."""

DRAWS_PER_SIMULATOR = 20
"""Draws of ground walked at once, as the robots of one simulator: a table's cell (its
20 draws) in one, so that each rollout carries dozens of robots, not a gait or three."""


def _foot_world_z(physics: np.ndarray, sensordata: np.ndarray, columns: np.ndarray) -> np.ndarray:
    """Feet heights (N, 6) in the world from the torso's pose and the feet in its frame."""
    z = physics[:, 3]
    w, x, y, q = (physics[:, 4 + i] for i in range(4))
    row = np.stack([2 * (x * q - w * y), 2 * (y * q + w * x), 1 - 2 * (x * x + y * y)], axis=1)
    feet = sensordata[:, columns]  # (N, 6, 3), torso frame
    return z[:, None] + np.einsum("nj,nlj->nl", row, feet)


def walk_terrain(
    terrain: Terrain, gaits: list[GaitUnderTest], transitions: int = TRANSITIONS
) -> list[TerrainWalk]:
    """Walk every gait once on ``terrain``, side by side; one outcome a gait, in order."""
    (outcomes,) = walk_terrains([terrain], gaits, transitions)
    return outcomes


def walk_terrains(
    terrains: Sequence[Terrain], gaits: list[GaitUnderTest], transitions: int = TRANSITIONS
) -> list[list[TerrainWalk]]:
    """Walk every gait once on each of ``terrains`` (all flat or all heightfields): for
    each terrain, one outcome a gait, in order.

    The gaits carried out alike walk every terrain at once, as the robots of one
    simulator with a ground each (``DRAWS_PER_SIMULATOR`` terrains at a time): a
    robot's physics does not depend on the others', and one batched rollout of
    many robots costs far less than many of a few (docs/performance.md).
    """
    outcomes: list[dict[int, TerrainWalk]] = [{} for _ in terrains]
    by_way: dict[tuple[SimConfig, Scenario], list[int]] = {}
    for i, gait in enumerate(gaits):  # one simulator for the gaits carried out alike
        by_way.setdefault((gait.sim, gait.scenario), []).append(i)
    for start in range(0, len(terrains), DRAWS_PER_SIMULATOR):
        draws = terrains[start : start + DRAWS_PER_SIMULATOR]
        for (sim, scenario), members in by_way.items():
            walked = _walk_alike(draws, [gaits[i] for i in members], transitions, sim, scenario)
            for t, row in enumerate(walked, start):
                outcomes[t].update(zip(members, row, strict=True))
    return [[walks[i] for i in range(len(gaits))] for walks in outcomes]


class TerrainWalk(TypedDict):
    """One gait's walk over one draw of ground, as ``terrain.json`` records it."""

    gait: str
    success: bool
    transitions_to_goal: int | None
    x_m: float
    speed_m_s: float
    heading_drift_deg: float
    reason: str | None
    """What stopped it (one of ``REASONS``); None where it succeeded."""


@dataclass(frozen=True)
class _Trace:
    """What decides each walk's outcome, a row a transition and a column a robot."""

    x: np.ndarray
    """Distance along +x, held where the robot fell."""
    alive: np.ndarray
    """(N,): never fell and the physics never diverged."""
    belly: np.ndarray
    in_gap: np.ndarray
    """A foot deeper than ``GAP_FOOT_DEPTH_M`` below the start."""
    yaw_deg: np.ndarray
    """(N,): the heading at the end (or at the fall)."""
    transition_s: float


def _walk_alike(
    terrains: Sequence[Terrain],
    gaits: list[GaitUnderTest],
    transitions: int,
    sim: SimConfig,
    scenario: Scenario,
) -> list[list[TerrainWalk]]:
    """Gaits carried out the same way on each of ``terrains``, as the robots of one
    simulator (a terrain's gaits side by side), from rest in their start states at the
    origin: for each terrain, an outcome a gait."""
    n = len(gaits)
    simulator = TransitionSimulator(len(terrains) * n, sim, scenario.with_terrain(terrains[0]))
    try:
        simulator.set_terrain(np.arange(len(terrains) * n), [t for t in terrains for _ in gaits])
        trace = _traced(simulator, [g for _ in terrains for g in gaits], transitions)
    finally:
        simulator.close()
    return [
        [_outcome(gait.name, trace, t * n + i) for i, gait in enumerate(gaits)]
        for t in range(len(terrains))
    ]


def _traced(simulator: TransitionSimulator, gaits: list[GaitUnderTest], transitions: int) -> _Trace:
    """Walk each gait as one robot of ``simulator`` for ``transitions``."""
    controllers = [g.controller() for g in gaits]
    n = len(gaits)
    sensed = simulator.reset(np.arange(n), np.array([g.start_state for g in gaits]))
    x = np.zeros((transitions, n))
    alive = np.ones(n, dtype=bool)
    belly = np.zeros((transitions, n), dtype=bool)
    in_gap = np.zeros((transitions, n), dtype=bool)
    yaw = np.zeros(n)
    for step in range(transitions):
        actions = np.concatenate(
            [act(step, sensed[i : i + 1]) for i, act in enumerate(controllers)]
        )
        m = simulator.step(actions)
        sensed = simulator.observed.copy()
        alive &= ~(m.fallen | m.unstable)
        if m.unstable.any():  # diverged physics is not stepped again: the walk is over
            diverged = np.flatnonzero(m.unstable)
            sensed[diverged] = simulator.reset(diverged, np.zeros(len(diverged), dtype=int))
        previous = x[step - 1] if step else np.zeros(n)
        x[step] = np.where(alive, m.x, previous)
        yaw = np.where(alive, m.yaw_deg, yaw)
        belly[step] = m.body_contact
        feet_z = _foot_world_z(
            simulator.physics, simulator.last_sensordata[:, -1], simulator.layout.foot_position
        )
        in_gap[step] = (feet_z < -GAP_FOOT_DEPTH_M).any(axis=1)
    return _Trace(x, alive, belly, in_gap, yaw, simulator.config.transition_s)


def _outcome(gait: str, trace: _Trace, i: int) -> TerrainWalk:
    """Robot ``i``'s walk: whether it got ``SUCCESS_DISTANCE_M`` ahead, and else why not."""
    x = trace.x[:, i]
    transitions = len(x)
    reached = np.flatnonzero(x >= SUCCESS_DISTANCE_M)
    success = bool(len(reached))
    return {
        "gait": gait,
        "success": success,
        "transitions_to_goal": int(reached[0]) + 1 if success else None,
        "x_m": float(x[-1]),
        "speed_m_s": float(x[-1] / (transitions * trace.transition_s)),
        "heading_drift_deg": float(wrap_deg(np.asarray(trace.yaw_deg[i]))),
        "reason": None if success else _stop_reason(trace, i),
    }


def _stop_reason(trace: _Trace, i: int) -> str:
    """What stopped robot ``i``'s walk short of the goal (``REASONS``, in their order)."""
    transitions = len(trace.x)
    recent = slice(transitions - STALL_TRANSITIONS, transitions)
    gained = trace.x[-1, i] - trace.x[max(transitions - STALL_TRANSITIONS - 1, 0), i]
    stalled = gained < STALL_M
    if not trace.alive[i]:
        return "fell"
    if stalled and trace.in_gap[recent, i].any():
        return "foot in a gap"
    if stalled and trace.belly[recent, i].any():
        return "stuck on its belly"
    return "blocked" if stalled else "too slow"


def study_grid(
    kinds: Sequence[str] | None, levels: str, footholds: str
) -> tuple[tuple[str, ...], tuple[float, ...], list[str]]:
    """The kinds of ground (every drawn kind where none is named), the levels of a
    comma-separated text and the footholds (``SimConfig.footholds``) that ``hexagait
    terrain`` walks, each checked before anything is walked."""
    chosen = tuple(kinds or DRAWN_KINDS)
    unknown = [k for k in chosen if k not in DRAWN_KINDS]
    if unknown:
        raise ValueError(f"unknown kind of ground {unknown[0]!r}; flat is always walked")
    try:
        difficulties = tuple(float(v) for v in levels.split(","))
    except ValueError:
        raise ValueError(f"levels must be numbers in [0, 1], got {levels!r}") from None
    for difficulty in difficulties:
        Terrain(chosen[0], difficulty)
    ways = [w.strip() for w in footholds.split(",") if w.strip()]
    if not ways or any(w not in FOOTHOLDS for w in ways):
        raise ValueError(f"footholds are {', '.join(FOOTHOLDS)}, got {footholds!r}")
    return chosen, difficulties, ways


def study_gaits(
    scripted: Sequence[str],
    footholds: Sequence[str],
    playback: Playback | None = None,
    runs: Sequence[str | Path] = (),
) -> list[GaitUnderTest]:
    """The gaits ``hexagait terrain`` walks: each scripted gait on each way of placing its
    feet, each played back at servo speed where a ``playback`` is given, then each run's."""
    gaits = [scripted_gait(g, footholds=w) for g in scripted for w in footholds]
    if playback is not None:
        gaits += [played_gait(g, playback) for g in scripted]
    return gaits + [gait_of_run(run) for run in runs]


class TerrainRow(TypedDict):
    """One gait on one kind of ground at one level, over its draws."""

    kind: str
    difficulty: float
    figures: dict[str, object]
    """The level's sizes in metres (``hexagait.terrain.level_figures``)."""
    gait: str
    seeds: int
    success_rate: float
    mean_speed_m_s: float
    mean_abs_drift_deg: float
    failures: dict[str, int]
    """How many walks each reason stopped (only the reasons that stopped one)."""
    walks: list[TerrainWalk]


class TerrainTable(TypedDict):
    """``terrain.json``: what was walked and a row a gait, kind and level."""

    transitions: int
    success_distance_m: float
    seeds: int
    levels: list[float]
    kinds: list[str]
    gaits: list[str]
    rows: list[TerrainRow]


def terrain_table(
    gaits: list[GaitUnderTest],
    kinds: tuple[str, ...] = DRAWN_KINDS,
    levels: tuple[float, ...] = LEVELS,
    seeds: int = 20,
    transitions: int = TRANSITIONS,
    progress: Callable[[int, int], None] | None = None,
) -> TerrainTable:
    """Every gait on ``seeds`` draws of every kind at every level (and once on flat ground):
    success rates, mean speed and heading drift, and what stopped the failures."""
    check_count("seeds", seeds, MAX_SEEDS, "ten times the default's 20: about 7 hours here")
    check_count("transitions", transitions, MAX_TRANSITIONS, "minutes of walking a draw")
    _check_terrain_walkers(gaits)
    cells = [("flat", 0.0)] + [(k, d) for k in kinds for d in levels]
    for kind, difficulty in cells:  # every kind and level checked before any is walked
        Terrain(kind, difficulty)
    total = 1 + len(cells[1:]) * seeds
    done = 0
    rows = []
    for kind, difficulty in cells:
        draws = [Terrain(kind, difficulty, seed) for seed in range(1 if kind == "flat" else seeds)]
        walks = walk_terrains(draws, gaits, transitions)
        done += len(draws)
        if progress is not None:
            progress(done, total)
        for i, gait in enumerate(gaits):
            rows.append(_row(kind, difficulty, gait.name, [w[i] for w in walks]))
    return {
        "transitions": transitions,
        "success_distance_m": SUCCESS_DISTANCE_M,
        "seeds": seeds,
        "levels": list(levels),
        "kinds": list(kinds),
        "gaits": [g.name for g in gaits],
        "rows": rows,
    }


def _check_terrain_walkers(gaits: list[GaitUnderTest]) -> None:
    """Refuse a gait on a broken robot or one of another standing height: the levels are
    scaled to the default robot's."""
    for gait in gaits:
        default_body = gait.scenario.geometry.body_height_m == DEFAULT_GEOMETRY.body_height_m
        if gait.scenario.faults or not default_body:
            raise ValueError(
                f"{gait.name}: terrains are walked by a healthy robot of the default standing "
                f"height ({DEFAULT_GEOMETRY.body_height_m:g} m), which sets the levels' scale"
            )


def _row(kind: str, difficulty: float, gait: str, walks: list[TerrainWalk]) -> TerrainRow:
    """A gait's walks over one kind and level, summed up."""
    return {
        "kind": kind,
        "difficulty": difficulty,
        "figures": level_figures(kind, difficulty, DEFAULT_GEOMETRY.body_height_m),
        "gait": gait,
        "seeds": len(walks),
        "success_rate": float(np.mean([w["success"] for w in walks])),
        "mean_speed_m_s": float(np.mean([w["speed_m_s"] for w in walks])),
        "mean_abs_drift_deg": float(np.mean([abs(w["heading_drift_deg"]) for w in walks])),
        "failures": {
            r: sum(w["reason"] == r for w in walks)
            for r in REASONS
            if any(w["reason"] == r for w in walks)
        },
        "walks": walks,
    }


def save_terrain_table(result: TerrainTable, path: str | Path) -> Path:
    """Write the result as JSON (atomically)."""
    target = Path(path)
    atomic_write_text(target, json.dumps(result, indent=1) + "\n")
    return target
