"""Run a policy (or a scripted sequence) on the dynamic model and record every transition."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from hexagait.sim.simulator import TransitionSimulator


@dataclass(frozen=True)
class PolicyRun:
    """One robot's transitions, each field shape (T,) (the start state is ``start``).

    ``sensed`` holds the state reached after each transition; ``commanded`` the
    action; poses are at the end of each transition.
    """

    start: int
    commanded: np.ndarray
    sensed: np.ndarray
    x: np.ndarray
    y: np.ndarray
    yaw_deg: np.ndarray
    tilt_deg: np.ndarray
    min_height: np.ndarray
    body_contact: np.ndarray
    fallen: np.ndarray
    unstable: np.ndarray
    transition_s: float

    @property
    def transitions(self) -> int:
        """Number of transitions run."""
        return len(self.commanded)

    def speed_m_s(self, skip: int = 0) -> float:
        """Mean +x speed after the first ``skip`` transitions (from the start pose when 0)."""
        x0 = 0.0 if skip == 0 else self.x[skip - 1]
        return float((self.x[-1] - x0) / ((self.transitions - skip) * self.transition_s))


_MEASURED = ("x", "y", "yaw_deg", "tilt_deg", "min_height", "body_contact", "fallen", "unstable")
"""Measurements a PolicyRun keeps from each transition."""


def run_policy(
    simulator: TransitionSimulator,
    policy: Callable[[int], int],
    transitions: int,
    start_state: int = 0,
) -> PolicyRun:
    """Reset robot 0 of ``simulator`` at rest in ``start_state`` and follow ``policy``.

    ``policy`` maps the sensed state to the commanded one. A fall does not
    stop the run (it is recorded); a diverged step resets the robot to s0.
    """
    sensed = int(simulator.reset(np.array([0]), np.array([start_state]))[0])
    rows: dict[str, list] = {k: [] for k in ("commanded", "sensed", *_MEASURED)}
    for _ in range(transitions):
        action = int(policy(sensed))
        m = simulator.step(np.array([action]))
        sensed = int(m.sensed_state[0])
        rows["commanded"].append(action)
        rows["sensed"].append(sensed)
        for key in _MEASURED:
            rows[key].append(getattr(m, key)[0])
    return PolicyRun(
        start=start_state,
        **{k: np.array(v) for k, v in rows.items()},
        transition_s=simulator.config.transition_s,
    )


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


def gait_cycle(sensed: list[int] | np.ndarray, start: int = 0) -> tuple[int, ...]:
    """The loop a deterministic walk settles into: states from a state's first repeat.

    Walks ``start, sensed[0], sensed[1], ...`` until a state repeats; the states
    from its first visit up to the repeat are the cycle, rotated to begin at its
    lowest state index so that the same loop always reads the same. Empty when
    no state repeats.
    """
    seen: dict[int, int] = {}
    sequence = [start, *[int(s) for s in sensed]]
    for position, state in enumerate(sequence):
        if state in seen:
            loop = sequence[seen[state] : position]
            first = loop.index(min(loop))
            return tuple(loop[first:] + loop[:first])
        seen[state] = position
    return ()
