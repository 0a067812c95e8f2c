"""The robot's six legs and the three discrete states each can be in."""

from __future__ import annotations

from enum import IntEnum


class LegState(IntEnum):
    """Discrete state of one leg, the digits of the paper's Eq. 1.

    LIFTED is 0 so that "all legs lifted" is robot state 0, the paper's s0.
    """

    LIFTED = 0
    FRONT = 1
    BACK = 2

    @property
    def letter(self) -> str:
        """One-letter code (L, F, B) used in compact state strings."""
        return self.name[0]


LEGS: tuple[str, ...] = ("L1", "L2", "L3", "R1", "R2", "R3")
"""Leg names: left front, middle, rear, then right; the order of Eq. 1's digits."""

N_LEGS = len(LEGS)
N_LEG_STATES = len(LegState)
