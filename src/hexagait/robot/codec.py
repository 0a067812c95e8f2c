"""The paper's Eq. 1: robot states as integers, and back to six leg states.

A robot state is one of 3^6 = 729 integers, S = sum_{i=1..6} s_i * 3^(6-i), with
the legs in :data:`LEGS` order (L1 the most significant digit) and each digit a
:class:`LegState`. State 0 (all legs lifted) is the paper's start state s0.

Worked example: L1..L3 = FRONT, BACK, FRONT and R1..R3 = BACK, FRONT, BACK give
digits 1 2 1 2 1 2, so S = 1*243 + 2*81 + 1*27 + 2*9 + 1*3 + 2 = 455 ("FBFBFB").
"""

from __future__ import annotations

import functools
from collections.abc import Sequence

import numpy as np

from hexagait.robot.legs import LEGS, N_LEG_STATES, N_LEGS, LegState

N_STATES = N_LEG_STATES**N_LEGS
"""Number of robot states, 729."""

DIGIT_WEIGHTS = N_LEG_STATES ** np.arange(N_LEGS - 1, -1, -1)
"""Place value of each leg's digit in Eq. 1: 243, 81, 27, 9, 3, 1."""


def check_index(index: int) -> int:
    """The index as an int, or a ValueError when it is no state."""
    index = int(index)
    if not 0 <= index < N_STATES:
        raise ValueError(f"state {index} is out of range 0..{N_STATES - 1}")
    return index


def encode(legs: Sequence[int | LegState]) -> int:
    """Robot state index of six leg states, by Eq. 1."""
    if len(legs) != N_LEGS:
        raise ValueError(f"a robot state has {N_LEGS} leg states, got {len(legs)}")
    digits = [int(s) for s in legs]
    if any(not 0 <= d < N_LEG_STATES for d in digits):
        raise ValueError(f"leg states must be 0, 1 or 2, got {digits}")
    return int(np.dot(digits, DIGIT_WEIGHTS))


def decode(index: int) -> tuple[LegState, ...]:
    """Six leg states of a robot state index, in :data:`LEGS` order."""
    row = state_legs_table()[check_index(index)]
    return tuple(LegState(int(d)) for d in row)


@functools.cache
def state_legs_table() -> np.ndarray:
    """Leg states of every robot state, shape (729, 6), dtype int8; row S is decode(S)."""
    index = np.arange(N_STATES)
    table = (index[:, None] // DIGIT_WEIGHTS[None, :]) % N_LEG_STATES
    table = table.astype(np.int8)
    table.setflags(write=False)
    return table


def state_string(index: int) -> str:
    """Compact name of a state, one letter a leg (L, F, B) in :data:`LEGS` order."""
    return "".join(s.letter for s in decode(index))


def parse_state(text: str) -> int:
    """State index from an integer string (``"455"``) or leg letters (``"FBFBFB"``)."""
    text = text.strip()
    if text.isdigit():
        return check_index(int(text))
    letters = {s.letter: s for s in LegState}
    upper = text.upper()
    if len(upper) != N_LEGS or any(ch not in letters for ch in upper):
        raise ValueError(
            f"state {text!r} is neither an index 0..{N_STATES - 1} nor six letters of L, F, B"
        )
    return encode([letters[ch] for ch in upper])


def stance_legs(index: int) -> tuple[str, ...]:
    """Names of the legs on the ground (FRONT or BACK) in a state."""
    return tuple(name for name, s in zip(LEGS, decode(index), strict=True) if s != LegState.LIFTED)
