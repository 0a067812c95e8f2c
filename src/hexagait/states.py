"""Robot states, as the public API names them: the Eq. 1 codec and each state's statics.

A robot state is one of 3^6 = 729 integers, S = sum_{i=1..6} s_i * 3^(6-i), with
the legs in :data:`LEGS` order (L1 the most significant digit) and each digit a
:class:`LegState`. State 0 (all legs lifted) is the paper's start state s0.
The codec lives in ``hexagait.robot.codec``, the statics (centre of mass,
support polygon, McGhee and Frank's stability margin) in
``hexagait.robot.statics``; this module gathers them and describes states.
"""

from __future__ import annotations

import csv
import io
from collections.abc import Iterable
from dataclasses import dataclass

from hexagait.robot.codec import (
    DIGIT_WEIGHTS,
    N_STATES,
    check_index,
    decode,
    encode,
    parse_state,
    stance_legs,
    state_legs_table,
    state_string,
)
from hexagait.robot.geometry import DEFAULT_GEOMETRY, HexapodGeometry
from hexagait.robot.legs import LEGS, LegState
from hexagait.robot.statics import (
    center_of_mass_m,
    stability_margin,
    stability_margins,
    support_polygon,
)

__all__ = [
    "DIGIT_WEIGHTS",
    "LEGS",
    "N_STATES",
    "LegState",
    "StateInfo",
    "center_of_mass_m",
    "decode",
    "encode",
    "parse_state",
    "stability_margin",
    "stability_margins",
    "stance_legs",
    "state_info",
    "state_legs_table",
    "state_string",
    "states_csv",
    "support_polygon",
]


@dataclass(frozen=True)
class StateInfo:
    """One row of the state table."""

    index: int
    legs: str
    stance: tuple[str, ...]
    stability_margin_m: float


def state_info(index: int, geometry: HexapodGeometry = DEFAULT_GEOMETRY) -> StateInfo:
    """Legs, stance set and stability margin of one state."""
    return StateInfo(
        index=check_index(index),
        legs=state_string(index),
        stance=stance_legs(index),
        stability_margin_m=stability_margin(index, geometry),
    )


def states_csv(indices: Iterable[int]) -> str:
    """States as CSV: index, letters, each leg, stance count and legs, margin."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(["index", "legs", *LEGS, "n_stance", "stance", "stability_margin_m"])
    for row in map(state_info, indices):
        leg_names = [s.name for s in decode(row.index)]
        writer.writerow(
            [
                row.index,
                row.legs,
                *leg_names,
                len(row.stance),
                " ".join(row.stance),
                row.stability_margin_m,
            ]
        )
    return buffer.getvalue()
