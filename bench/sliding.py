"""The full space's sliding gait against the tripod under other contact physics.

`hexagait optimum --space full` finds LFBBFB>FBFLBF>BLFFLB, a 3-transition
cycle that carries the body almost a whole stroke each transition by
dragging feet forward on the ground while others stroke back. Is that a
soft-contact artefact? Each row walks both gaits 10 cycles from rest in
their first state (commanding the next state of the cycle) under one
setting of MuJoCo's contact model, and prints their speeds, the ratio, and
each gait's cost of transport and friction losses. Speeds are ratios
measured in the same process; nothing here is timed.

    python bench/sliding.py
"""

from __future__ import annotations

from collections.abc import Callable

import mujoco
import numpy as np

from hexagait.gaits import GAITS, cycle_states
from hexagait.scenario import Physics, Scenario
from hexagait.sim.config import SimConfig
from hexagait.sim.simulator import TransitionSimulator
from hexagait.states import parse_state
from hexagait.walk import cost_of_transport

CYCLES = 10
SLIDING = tuple(parse_state(s) for s in ("LFBBFB", "FBFLBF", "BLFFLB"))
TRIPOD = tuple(cycle_states(GAITS["tripod"]))


def _noslip(model: mujoco.MjModel) -> None:
    model.opt.noslip_iterations = 10


def _stiff_contacts(model: mujoco.MjModel) -> None:
    model.geom_solref[:, 0] = 0.005  # contact time constant (MuJoCo's default 0.02 s)


SETTINGS: dict[str, tuple[SimConfig, Physics, Callable[[mujoco.MjModel], None] | None]] = {
    "today's options": (SimConfig(), Physics(), None),
    "noslip solver, 10 iterations": (SimConfig(), Physics(), _noslip),
    "noslip + elliptic cone": (SimConfig(cone="elliptic"), Physics(), _noslip),
    "friction 0.5": (SimConfig(), Physics(friction=0.5), None),
    "friction 1.5": (SimConfig(), Physics(friction=1.5), None),
    "contact solref 0.005": (SimConfig(), Physics(), _stiff_contacts),
}


def walk_both(
    config: SimConfig, physics: Physics, change: Callable[[mujoco.MjModel], None] | None
) -> list[dict[str, float]]:
    """The tripod (robot 0) and the sliding gait (robot 1): speed, cost of transport,
    friction work a metre."""
    scenario = Scenario().with_physics(physics)
    sim = TransitionSimulator(2, config, scenario)
    if change is not None:  # a MuJoCo option the simulator does not expose: the model itself
        change(sim.model)
        sim._rest.clear()  # rest poses settle again under the changed contacts
    cycles = (TRIPOD, SLIDING)
    sim.reset(np.arange(2), np.array([c[0] for c in cycles]))
    x0 = sim.physics[:, 1].copy()
    positive = np.zeros(2)
    friction = np.zeros(2)
    steps = CYCLES * 12  # 12: both cycle lengths divide it
    for t in range(steps):
        m = sim.step(np.array([c[(t + 1) % len(c)] for c in cycles]))
        positive += m.positive_work_j
        friction += m.friction_work_j
    distance = m.x - x0
    duration_s = steps * config.transition_s
    return [
        {
            "speed_m_s": float(distance[i] / duration_s),
            "cot": cost_of_transport(positive[i], scenario.total_mass_kg, distance[i]) or np.nan,
            "friction_j_m": float(friction[i] / distance[i]),
        }
        for i in range(2)
    ]


def main() -> None:
    print(
        "| setting | tripod m/s | sliding m/s | ratio | tripod CoT | sliding CoT "
        "| friction J/m tripod | sliding |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for name, (config, physics, change) in SETTINGS.items():
        tripod, sliding = walk_both(config, physics, change)
        print(
            f"| {name} | {tripod['speed_m_s']:.4f} | {sliding['speed_m_s']:.4f} | "
            f"{sliding['speed_m_s'] / tripod['speed_m_s']:.2f} | {tripod['cot']:.2f} | "
            f"{sliding['cot']:.2f} | {tripod['friction_j_m']:.1f} | {sliding['friction_j_m']:.1f} |"
        )


if __name__ == "__main__":
    main()
