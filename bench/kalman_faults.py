"""Kalman-filtered against plain Q-learning, robot by robot: convergence, speed, drift.

Reads two sweeps (``hexagait sweep``; PLAIN_DIR without ``--kalman``,
KALMAN_DIR with it) and prints one Markdown row for each robot of
KALMAN_DIR: the iteration at which each learner converged (mean over the
seeds that did, and how many did), its learned greedy gait's speed against
the healthy tripod (mean and range) and heading drift over 120 transitions
from s0 (mean). A run of PLAIN_DIR that was planned (``--planner search``)
is read by its learned gait alone, the planner's ``learned`` candidate: the
learning before the planner is plain Q-learning.

    python bench/kalman_faults.py runs/planned-final runs/faults-kalman2
"""

from __future__ import annotations

import argparse
from collections import defaultdict
from pathlib import Path

import numpy as np

from hexagait.learning.rundir import RunDir


def learned_runs(sweep_dir: Path) -> dict[str, list[tuple[float | None, float, float]]]:
    """Each robot's runs: (converged at or None, learned / tripod, drift deg)."""
    robots: dict[str, list[tuple[float | None, float, float]]] = defaultdict(list)
    for path in sorted(p for p in sweep_dir.iterdir() if p.is_dir()):
        run = RunDir(path)
        row, plan = run.load_sweep_row(), run.load_plan()
        if row is None or row.get("status") != "done":
            continue
        speed, drift = row["learned_speed_m_s"], row["heading_drift_deg"]
        if plan is not None:
            learned = next(c for c in plan["candidates"] if c["name"] == "learned")
            speed, drift = learned["speed_m_s"], learned["heading_drift_deg"]
        converged = row["converged_at"]
        robots[str(row["faults"])].append(
            (
                None if converged in (None, "") else float(converged),
                speed / row["tripod_speed_m_s"],
                drift,
            )
        )
    return robots


def columns(runs: list[tuple[float | None, float, float]]) -> str:
    """Converged at, learned / tripod, drift, as table cells."""
    converged = [c for c, _, _ in runs if c is not None]
    at = (
        f"{np.mean(converged):,.0f} ({len(converged)} of {len(runs)})"
        if converged
        else (f"none of {len(runs)}")
    )
    speeds = [s for _, s, _ in runs]
    spread = (
        "" if max(speeds) - min(speeds) < 5e-4 else f" ({min(speeds):.3f} to {max(speeds):.3f})"
    )
    drift = np.mean([d for _, _, d in runs])
    return f"{at} | {np.mean(speeds):.3f}{spread} | {drift:+.1f} deg"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("plain_dir", type=Path)
    parser.add_argument("kalman_dir", type=Path)
    args = parser.parse_args()
    plain, kalman = learned_runs(args.plain_dir), learned_runs(args.kalman_dir)
    print(
        "| robot | plain: converged at | plain: learned / tripod | plain: drift "
        "| Kalman: converged at | Kalman: learned / tripod | Kalman: drift |"
    )
    print("|---|---|---|---|---|---|---|")
    for robot in sorted(kalman):
        if robot in plain:
            print(f"| {robot} | {columns(plain[robot])} | {columns(kalman[robot])} |")


if __name__ == "__main__":
    main()
