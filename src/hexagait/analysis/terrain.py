"""How far each gait gets over each kind of ground, level by level.

Every gait walks ``TRANSITIONS`` from s0 (lying on its belly at the origin)
on the healthy robot, on ``seeds`` draws of each terrain at each level,
with the landing reflex. A walk succeeds when the body's centre gets
``SUCCESS_DISTANCE_M`` ahead along +x without a fall. A walk that does not
is put down to what stopped it, measured, in this order:

- ``fell``: the body tilted past the fall angle;
- ``foot in a gap``: a foot ended a transition deeper than ``PIT_DEPTH_M``
  below the start (only gaps and the pit between stones go that deep) in the
  last ``STALL_TRANSITIONS`` and the walk stalled;
- ``stuck on its belly``: it stalled with its belly on the ground;
- ``blocked``: it stalled otherwise (a step it cannot climb);
- ``too slow``: it was still moving when the walk ended.

It stalls when it gains less than ``STALL_M`` over the last
``STALL_TRANSITIONS``. The gaits walk side by side as the robots of one
simulator on the same draw of ground, so a terrain is built once for all;
gaits carried out another way (a playback at servo speed: its own timing and
swing height, from rest standing) walk beside them in a simulator of their
own. Each gait walks its own robot and world (``GaitUnderTest.scenario``:
a run's physics and walking command, say) with the ground replaced.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from hexagait.analysis.robustness import GaitUnderTest
from hexagait.atomic import atomic_write_text
from hexagait.fields import check_count
from hexagait.robot.geometry import DEFAULT_GEOMETRY
from hexagait.scenario import Scenario
from hexagait.sim.config import SimConfig
from hexagait.sim.sensing import wrap_deg
from hexagait.sim.simulator import TransitionSimulator
from hexagait.terrain import (
    DRAWN_KINDS,
    LEVELS,
    SUCCESS_DISTANCE_M,
    Terrain,
    level_figures,
)
from hexagait.terrain import SUCCESS_TRANSITIONS as TRANSITIONS

STALL_TRANSITIONS = 30
STALL_M = 0.05
PIT_DEPTH_M = 0.06
"""A foot this far below the start is in a gap (obstacles and rough ground reach 0.04 m)."""
REASONS = ("fell", "foot in a gap", "stuck on its belly", "blocked", "too slow")

MAX_SEEDS = 200
"""The most draws of each kind at each level that a table walks."""


def _foot_world_z(physics: np.ndarray, sensordata: np.ndarray, columns: np.ndarray) -> np.ndarray:
    """Feet heights (N, 6) in the world from the torso's pose and the feet in its frame."""
    z = physics[:, 3]
    w, x, y, q = (physics[:, 4 + i] for i in range(4))
    row = np.stack([2 * (x * q - w * y), 2 * (y * q + w * x), 1 - 2 * (x * x + y * y)], axis=1)
    feet = sensordata[:, columns]  # (N, 6, 3), torso frame
    return z[:, None] + np.einsum("nj,nlj->nl", row, feet)


def walk_terrain(
    terrain: Terrain, gaits: list[GaitUnderTest], transitions: int = TRANSITIONS
) -> list[dict[str, Any]]:
    """Walk every gait once on ``terrain``, side by side; one outcome a gait, in order."""
    outcomes: dict[int, dict[str, Any]] = {}
    by_way: dict[tuple[SimConfig, Scenario], list[int]] = {}
    for i, gait in enumerate(gaits):  # one simulator for the gaits carried out alike
        by_way.setdefault((gait.sim, gait.scenario), []).append(i)
    for (sim, scenario), members in by_way.items():
        walked = _walk_alike(terrain, [gaits[i] for i in members], transitions, sim, scenario)
        outcomes.update(zip(members, walked, strict=True))
    return [outcomes[i] for i in range(len(gaits))]


def _walk_alike(
    terrain: Terrain,
    gaits: list[GaitUnderTest],
    transitions: int,
    sim: SimConfig,
    scenario: Scenario,
) -> list[dict[str, Any]]:
    """Gaits carried out the same way, as the robots of one simulator, from rest in their
    start states at the origin."""
    simulator = TransitionSimulator(len(gaits), sim, scenario.with_terrain(terrain))
    controllers = [g.controller() for g in gaits]
    n = len(gaits)
    robots = np.arange(n)
    sensed = simulator.reset(robots, np.array([g.start_state for g in gaits]))
    x = np.zeros((transitions, n))
    alive = np.ones(n, dtype=bool)
    belly = np.zeros((transitions, n), dtype=bool)
    in_gap = np.zeros((transitions, n), dtype=bool)
    yaw = np.zeros(n)
    try:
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
            in_gap[step] = (feet_z < -PIT_DEPTH_M).any(axis=1)
    finally:
        simulator.close()
    transition_s = simulator.config.transition_s
    outcomes = []
    for i, gait in enumerate(gaits):
        reached = np.flatnonzero(x[:, i] >= SUCCESS_DISTANCE_M)
        success = bool(len(reached))
        recent = slice(transitions - STALL_TRANSITIONS, transitions)
        gained = x[-1, i] - x[max(transitions - STALL_TRANSITIONS - 1, 0), i]
        stalled = gained < STALL_M
        if success:
            reason = None
        elif not alive[i]:
            reason = "fell"
        elif stalled and in_gap[recent, i].any():
            reason = "foot in a gap"
        elif stalled and belly[recent, i].any():
            reason = "stuck on its belly"
        elif stalled:
            reason = "blocked"
        else:
            reason = "too slow"
        outcomes.append(
            {
                "gait": gait.name,
                "success": success,
                "transitions_to_goal": int(reached[0]) + 1 if success else None,
                "x_m": float(x[-1, i]),
                "speed_m_s": float(x[-1, i] / (transitions * transition_s)),
                "heading_drift_deg": float(wrap_deg(np.asarray(yaw[i]))),
                "reason": reason,
            }
        )
    return outcomes


