"""Scripted reference gaits in three-state terms, run through the environment.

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

from dataclasses import asdict, dataclass

import numpy as np

from hexagait.env import HexapodGaitEnv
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


def strokes_per_cycle(gait: tuple[str, ...]) -> int:
    """Transitions of the cycle in which some foot on the ground moves FRONT -> BACK."""
    states = cycle_states(gait)
    legs = state_legs_table()
    count = 0
    for before, after in zip([states[-1], *states[:-1]], states, strict=True):
        count += bool(np.any((legs[before] == LegState.FRONT) & (legs[after] == LegState.BACK)))
    return count


@dataclass(frozen=True)
class GaitSummary:
    """How a gait walked in the environment."""

    gait: str
    cycles: int
    transitions: int
    distance_m: float
    speed_m_s: float
    body_lengths_per_cycle: float
    stride_efficiency: float
    heading_drift_deg: float
    sideways_drift_m: float
    max_tilt_deg: float
    falls: int
    sensed_mismatches: int

    def as_dict(self) -> dict[str, float | int | str]:
        """Plain values, for JSON."""
        return asdict(self)


def run_gait(
    env: HexapodGaitEnv, name: str, cycles: int = 20, reverse: bool = False
) -> GaitSummary:
    """Walk a scripted gait in a :class:`hexagait.env.HexapodGaitEnv` from rest in its start state.

    Distance is measured along world +x; heading drift is the heading change
    from start to end.
    """
    if name not in GAITS:
        raise ValueError(f"unknown gait {name!r}; one of {', '.join(GAITS)}")
    if cycles < 1:
        raise ValueError(f"cycles must be at least 1, got {cycles}")
    cycle = cycle_states(GAITS[name], reverse)
    _, info = env.reset(options={"state": cycle[-1]})
    start_x, start_y, start_yaw = info["x"], info["y"], info["yaw_deg"]
    falls = mismatches = 0
    max_tilt = 0.0
    yaw = start_yaw
    for _ in range(cycles):
        for action in cycle:
            _, _, terminated, _, info = env.step(action)
            max_tilt = max(max_tilt, info["tilt_deg"])
            mismatches += info["sensed_state"] != action
            yaw = info["yaw_deg"]
            if terminated:
                falls += 1
                env.reset(options={"state": cycle[-1]})
    geometry = env.geometry
    transitions = cycles * len(cycle)
    distance = info["x"] - start_x
    duration_s = transitions * env.config.transition_s
    return GaitSummary(
        gait=name + (" reversed" if reverse else ""),
        cycles=cycles,
        transitions=transitions,
        distance_m=distance,
        speed_m_s=distance / duration_s,
        body_lengths_per_cycle=distance / cycles / geometry.body_length_m,
        stride_efficiency=distance / (cycles * strokes_per_cycle(GAITS[name]) * geometry.stroke_m),
        heading_drift_deg=yaw - start_yaw,
        sideways_drift_m=info["y"] - start_y,
        max_tilt_deg=max_tilt,
        falls=falls,
        sensed_mismatches=int(mismatches),
    )
