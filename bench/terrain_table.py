"""What walking a terrain table's draws at once saves: one cell, draw by draw against batched.

The terrain table (``hexagait terrain``) walks every gait on each draw of each
kind and level. This walks one cell (its draws, the scripted tripod and wave)
two ways in alternation, so that both see the same machine load: each draw in
a simulator of its own (its gaits as its robots: how the table walked before),
and every draw at once (``walk_terrains``: a robot a gait and draw, each on its
own ground). Prints each way's median time, their ratio, and whether the two
gave the same outcomes (they must: a robot's physics does not depend on the
others').

    python bench/terrain_table.py [--cell gaps:0.6] [--draws 20] [--transitions 120] [--rounds 3]
"""

from __future__ import annotations

import argparse
import statistics
import time

from hexagait.analysis.robustness import scripted_gait
from hexagait.analysis.terrain import walk_terrains
from hexagait.terrain import Terrain


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cell", default="gaps:0.6", help="KIND:LEVEL of the cell walked")
    parser.add_argument("--draws", type=int, default=20)
    parser.add_argument("--transitions", type=int, default=120)
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args()
    kind, level = args.cell.split(":")
    draws = [Terrain(kind, float(level), seed) for seed in range(args.draws)]
    gaits = [scripted_gait("tripod"), scripted_gait("wave")]
    times: dict[str, list[float]] = {"draw by draw": [], "all draws at once": []}
    outcomes = {}
    for _ in range(args.rounds):
        for way in times:
            began = time.perf_counter()
            if way == "draw by draw":
                walked = [walk_terrains([d], gaits, args.transitions)[0] for d in draws]
            else:
                walked = walk_terrains(draws, gaits, args.transitions)
            times[way].append(time.perf_counter() - began)
            outcomes[way] = walked
    print(f"{args.cell}: {args.draws} draws x {len(gaits)} gaits, {args.transitions} transitions")
    for way, spent in times.items():
        print(f"  {way:<18} {statistics.median(spent):7.2f} s (median of {args.rounds})")
    ratio = statistics.median(times["draw by draw"]) / statistics.median(times["all draws at once"])
    print(f"  speed of all at once / draw by draw: {ratio:.2f}")
    same = outcomes["draw by draw"] == outcomes["all draws at once"]
    print(f"  same outcomes: {'yes' if same else 'NO'}")
    if not same:
        raise SystemExit("the batched walks differ from the walks draw by draw")


if __name__ == "__main__":
    main()
