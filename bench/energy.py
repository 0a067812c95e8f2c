"""What gaits cost: speed, cost of transport, servo work and foot friction a metre, slip.

Walks the scripted tripod, tetrapod and wave (whole cycles, about 120
transitions, from rest in each cycle's first state), the full space's optima
found by ``hexagait optimum --space full`` (fastest, most rewarded, and most
rewarded under the efficient rules; 120 transitions), and the greedy gait of
each run directory given (120 transitions from s0, as ``hexagait evaluate``
walks it), and prints one markdown row each (docs/results.md, "What a gait
costs"), the electrical cost of transport of the AX-12A motor model among them.

    python bench/energy.py [RUN ...]
"""

from __future__ import annotations

import sys

from hexagait.env import HexapodGaitEnv
from hexagait.gaits import GAITS, cycle_states, scripted_policy
from hexagait.learning.agent import greedy_policy
from hexagait.learning.rundir import RunDir
from hexagait.states import parse_state
from hexagait.walk import Walk, summarize, walk_policy

TRANSITIONS = 120
OPTIMA = {
    "full-space sliding optimum (fastest)": "LFBBFB>FBFLBF>BLFFLB",
    "full-space most rewarded": "LFBBFF>FBFLBF>BLFFLB",
    "full-space most rewarded under the efficient rules": "LBFFBB>FLBBLF>BFFLFB",
}


def row(name: str, walk: Walk, tripod_m_s: float | None) -> tuple[str, float]:
    """A gait's markdown row and its speed."""
    s = summarize(walk)
    d = s.distance_m
    ratio = 1.0 if tripod_m_s is None else s.speed_m_s / tripod_m_s
    cot = "-" if s.cost_of_transport is None else f"{s.cost_of_transport:.2f}"
    drawn = (
        "-" if s.electrical_cost_of_transport is None else f"{s.electrical_cost_of_transport:.1f}"
    )
    return (
        f"| {name} | {s.speed_m_s:.4f} | {ratio:.3f} | {cot} | {drawn} | "
        f"{s.positive_work_j / d:.0f} | {s.friction_work_j / d:.1f} | "
        f"{1000 * walk.foot_slip_m.sum() / d:.0f} | {s.heading_drift_deg:+.1f} |",
        s.speed_m_s,
    )


def main(runs: list[str]) -> None:
    print(
        "| gait | m/s | / tripod | cost of transport | electrical cost of transport "
        "| servo work J/m | foot friction J/m | foot slip mm/m | heading drift deg |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    env = HexapodGaitEnv()
    tripod_m_s = None
    for name in ("tripod", "tetrapod", "wave"):
        cycle = cycle_states(GAITS[name])
        walked = TRANSITIONS // len(cycle) * len(cycle)
        line, speed = row(
            f"scripted {name}",
            walk_policy(env, scripted_policy(cycle), walked, cycle[-1]),
            tripod_m_s,
        )
        tripod_m_s = tripod_m_s or speed
        print(line)
    for name, text in OPTIMA.items():
        cycle = tuple(parse_state(s) for s in text.split(">"))
        walk = walk_policy(env, scripted_policy(cycle[1:] + cycle[:1]), TRANSITIONS, cycle[0])
        print(row(f"{name} {text}", walk, tripod_m_s)[0])
    for run in runs:
        agent, config = RunDir(run).load_agent()
        learned = HexapodGaitEnv(config.reward, config.sim, config.scenario)
        walk = walk_policy(learned, greedy_policy(agent, config.seed), TRANSITIONS)
        print(row(run.rstrip("/").rsplit("/", 1)[-1], walk, tripod_m_s)[0])


if __name__ == "__main__":
    main(sys.argv[1:])
