"""Scripted reference gaits in three-state terms, and policies that play a script.

A gait is a cycle of robot states, each written as leg letters in LEGS order
(L1 L2 L3 R1 R2 R3). The cycle's last state is where it starts: the robot is
reset standing there, then commanded through the cycle.

- tripod: tripods A = {L1, R2, L3} and B = {R1, L2, R3}; (A, B) goes
  (FRONT, BACK) -> (BACK, LIFTED) -> (BACK, FRONT) -> (LIFTED, BACK) ->
  (FRONT, BACK): four transitions, two propulsive strokes.
- tetrapod: leg pairs {L3, R2}, {L2, R1}, {L1, R3} recover one pair at a time,
  then all six stroke together: five transitions, one stroke, four feet down.
- wave: legs recover one at a time, rear to front, left then right, the next
  lifting as the last lands; then all six stroke: eight transitions, one stroke.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from hexagait.robot.legs import LegState
from hexagait.states import parse_state, state_legs_table

GAITS: dict[str, tuple[str, ...]] = {
    "tripod": ("BLBLBL", "BFBFBF", "LBLBLB", "FBFBFB"),
    "tetrapod": ("BBLBLB", "BLFLFB", "LFFFFL", "FFFFFF", "BBBBBB"),
    "wave": ("BBLBBB", "BLFBBB", "LFFBBB", "FFFBBL", "FFFBLF", "FFFLFF", "FFFFFF", "BBBBBB"),
}


def cycle_states(gait: tuple[str, ...], reverse: bool = False) -> list[int]:
    """State indices of a cycle, ending at its start state; reversed walks backwards."""
    states = [parse_state(s) for s in gait]
    if reverse:
        states = [*states[-2::-1], states[-1]]
    return states


def cycle_actions(visited: Sequence[int]) -> list[int]:
    """A walked cycle (its states in visiting order, the first where it starts) as the
    actions that command it, ending where it starts (as :func:`cycle_states` gives them)."""
    return [*visited[1:], visited[0]]


def strokes_per_cycle(states: Sequence[int]) -> int:
    """Transitions of a cycle of state indices (ending where it starts, as
    :func:`cycle_states` gives them) in which some foot on the ground moves FRONT -> BACK."""
    legs = state_legs_table()
    count = 0
    for before, after in zip([states[-1], *states[:-1]], states, strict=True):
        count += bool(np.any((legs[before] == LegState.FRONT) & (legs[after] == LegState.BACK)))
    return count


def scripted_policy(actions: Sequence[int], prefix: Sequence[int] = ()) -> Callable[[int], int]:
    """A policy that ignores the sensed state: ``prefix`` once, then ``actions`` over and over."""
    script = list(prefix)
    loop = list(actions)
    step = {"n": 0}

    def policy(_: int) -> int:
        n = step["n"]
        step["n"] += 1
        return script[n] if n < len(script) else loop[(n - len(script)) % len(loop)]

    return policy


def gait_from_s0(name: str) -> Callable[[int], int]:
    """A scripted gait as a policy from s0: stand up in its start state, then cycle."""
    cycle = cycle_states(GAITS[name])
    return scripted_policy(cycle, prefix=(cycle[-1],))


def tripod_from_s0() -> Callable[[int], int]:
    """The scripted tripod as a policy from s0: stand up in FBFBFB, then cycle."""
    return gait_from_s0("tripod")
