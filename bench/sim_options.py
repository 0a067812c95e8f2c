"""Profile the simulator's physics options: speed against fidelity of the scripted tripod.

For each option set, runs 64 robots walking the tripod for 6 cycles (one
rollout call a transition) and prints transitions per second as a ratio to the
default configuration measured in the same process, with the tripod's stride
efficiency, heading drift and maximum tilt, and the heading change of standing
up from s0 (which a symmetric robot should not have).

    python bench/sim_options.py [--robots 64] [--cycles 6]
"""

from __future__ import annotations

import argparse
import dataclasses
import time

import numpy as np

from hexagait.gaits import GAITS, cycle_states
from hexagait.sim.config import SimConfig
from hexagait.sim.simulator import TransitionSimulator
from hexagait.states import parse_state

ROBOTS = 64
CYCLES = 6

VARIANTS: dict[str, dict[str, object]] = {
    "default": {},
    "timestep 2 ms": {"timestep_s": 0.002},
    "timestep 4 ms": {"timestep_s": 0.004},
    "timestep 8 ms": {"timestep_s": 0.008},
    "elliptic cone": {"cone": "elliptic"},
    "euler integrator": {"integrator": "euler"},
    "solver iterations 50": {"solver_iterations": 50, "ls_iterations": 20},
    "solver iterations 5": {"solver_iterations": 5, "ls_iterations": 5},
}


def profile(config: SimConfig, robots: int = ROBOTS, cycles: int = CYCLES) -> dict[str, float]:
    """Speed and tripod fidelity of one configuration."""
    sim = TransitionSimulator(robots, config)
    standup = sim.step(np.full(robots, parse_state("FBFBFB")))
    start_x, start_yaw = standup.x.copy(), standup.yaw_deg.copy()
    cycle = cycle_states(GAITS["tripod"])
    tilt = 0.0
    elapsed = float("inf")
    for _ in range(cycles):
        began = time.perf_counter()
        for action in cycle:
            m = sim.step(np.full(robots, action))
            tilt = max(tilt, float(m.tilt_deg.max()))
        elapsed = min(elapsed, time.perf_counter() - began)  # best cycle: least disturbed
    strokes = cycles * 2
    return {
        "transitions_per_s": robots * len(cycle) / elapsed,
        "stride_efficiency": float(np.mean(m.x - start_x)) / (strokes * sim.geometry.stroke_m),
        "drift_deg": float(np.mean(m.yaw_deg - start_yaw)),
        "tilt_deg": tilt,
        "standup_turn_deg": float(standup.turn_deg[0]),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robots", type=int, default=ROBOTS)
    parser.add_argument("--cycles", type=int, default=CYCLES, help="tripod cycles a variant")
    args = parser.parse_args()
    base = SimConfig()
    profile(base, args.robots, args.cycles)  # warm-up: caches, thread pool, CPU clocks
    reference = profile(base, args.robots, args.cycles)["transitions_per_s"]
    print(
        f"{'variant':24s} {'speed ratio':>11s} {'stride eff':>10s} {'drift deg':>9s}"
        f" {'tilt deg':>8s} {'stand-up turn deg':>17s}"
    )
    for name, change in VARIANTS.items():
        result = profile(dataclasses.replace(base, **change), args.robots, args.cycles)
        print(
            f"{name:24s} {result['transitions_per_s'] / reference:11.2f}"
            f" {result['stride_efficiency']:10.3f} {result['drift_deg']:9.2f}"
            f" {result['tilt_deg']:8.2f} {result['standup_turn_deg']:17.2f}"
        )
    print(f"reference: default at {reference:,.0f} transitions/s ({args.robots} robots)")


if __name__ == "__main__":
    main()
