"""The learned gait against the scripted tripod, on the same model, from the same start."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import asdict, dataclass

import numpy as np

from hexagait.analysis.rollout import PolicyRun, gait_cycle, run_policy, scripted_policy
from hexagait.gaits import GAITS, cycle_states
from hexagait.sim.simulator import TransitionSimulator


@dataclass(frozen=True)
class WalkSummary:
    """How one policy walked from s0."""

    transitions: int
    distance_m: float
    speed_m_s: float
    heading_drift_deg: float
    sideways_drift_m: float
    max_tilt_deg: float
    falls: int
    body_contacts_after_standing: int
    cycle: tuple[int, ...]


def summarize(run: PolicyRun) -> WalkSummary:
    """Distance along +x, speed, drifts, tilt, falls and body contact once the robot stood up."""
    standing = np.flatnonzero(~run.body_contact)
    after = run.body_contact[standing[0] :] if len(standing) else run.body_contact
    return WalkSummary(
        transitions=run.transitions,
        distance_m=float(run.x[-1]),
        speed_m_s=run.speed_m_s(),
        heading_drift_deg=float(run.yaw_deg[-1]),
        sideways_drift_m=float(run.y[-1]),
        max_tilt_deg=float(run.tilt_deg.max()),
        falls=int(run.fallen.sum()),
        body_contacts_after_standing=int(after.sum()),
        cycle=gait_cycle(run.sensed, run.start),
    )


def tripod_from_s0() -> Callable[[int], int]:
    """The scripted tripod as a policy from s0: stand up in FBFBFB, then cycle."""
    cycle = cycle_states(GAITS["tripod"])
    return scripted_policy(cycle, prefix=(cycle[-1],))


@dataclass(frozen=True)
class Comparison:
    """Learned policy against the scripted tripod."""

    learned: WalkSummary
    tripod: WalkSummary

    @property
    def speed_ratio(self) -> float:
        """Learned speed over the tripod's."""
        return self.learned.speed_m_s / self.tripod.speed_m_s

    def as_dict(self) -> dict[str, object]:
        """Plain values, for JSON."""
        return {
            "learned": asdict(self.learned),
            "tripod": asdict(self.tripod),
            "speed_ratio": self.speed_ratio,
        }


def healthy_twin(simulator: TransitionSimulator) -> TransitionSimulator:
    """The simulator itself when no leg is broken, else one of the same robot with none."""
    if not simulator.faults:
        return simulator
    return TransitionSimulator(1, simulator.config, simulator.geometry)


def compare_with_tripod(
    simulator: TransitionSimulator, policy: Callable[[int], int], transitions: int = 120
) -> Comparison:
    """Both walk ``transitions`` transitions from s0; the tripod on the healthy robot.

    With broken legs the learned policy walks on them, and the reference stays
    the healthy robot's tripod (a broken leg's tripod hardly walks at all).
    """
    learned = summarize(run_policy(simulator, policy, transitions))
    tripod = summarize(run_policy(healthy_twin(simulator), tripod_from_s0(), transitions))
    return Comparison(learned, tripod)
