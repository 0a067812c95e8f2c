"""Planned broken-robot gaits under physics they were not planned for: nominal against
domain-randomised planning.

For every robot that has a run in each folder (matched by faults and seed), both
kept gaits walk 120 transitions from s0 under the same 200 physics variations
(``hexagait robustness``'s draws and its success: no fall, 0.8 of the gait's
nominal speed, heading within 10 deg). One Markdown row a robot: success rate,
and the mean speed along +x over the variations (a fall: nowhere) against the
healthy scripted tripod's nominal speed, for each folder's gait.

    hexagait train --preset default --fault L3:missing --randomize-physics \\
        --planner search --out runs/planned-dr/L3-missing        # and so on
    python bench/planned_robustness.py runs/planned-final runs/planned-dr [--variations 200]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from hexagait.analysis.robustness import (
    draw_variations,
    gait_of_run,
    scripted_gait,
    succeeded,
    walk_variations,
)
from hexagait.learning.rundir import RunDir

VARIATIONS = 200
TRANSITIONS = 120


def runs_by_robot(folder: Path) -> dict[tuple[tuple[str, ...], int], Path]:
    """Each finished run in ``folder`` by (faults, seed)."""
    runs = {}
    for path in sorted(p for p in folder.iterdir() if (p / "agent.npz").is_file()):
        config = RunDir(path).load_config()
        runs[(config.scenario.fault_strings, config.seed)] = path
    return runs


def measured(run: Path, variations: list) -> tuple[float, float, float]:
    """The run's kept gait: nominal speed, and under ``variations`` success rate and
    mean +x speed (m/s)."""
    walked = walk_variations(gait_of_run(run), variations, TRANSITIONS)
    speed, fell = walked["speed_m_s"][1:], walked["fallen"][1:]
    return (
        float(walked["speed_m_s"][0]),
        float(succeeded(walked).mean()),
        float(np.mean(np.where(fell, 0.0, speed))),
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("nominal", type=Path, help="runs planned on the nominal model")
    parser.add_argument("randomised", type=Path, help="runs trained --randomize-physics")
    parser.add_argument("--variations", type=int, default=VARIATIONS)
    args = parser.parse_args()
    variations = draw_variations(args.variations, 0)
    tripod = walk_variations(scripted_gait(), variations, TRANSITIONS)["speed_m_s"][0]
    nominal, randomised = runs_by_robot(args.nominal), runs_by_robot(args.randomised)
    print(
        f"{args.variations} physics variations (seed 0), {TRANSITIONS} transitions from s0; "
        f"speed: mean along +x under them, against the tripod's nominal {tripod:.4f} m/s"
    )
    print(
        "| robot | seed | nominal speed / tripod: nominal planning | domain-randomised | "
        "success: nominal planning | domain-randomised | "
        "speed under the draws / tripod: nominal planning | domain-randomised |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for key in sorted(nominal.keys() & randomised.keys()):
        (a_nominal, a_rate, a_speed), (b_nominal, b_rate, b_speed) = (
            measured(runs[key], variations) for runs in (nominal, randomised)
        )
        faults, seed = key
        print(
            f"| {', '.join(faults) or 'healthy'} | {seed} | {a_nominal / tripod:.3f} | "
            f"{b_nominal / tripod:.3f} | {a_rate:.1%} | {b_rate:.1%} | "
            f"{a_speed / tripod:.3f} | {b_speed / tripod:.3f} |",
            flush=True,
        )


if __name__ == "__main__":
    main()