def terrain_table(
    gaits: list[GaitUnderTest],
    kinds: tuple[str, ...] = DRAWN_KINDS,
    levels: tuple[float, ...] = LEVELS,
    seeds: int = 20,
    transitions: int = TRANSITIONS,
    progress: Callable[[int, int], None] | None = None,
) -> dict[str, Any]:
    """Every gait on ``seeds`` draws of every kind at every level (and once on flat ground):
    success rates, mean speed and heading drift, and what stopped the failures."""
    check_count("seeds", seeds, MAX_SEEDS, "ten times the default's 20: about 7 hours here")
    for gait in gaits:  # the levels are scaled to the default robot's standing height
        default_body = gait.scenario.geometry.body_height_m == DEFAULT_GEOMETRY.body_height_m
        if gait.scenario.faults or not default_body:
            raise ValueError(
                f"{gait.name}: terrains are walked by a healthy robot of the default standing "
                f"height ({DEFAULT_GEOMETRY.body_height_m:g} m), which sets the levels' scale"
            )
    cells = [("flat", 0.0)] + [(k, d) for k in kinds for d in levels]
    for kind, difficulty in cells:  # every kind and level checked before any is walked
        Terrain(kind, difficulty)
    total = 1 + len(cells[1:]) * seeds
    done = 0
    rows = []
    for kind, difficulty in cells:
        walks: list[list[dict[str, Any]]] = []
        for seed in range(1 if kind == "flat" else seeds):
            walks.append(walk_terrain(Terrain(kind, difficulty, seed), gaits, transitions))
            done += 1
            if progress is not None:
                progress(done, total)
        for i, gait in enumerate(gaits):
            mine = [w[i] for w in walks]
            rows.append(
                {
                    "kind": kind,
                    "difficulty": difficulty,
                    "figures": level_figures(kind, difficulty, DEFAULT_GEOMETRY.body_height_m),
                    "gait": gait.name,
                    "seeds": len(mine),
                    "success_rate": float(np.mean([w["success"] for w in mine])),
                    "mean_speed_m_s": float(np.mean([w["speed_m_s"] for w in mine])),
                    "mean_abs_drift_deg": float(
                        np.mean([abs(w["heading_drift_deg"]) for w in mine])
                    ),
                    "failures": {
                        r: sum(w["reason"] == r for w in mine)
                        for r in REASONS
                        if any(w["reason"] == r for w in mine)
                    },
                    "walks": mine,
                }
            )
    return {
        "transitions": transitions,
        "success_distance_m": SUCCESS_DISTANCE_M,
        "seeds": seeds,
        "levels": list(levels),
        "kinds": list(kinds),
        "gaits": [g.name for g in gaits],
        "rows": rows,
    }


def save_terrain_table(result: dict[str, Any], path: str | Path) -> Path:
    """Write the result as JSON (atomically)."""
    target = Path(path)
    atomic_write_text(target, json.dumps(result, indent=1) + "\n")
    return target


def describe_terrain_table(result: dict[str, Any]) -> list[str]:
    """A markdown table: success rate (mean speed) of each gait at each kind and level, and
    what stopped the failures."""
    gaits = result["gaits"]
    lines = [
        f"| ground | level | {' | '.join(gaits)} | what stopped the failures |",
        "|---|---|" + "---|" * len(gaits) + "---|",
    ]
    by_cell: dict[tuple[str, float], list[dict[str, Any]]] = {}
    for row in result["rows"]:
        by_cell.setdefault((row["kind"], row["difficulty"]), []).append(row)
    for (kind, difficulty), rows in by_cell.items():
        cells = [f"{r['success_rate']:.0%} ({r['mean_speed_m_s']:.3f})" for r in rows]
        stopped = "; ".join(
            f"{r['gait']}: " + ", ".join(f"{n} {why}" for why, n in r["failures"].items())
            for r in rows
            if r["failures"]
        )
        lines.append(f"| {kind} | {difficulty:g} | {' | '.join(cells)} | {stopped} |")
    return lines
