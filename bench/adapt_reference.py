"""The adaptation against the best gait known for each fault, walked under the same physics.

For every fault of an adaptation study (``hexagait adapt ... --out ADAPT_DIR``,
its ``adapt.json``), the gait a planned sweep kept for that robot from
scratch (``hexagait sweep --planner search``, SWEEP_DIR; seed 0's run, its
trim included) walks the adaptation's own measure: 300 transitions from s0 on
the damaged robot, speed along +x over the last 40, against the healthy
tripod. It walks once on nominal physics (the from-scratch figure) and once
under each seed's unknown physics (``hexagait.recovery.adapt.unknown_physics``,
which the adapted robot met). One Markdown row a fault: the adapted robot's
speed a seed beside the best known gait's under the same physics. ``L1:stuck``
(stuck where the fault finds it, from s0: lifted) is read against the sweep's
``L1:stuck:L``. Where the best known gait stalls (under 0.05 of the tripod),
the ratio reads ``stalled``.

    python bench/adapt_reference.py runs/planned-final runs/adapt
"""

from __future__ import annotations

import argparse
import json
from collections import defaultdict
from pathlib import Path

import numpy as np

from hexagait.env import HexapodGaitEnv
from hexagait.facts import SPEED_WINDOW
from hexagait.learning.agent import QAgent, greedy_policy
from hexagait.learning.config import TrainConfig
from hexagait.learning.rundir import RunDir
from hexagait.recovery.adapt import unknown_physics
from hexagait.scenario import Physics
from hexagait.walk import walk_policy

STALLED = 0.05
"""Below this share of the tripod, a walk counts as stalled (no ratio is shown against it)."""
SAME_ROBOT = {"L1:stuck": "L1:stuck:L"}
"""Adaptation faults whose planned sweep row has another name."""


def planned_runs(sweep_dir: Path) -> dict[str, Path]:
    """Each robot's seed-0 run in a planned sweep, by its faults."""
    runs = {}
    for path in sorted(p for p in sweep_dir.iterdir() if p.is_dir()):
        row = RunDir(path).load_sweep_row()
        if row is not None and row["seed"] == 0 and row["status"] == "done":
            runs[str(row["faults"])] = path
    return runs


def final_speed_m_s(
    agent: QAgent, config: TrainConfig, physics: Physics | None, budget: int
) -> float:
    """A run's kept gait from s0 for ``budget`` transitions: +x speed over the last
    ``SPEED_WINDOW`` (the adaptation's measure), under ``physics`` (None: the run's)."""
    scenario = config.scenario if physics is None else config.scenario.with_physics(physics)
    env = HexapodGaitEnv(config.reward, config.sim, scenario)
    try:
        walk = walk_policy(env, greedy_policy(agent, config.seed), budget)
    finally:
        env.close()
    x = np.asarray(walk.x)
    return float(x[-1] - x[-1 - SPEED_WINDOW]) / (SPEED_WINDOW * walk.transition_s)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("sweep_dir", type=Path)
    parser.add_argument("adapt_dir", type=Path)
    parser.add_argument("--budget", type=int, default=300)
    args = parser.parse_args()
    runs = planned_runs(args.sweep_dir)
    by_fault: dict[str, list[dict]] = defaultdict(list)
    for row in json.loads((args.adapt_dir / "adapt.json").read_text()):
        by_fault[row["fault"]].append(row)
    print(
        "| fault | from scratch, planned (nominal physics) | best known under each seed's "
        "physics | adapted | adapted / best known (seeds at 0.9 or more) "
        "| seeds adapted to 0.9 of the planned figure |"
    )
    print("|---|---|---|---|---|---|")
    for fault, rows in by_fault.items():
        agent, config = RunDir(runs[SAME_ROBOT.get(fault, fault)]).load_agent()
        tripod = rows[0]["healthy_tripod_m_s"]
        nominal = final_speed_m_s(agent, config, None, args.budget) / tripod
        rows = sorted(rows, key=lambda r: r["seed"])
        known = [
            final_speed_m_s(agent, config, unknown_physics(r["seed"]), args.budget) / tripod
            for r in rows
        ]
        adapted = [r["final_speed_m_s"] / tripod for r in rows]
        ratio = [a / k if k > STALLED else np.inf for a, k in zip(adapted, known, strict=True)]

        def listed(values: list[float]) -> str:
            return ", ".join("stalled" if np.isinf(v) else f"{v:.3f}" for v in values)

        print(
            f"| {fault} | {nominal:.3f} | {listed(known)} | {listed(adapted)} "
            f"| {listed(ratio)} ({sum(r >= 0.9 for r in ratio)} of {len(rows)}) "
            f"| {sum(a >= 0.9 * nominal for a in adapted)} of {len(rows)} |"
        )


if __name__ == "__main__":
    main()
