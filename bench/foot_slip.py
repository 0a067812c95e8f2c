"""Foot slip of the scripted tripod and of the full space's fast five-legged gaits.

Each cycle is walked 20 times on the dynamic model, commanding the next state
of the cycle, from rest in its first state; the slip (the ground distance a
foot moves while loaded) is averaged over the last 10 cycles. Prints the
table of docs/results.md ("the fast five-legged gaits do not slide").

    python bench/foot_slip.py
"""

from __future__ import annotations

from hexagait.analysis.gait import foot_slip
from hexagait.env import HexapodGaitEnv
from hexagait.gaits import GAITS, cycle_states, scripted_policy
from hexagait.robot.legs import LEGS
from hexagait.scenario import Scenario
from hexagait.states import parse_state
from hexagait.walk import walk_policy

CYCLES = 20
GAITS_MEASURED = (
    ("scripted tripod, healthy robot", (), cycle_states(GAITS["tripod"])),
    ("paper preset seed 0", ("L2:missing",), "FLBLBF>BLFFLB>FLBBBL"),
    ("straight seeds 0, 3, 4", ("L2:missing",), "FLBLBF>BLBBLB>FLBBBL"),
)


def main() -> None:
    tripod_speed = None
    print("| gait | speed / tripod | " + " | ".join(LEGS) + " | dragging transitions a cycle |")
    print("|---|---|" + "---|" * len(LEGS) + "---|")
    for name, faults, cycle in GAITS_MEASURED:
        states = [parse_state(s) for s in cycle.split(">")] if isinstance(cycle, str) else cycle
        scenario = Scenario.build(list(faults))
        env = HexapodGaitEnv("forward", scenario=scenario)
        # From each state, command the next one; the tripod's list ends at its start state.
        actions = states if not isinstance(cycle, str) else [*states[1:], states[0]]
        start = states[-1] if not isinstance(cycle, str) else states[0]
        walk = walk_policy(env, scripted_policy(actions), CYCLES * len(states), start)
        half = CYCLES // 2 * len(states)
        speed = walk.speed_m_s(skip=half)
        tripod_speed = tripod_speed or speed
        slip = foot_slip(walk.foot_slip_m[half:], len(states))
        legs = " | ".join(
            "-" if leg in scenario.legs_with("missing") else f"{m * 1e3:.1f}"
            for leg, m in zip(LEGS, slip["per_cycle_m"], strict=True)
        )
        print(
            f"| {name} | {speed / tripod_speed:.3f} | {legs} | "
            f"{slip['dragging_transitions_per_cycle']:g} |"
        )
        env.close()


if __name__ == "__main__":
    main()
