"""A broken robot's four searches side by side in worker processes, against one after another.

The planner searches a robot and its mirror image, as sensed and in the free
gait's frame, before it walks a candidate (``planner._search_ahead``). Each
search is mostly Karp's rounds and single-robot walks on one core, so the
command line runs them in worker processes, one a core. This times the four
searches of the default preset's run one after another in this process
(``_searched_anew``) against side by side (``_search_ahead``, one worker a
core), alternately, and checks that both found the same cycles.

    python bench/search_ahead.py [--fault L3:missing] [--rounds 1] [--sensed]

``--sensed``: the two searches as sensed only (the robot and its mirror image).
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

from hexagait.analysis import planner
from hexagait.learning.config import FREE_FRAME_SIM, preset_config
from hexagait.scenario import Scenario


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fault", action="append", help="default: L3:missing")
    parser.add_argument("--rounds", type=int, default=1)
    parser.add_argument("--sensed", action="store_true", help="not in the free gait's frame")
    args = parser.parse_args()
    faults = args.fault or ["L3:missing"]
    config = preset_config("default", scenario=Scenario.build(faults=faults))
    robots = [
        planner._searched_robot(config, mirrored, frame)
        for frame in ((None,) if args.sensed else (None, FREE_FRAME_SIM))
        for mirrored in planner._images(config)
    ]
    workers = os.cpu_count() or 1
    os.environ[planner.SEARCH_WORKERS_VARIABLE] = str(workers)
    times: dict[str, list[float]] = {"one after another": [], "side by side": []}
    found: dict[str, list[object]] = {}
    for _ in range(args.rounds):
        began = time.perf_counter()
        found["one after another"] = [planner._searched_anew(r)[1] for r in robots]
        times["one after another"].append(time.perf_counter() - began)
        planner._searched.clear()
        began = time.perf_counter()
        planner._search_ahead(robots)
        times["side by side"].append(time.perf_counter() - began)
        found["side by side"] = [planner._search(r)[1] for r in robots]
        planner._searched.clear()
    (before, t0), (now, t1) = ((name, statistics.median(t)) for name, t in times.items())
    print(f"{', '.join(faults)}: {len(robots)} searches, {workers} workers")
    print(f"  {before}: {t0:.1f} s;  {now}: {t1:.1f} s;  speed ratio {t0 / t1:.2f}")
    same = repr(found["one after another"]) == repr(found["side by side"])
    print(f"  same cycles: {'yes' if same else 'NO'}")
    if not same:
        raise SystemExit("the two ways found different cycles")


if __name__ == "__main__":
    main()
