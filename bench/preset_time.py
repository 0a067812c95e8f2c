"""How long a preset takes to learn, against the default preset's training in the same run.

Each robot (healthy, and each ``--fault``) is trained by the default preset and
by the others given, one after another in this process, with the same seed,
through the one pipeline (``hexagait.pipeline.run``: the learner, and the
planner where a preset asks for one), and its greedy gait walked 120
transitions from s0. Prints one row a preset and robot: wall time, the ratio
of that time to the default preset's on the same robot, and the gait's speed
against the healthy tripod.

    python bench/preset_time.py --preset free --fault none --fault L3:missing

``--iterations`` gives every preset that budget instead of its own. A run's
searches run side by side, one worker a core, as ``hexagait train`` runs them
(``HEXAGAIT_SEARCH_WORKERS``, where it is not set).
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from hexagait import pipeline
from hexagait.learning.config import preset_config
from hexagait.pool import search_on_every_core
from hexagait.scenario import Scenario

HEALTHY_TRIPOD_M_S = 0.0745
"""The healthy robot's scripted tripod, for the speed column (docs/results.md)."""


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--preset", action="append", default=None)
    parser.add_argument("--fault", action="append", default=None)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--iterations", type=int, default=None, help="default: each preset's")
    args = parser.parse_args()
    search_on_every_core()
    presets = ["default", *(p for p in args.preset or ["free"] if p != "default")]
    faults = args.fault or ["none"]
    print("| robot | preset | wall s | against the default's | learned / healthy tripod |")
    print("|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as folder:
        for fault in faults:
            scenario = Scenario.build([] if fault == "none" else fault.split(","))
            reference = None
            for preset in presets:
                config = preset_config(
                    preset, seed=args.seed, scenario=scenario, iterations=args.iterations
                )
                start = time.perf_counter()
                result = pipeline.run(config, Path(folder) / f"{preset}-{fault}", evaluate=True)
                wall_s = time.perf_counter() - start
                reference = reference or wall_s
                speed = result.evaluation["learned"]["speed_m_s"] / HEALTHY_TRIPOD_M_S
                print(
                    f"| {fault} | {preset} | {wall_s:.0f} | {wall_s / reference:.2f} "
                    f"| {speed:.3f} |",
                    flush=True,
                )


if __name__ == "__main__":
    main()
