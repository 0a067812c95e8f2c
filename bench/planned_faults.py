"""The fault table of a planned sweep: each robot's planned gait against the best known.

Reads every run of ``hexagait sweep --planner search`` in SWEEP_DIR (its
``sweep-row.json`` and ``plan.json``) and prints one Markdown row per robot:
the learned greedy gait alone (the planner's "learned" candidate), the gait
kept, its heading drift and falls over 120 transitions from s0, which
candidate was kept, and the best gait known for that robot: the fastest
candidate of any of its seeds whose walk from s0 is straight (at most 5 deg
of drift, a 5 m turning radius, no fall; trimmed candidates included).
Speeds are against the healthy robot's scripted tripod. The floor is the
fault issue's (12) for the rows it names. "Met": the issue's must-show on
every seed (the kept walk straight and without a fall, at 0.95 or more of
the best known, at or above the floor), 5 seeds.

    python bench/planned_faults.py runs/planned
"""

from __future__ import annotations

import argparse
import math
from collections import Counter, defaultdict
from pathlib import Path

import numpy as np

from hexagait.learning.rundir import RunDir

FLOORS = {
    "-": 1.0,
    "L1:missing": 0.38,
    "R1:missing": 0.38,
    "L2:missing": 0.38,
    "R2:missing": 0.38,
    "L3:missing": 0.28,
    "R3:missing": 0.28,
    "L2:missing R2:missing": 0.25,
}
"""Issue 12's floors, of the healthy tripod (the healthy robot: the tripod itself)."""

SHORT = {
    "learned, free frame": "free frame",  # before "learned": the first that matches names it
    "learned": "learned",
    "search, most forward": "search by forward",
    "search, most reward": "search by reward",
    "search, fastest straight": "search straight",
}


def robot_rows(sweep_dir: Path) -> dict[str, list[tuple[dict, dict]]]:
    """Each robot's (sweep row, plan) per finished run."""
    robots: dict[str, list[tuple[dict, dict]]] = defaultdict(list)
    for path in sorted(p for p in sweep_dir.iterdir() if p.is_dir()):
        run = RunDir(path)
        row, plan = run.load_sweep_row(), run.load_plan()
        if row is None or plan is None or row.get("status") != "done":
            continue
        robots[str(row["faults"])].append((row, plan))
    return robots


def _short(name: str) -> str:
    """A candidate's short name, what it says of a mirror image or a trim kept
    (``search straight, mirrored, trim -0.10``)."""
    for base, short in SHORT.items():
        if name.startswith(base):
            return short + name[len(base) :]
    return name


def _kept(row: dict, plan: dict) -> dict:
    """The kept candidate's record: by name, and where names repeat (a plan written
    before steered walks had names of their own) the one the run's evaluation walked."""
    named = [c for c in plan["candidates"] if c["name"] == plan["chosen"]]
    return min(named, key=lambda c: abs(c["speed_m_s"] - float(row["learned_speed_m_s"])))


def _at_most(ratio: float) -> str:
    """A ratio to 3 places, rounded down: 0.9496 reads 0.949, not a 0.950 that
    would seem to meet a 0.95 bound."""
    return f"{math.floor(ratio * 1000) / 1000:.3f}"


def _range(values: list[float], fmt: str) -> str:
    return f"{min(values):{fmt}} to {max(values):{fmt}}"


def table(robots: dict[str, list[tuple[dict, dict]]]) -> str:
    """The Markdown table."""
    head = (
        "| robot | seeds | learned alone | planned / healthy tripod | heading drift deg "
        "| falls | kept | best known straight | planned / best known (worst seed) "
        "| floor | met | planning transitions |"
    )
    lines = [head, "|" + "---|" * 12]
    for faults, runs in sorted(robots.items()):
        tripod = [float(r["tripod_speed_m_s"]) for r, _ in runs]
        learned = [
            next(c for c in p["candidates"] if c["name"] == "learned")["speed_m_s"] / t
            for (_, p), t in zip(runs, tripod, strict=True)
        ]
        planned = [float(r["speed_ratio"]) for r, _ in runs]
        drift = [float(r["heading_drift_deg"]) for r, _ in runs]
        straight_known = [
            c["speed_m_s"] / t
            for (_, p), t in zip(runs, tripod, strict=True)
            for c in p["candidates"]
            if c["straight"]
        ]
        best = max(straight_known) if straight_known else float("nan")
        kept = Counter(_short(p["chosen"]) for _, p in runs)
        floor = FLOORS.get(faults)
        kept_straight = all(_kept(r, p)["straight"] for r, p in runs)
        met = (
            len(runs) >= 5
            and kept_straight
            and min(planned) >= 0.95 * best
            and (floor is None or min(planned) >= floor)
        )
        lines.append(
            f"| {'healthy' if faults == '-' else faults} | {len(runs)} | {_range(learned, '.3f')} "
            f"| {np.mean(planned):.3f} ({_range(planned, '.3f')}) | {_range(drift, '+.1f')} "
            f"| {sum(int(r['falls']) for r, _ in runs)} "
            f"| {', '.join(f'{k} x{n}' for k, n in kept.most_common())} "
            f"| {best:.3f} | {_at_most(min(planned) / best)} "
            f"| {'-' if floor is None else f'{floor:.2f}'} | {'yes' if met else 'no'} "
            f"| {np.mean([int(r['planning_transitions']) for r, _ in runs]):,.0f} |"
        )
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("sweep_dir", type=Path)
    args = parser.parse_args()
    print(table(robot_rows(args.sweep_dir)))


if __name__ == "__main__":
    main()
