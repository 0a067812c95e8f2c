"""The learner alone on every broken robot, against the search planner's gait.

Reads every run of a sweep (``sweep-row.json``: the greedy gait walked 120
transitions from s0, against the healthy robot's scripted tripod) and prints
one Markdown row per robot: the learned speed over the seeds (median, worst
and best), its heading drift and falls, and the planner's gait for the same
robot, as docs/results.md's final planner table records it (its "planned /
healthy tripod" column, parsed from that file, so that the comparison needs
no 4-hour planned sweep beside it). "Met": the free gait's target, the
median seed at 0.9 or more of the planner's speed, the worst at 0.8 or more,
every seed within 5 deg of drift and without a fall.

    hexagait sweep --out runs/free-faults --preset free --seeds 0,1,2,3,4 --workers 2 \\
      --fault none ...    # the 29 robots of the final planner table
    python bench/free_faults.py runs/free-faults
"""

from __future__ import annotations

import argparse
import json
import re
from collections import defaultdict
from pathlib import Path

import numpy as np

RESULTS = Path(__file__).resolve().parents[1] / "docs" / "results.md"
PLANNER_SECTION = "### Measured with the final planner (the newest table)"
STRAIGHT_DEG = 5.0


def planned_speeds(results: Path = RESULTS) -> dict[str, float]:
    """Each robot's planned speed (of the healthy tripod), from results.md's final table."""
    text = results.read_text(encoding="utf-8")
    section = text[text.index(PLANNER_SECTION) :]
    speeds = {}
    for line in section.splitlines()[1:]:
        if line.startswith("#"):
            break
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) > 3 and (match := re.match(r"([0-9.]+) \(", cells[3])):
            speeds[cells[0]] = float(match.group(1))
    return speeds


def robot_name(faults: str) -> str:
    """The planner table's name of a sweep row's faults ("L1:missing R3:missing")."""
    return " ".join(sorted(f for f in faults.split(",") if f)) or "healthy"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("sweep", type=Path)
    args = parser.parse_args()
    planned = planned_speeds()
    rows: dict[str, list[dict]] = defaultdict(list)
    for path in sorted(args.sweep.glob("*/sweep-row.json")):
        row = json.loads(path.read_text())
        if row["status"] == "done":
            faults = "" if row["faults"] in ("none", "-") else row["faults"]
            rows[robot_name(faults)].append(row)
    print(
        "| robot | seeds | learned alone / healthy tripod: median (worst to best) "
        "| heading drift deg | falls | planned | learned / planned: median, worst | met |"
    )
    print("|---|---|---|---|---|---|---|---|")
    met_count = 0
    for robot in sorted(rows, key=lambda r: (r != "healthy", r)):
        runs = rows[robot]
        speed = np.array([r["speed_ratio"] for r in runs])
        drift = np.array([r["heading_drift_deg"] for r in runs])
        falls = sum(r["falls"] for r in runs)
        reference = planned.get(robot)
        if reference is None:
            against, met = "-", "-"
        else:
            median, worst = np.median(speed) / reference, speed.min() / reference
            straight = bool(np.all(np.abs(drift) <= STRAIGHT_DEG)) and falls == 0
            ok = median >= 0.9 and worst >= 0.8 and straight
            met_count += ok
            against, met = f"{median:.3f}, {worst:.3f}", "yes" if ok else "no"
        print(
            f"| {robot} | {len(runs)} | {np.median(speed):.3f} ({speed.min():.3f} to "
            f"{speed.max():.3f}) | {drift.min():+.1f} to {drift.max():+.1f} | {falls} | "
            f"{reference if reference is not None else '-'} | {against} | {met} |"
        )
    print(f"\nmet on {met_count} of {sum(r in planned for r in rows)} robots")


if __name__ == "__main__":
    main()
