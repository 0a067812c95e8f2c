"""The cost of physics variations: a vector-env step with every robot in its own world.

Times 64 robots stepping the scripted tripod with the scenario's physics
(one shared model) and with a drawn variation each (a model a robot,
latency-shifted controls, touch noise), interleaved in the same process;
prints the ratio of their medians.

    python bench/physics_variations.py [--robots 64] [--steps 40] [--repeats 5]
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from hexagait.analysis.robustness import draw_variations
from hexagait.env import HexapodGaitVectorEnv
from hexagait.gaits import GAITS, cycle_states


def seconds_per_step(env: HexapodGaitVectorEnv, options: dict, steps: int) -> float:
    """Wall time of one step, from a reset in FBFBFB, walking the tripod."""
    cycle = cycle_states(GAITS["tripod"])
    env.reset(seed=0, options={"state": cycle[-1], **options})
    began = time.perf_counter()
    for step in range(steps):
        env.step(np.full(env.num_envs, cycle[step % len(cycle)]))
    return (time.perf_counter() - began) / steps


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robots", type=int, default=64)
    parser.add_argument("--steps", type=int, default=40)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    env = HexapodGaitVectorEnv(args.robots, "fuzzy")
    varied = {"physics": draw_variations(args.robots, 0)}
    seconds_per_step(env, varied, 2)  # rest states of every variation, computed once
    shared, own = [], []
    for _ in range(args.repeats):
        shared.append(
            seconds_per_step(env, {"physics": [env.scenario.physics] * args.robots}, args.steps)
        )
        own.append(seconds_per_step(env, varied, args.steps))
    env.close()
    a, b = statistics.median(shared), statistics.median(own)
    print(
        f"{args.robots} robots: shared physics {a * 1e3:.1f} ms a step, "
        f"a variation each {b * 1e3:.1f} ms; ratio {b / a:.3f}"
    )


if __name__ == "__main__":
    main()
