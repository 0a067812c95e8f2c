"""The adaptation against the best gait known for each robot under the same physics.

For every row of an adaptation study (``hexagait adapt ... --out ADAPT_DIR``, its
``adapt.json``), the best gait known for that damaged robot under that seed's
physics is the planner's, trained from scratch with the same physics
(``hexagait train --fault ... --physics ... --planner search``): its kept gait's
speed along +x as the planner measures it (``plan.json``: 120 transitions from s0,
its trim included). The adapted robot's figure is measured the same way: its last
plan from s0 on the damaged robot, its heading held (``from_s0``). A row a robot and
seed: the physics, the transitions the robot spent adapting, its heading drift, the
two speeds and their ratio; then, a robot a line, the seeds at 0.9 or more.

The reference runs are matched by their scenario (faults and physics), not by
name; ``--make`` trains the missing ones into REF_DIR first, one after another,
with the command above.

    python bench/adapt_reference.py runs/adapt runs/adapt-reference --make
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
from collections import defaultdict
from pathlib import Path

from hexagait.learning.rundir import RunDir
from hexagait.recovery.adapt import unknown_physics
from hexagait.scenario import Physics, Scenario

TARGET = 0.9
"""The share of the best known gait an adapted robot should reach."""


def physics_text(physics: Physics) -> str:
    """``--physics`` text that parses back to exactly ``physics`` (every digit kept)."""
    names = ("friction", "mass", "strength", "latency_s")
    return ",".join(f"{name}={getattr(physics, name)!r}" for name in names)


def key(faults: str, physics: Physics) -> tuple[tuple[str, ...], Physics]:
    """What a reference run is matched on: the robot's faults (comma-joined) and physics."""
    return tuple(sorted(Scenario.build(faults).fault_strings)), physics


def reference_runs(ref_dir: Path) -> dict[tuple[tuple[str, ...], Physics], Path]:
    """Every planned run under ``ref_dir``, by its faults and physics."""
    runs = {}
    for path in sorted(p for p in ref_dir.iterdir() if p.is_dir()) if ref_dir.is_dir() else []:
        run = RunDir(path)
        if run.load_plan() is None:
            continue
        scenario = run.load_config().scenario
        runs[key(",".join(scenario.fault_strings), scenario.physics)] = path
    return runs


def planned_speed_m_s(run: Path) -> tuple[float, float]:
    """The planner's kept gait: its speed along +x and heading drift, as it measured them."""
    plan = RunDir(run).load_plan()
    assert plan is not None
    chosen = next(c for c in plan["candidates"] if c["name"] == plan["chosen"])
    return float(chosen["speed_m_s"]), float(chosen["heading_drift_deg"])


def make_reference(fault: str, physics: Physics, out: Path) -> None:
    """Train the planner's run for the robot with ``fault`` under ``physics`` into ``out``."""
    faults = [a for f in Scenario.build(fault).fault_strings for a in ("--fault", f)]
    command = [sys.executable, "-m", "hexagait", "train", *faults, "--physics"]
    command += [physics_text(physics), "--planner", "search", "--out", str(out)]
    print(" ".join(command[1:]), flush=True)
    subprocess.run(command, check=True, stdout=subprocess.DEVNULL)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("adapt_dir", type=Path)
    parser.add_argument("ref_dir", type=Path)
    parser.add_argument("--make", action="store_true", help="train missing reference runs")
    args = parser.parse_args()
    rows = json.loads((args.adapt_dir / "adapt.json").read_text(encoding="utf-8"))
    physics_of = {row["seed"]: unknown_physics(row["seed"]) for row in rows}
    for row in rows:  # the study's physics: each seed's draw, or the one it was given
        if str(physics_of[row["seed"]]) != row["physics"]:
            physics_of[row["seed"]] = Physics.parse(row["physics"])
    refs = reference_runs(args.ref_dir)
    if args.make:
        for row in rows:
            physics = physics_of[row["seed"]]
            if key(row["fault"], physics) not in refs:
                name = f"{row['fault'].replace(':', '-').replace(',', '+')}-seed{row['seed']}"
                make_reference(row["fault"], physics, args.ref_dir / name)
        refs = reference_runs(args.ref_dir)
    print(
        "| robot | seed | physics | transitions adapting | heading drift (walk, from s0) "
        "| adapted, from s0 (m/s) | best known: planned under the same physics (m/s) "
        "| adapted / best known |"
    )
    print("|---|---|---|---|---|---|---|---|")
    ratios: dict[str, list[float]] = defaultdict(list)
    for row in rows:
        ref = refs.get(key(row["fault"], physics_of[row["seed"]]))
        adapted = row["from_s0_speed_m_s"]
        drift = f"{row['heading_drift_deg']:+.1f}, {row['from_s0_heading_drift_deg']:+.1f} deg"
        if ref is None:
            known, ratio = "no reference run", "-"
        else:
            speed_m_s, known_drift = planned_speed_m_s(ref)
            ratios[row["fault"]].append(adapted / speed_m_s)
            known = f"{speed_m_s:.4f} ({known_drift:+.1f} deg)"
            ratio = f"{adapted / speed_m_s:.3f}"
        print(
            f"| {row['fault']} | {row['seed']} | {row['physics']} | {row['transitions']} "
            f"| {drift} | {adapted:.4f} | {known} | {ratio} |"
        )
    for fault, values in ratios.items():
        print(f"{fault}: {sum(v >= TARGET for v in values)} of {len(values)} at {TARGET}")
    used = [row["transitions"] for row in rows]
    drifts = [abs(row["heading_drift_deg"]) for row in rows]
    print(
        f"median transitions adapting {statistics.median(used):g} (most {max(used)}); "
        f"heading drift at most {max(drifts):.1f} deg"
    )


if __name__ == "__main__":
    main()
