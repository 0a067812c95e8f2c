"""Gait metrics of a cycle of states: duty factors, phases, class, stride, stability.

In three-state terms a leg is in *stance* during a transition when its foot is
on the ground at both ends of it, and in *swing* when it lifts, lands or stays
lifted. Its duty factor is its share of stance transitions over the cycle; its
phase is where in the cycle it lifts off (0 to 1, relative to L1).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from hexagait.facts import SLIP_THRESHOLD_M
from hexagait.robot.legs import LEGS, LegState
from hexagait.states import stability_margins, state_legs_table

GAIT_CLASSES = ("tripod", "tetrapod", "wave", "ripple", "free")

# Leg groups of the classical gaits, in LEGS indices (L1 L2 L3 R1 R2 R3 = 0..5).
_TRIPODS = ({0, 4, 2}, {3, 1, 5})
_TETRAPOD_PAIRS = ({2, 4}, {1, 3}, {0, 5})


@dataclass(frozen=True)
class GaitAnalysis:
    """What a cycle is, as a gait.

    Attributes
    ----------
    cycle_length:
        Transitions in the cycle.
    duty_factor:
        Per leg in LEGS order.
    phase:
        Per leg, lift-off position in the cycle relative to L1's (None: never lifts).
    gait_class:
        tripod, tetrapod, wave, ripple or free.
    swing_groups:
        Legs that swing together, as leg-name tuples.
    min_margin_m, mean_margin_m:
        Static stability margin of the cycle's states.
    """

    cycle_length: int
    duty_factor: tuple[float, ...]
    phase: tuple[float | None, ...]
    gait_class: str
    swing_groups: tuple[tuple[str, ...], ...]
    min_margin_m: float
    mean_margin_m: float

    def as_dict(self) -> dict[str, object]:
        """Plain values, for JSON (``-inf`` margins as ``None``)."""
        out = asdict(self)
        for key in ("min_margin_m", "mean_margin_m"):
            if not np.isfinite(out[key]):
                out[key] = None
        return out


def _swing_matrix(cycle: tuple[int, ...]) -> np.ndarray:
    """Bool (T, 6): leg i swings during transition t (from cycle[t] to cycle[t+1])."""
    legs = state_legs_table()[list(cycle)]
    after = np.roll(legs, -1, axis=0)
    return (legs == LegState.LIFTED) | (after == LegState.LIFTED)


def classify(
    swing: np.ndarray, phase: tuple[float | None, ...]
) -> tuple[str, tuple[frozenset[int], ...]]:
    """The gait class from which legs swing together, and those groups.

    tripod: the legs swing in the two tripods' groups; tetrapod: in the three
    diagonal pairs; wave and ripple: every leg swings on its own pattern,
    ripple when each left leg is half a cycle from its right partner, wave
    otherwise; free: anything else (including a cycle where no leg swings).
    """
    patterns: dict[bytes, set[int]] = {}
    for leg in range(len(LEGS)):
        if swing[:, leg].any():
            patterns.setdefault(swing[:, leg].tobytes(), set()).add(leg)
    groups = tuple(frozenset(g) for g in patterns.values())
    sets = set(groups)
    if sets == {frozenset(t) for t in _TRIPODS}:
        return "tripod", groups
    if sets == {frozenset(p) for p in _TETRAPOD_PAIRS}:
        return "tetrapod", groups
    if len(groups) == len(LEGS):
        half_apart = all(
            phase[i] is not None
            and phase[i + 3] is not None
            and np.isclose(abs(phase[i] - phase[i + 3]), 0.5)
            for i in range(3)
        )
        return ("ripple" if half_apart else "wave"), groups
    return "free", groups


def analyse_cycle(cycle: tuple[int, ...]) -> GaitAnalysis:
    """Duty factors, phases, class and stability of a gait cycle."""
    if not cycle:
        raise ValueError("an empty cycle has no gait")
    swing = _swing_matrix(cycle)
    length = len(cycle)
    duty = tuple(float(1.0 - swing[:, leg].mean()) for leg in range(len(LEGS)))
    legs = state_legs_table()[list(cycle)]
    after = np.roll(legs, -1, axis=0)
    lift_off = (legs != LegState.LIFTED) & (after == LegState.LIFTED)
    first = [
        int(np.flatnonzero(lift_off[:, i])[0]) if lift_off[:, i].any() else None for i in range(6)
    ]
    reference = first[0] if first[0] is not None else next((f for f in first if f is not None), 0)
    phase = tuple(None if f is None else float(((f - reference) % length) / length) for f in first)
    gait_class, groups = classify(swing, phase)
    margins = stability_margins()[list(cycle)]
    return GaitAnalysis(
        cycle_length=length,
        duty_factor=duty,
        phase=phase,
        gait_class=gait_class,
        swing_groups=tuple(tuple(LEGS[i] for i in sorted(g)) for g in groups),
        min_margin_m=float(margins.min()),
        mean_margin_m=float(margins.mean()),
    )


def stride(
    cycle: tuple[int, ...], speed_m_s: float, transition_s: float
) -> tuple[float | None, float]:
    """Stride length (metres a cycle; None if no leg ever lifts) and period (seconds)."""
    period_s = len(cycle) * transition_s
    if not _swing_matrix(cycle).any():
        return None, period_s
    return speed_m_s * period_s, period_s


def foot_slip(slip_m: np.ndarray, cycle_length: int) -> dict[str, object]:
    """Per leg, the ground distance moved while loaded per cycle, and the dragging transitions.

    ``slip_m`` (T, 6) covers whole cycles of ``cycle_length`` transitions.
    A transition drags a foot when that foot slips more than ``SLIP_THRESHOLD_M``.
    """
    cycles = max(1, len(slip_m) // cycle_length)
    dragging = slip_m > SLIP_THRESHOLD_M
    return {
        "threshold_m": SLIP_THRESHOLD_M,
        "per_cycle_m": (slip_m.sum(axis=0) / cycles).tolist(),
        "dragging_transitions_per_cycle": float(dragging.any(axis=1).sum() / cycles),
        "dragged_legs": [leg for leg, d in zip(LEGS, dragging.any(axis=0), strict=True) if d],
        "sliding": bool(dragging.any()),
    }
