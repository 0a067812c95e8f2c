"""A rule-file reward (fuzzy or crisp) applied to the simulator's measurements."""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from hexagait.sim.sensing import Measurements

FLOOR_CONDITIONS = ("fallen", "unstable", "body_on_floor")
"""Outcomes that earn the output's minimum unless the rule base takes them as inputs."""


class RuleEvaluator(Protocol):
    """What :class:`MeasuredReward` needs of a fuzzy or crisp rule base."""

    kind: str

    @property
    def input_names(self) -> tuple[str, ...]: ...

    @property
    def output_range(self) -> tuple[float, float]: ...

    def evaluate(self, inputs: dict[str, np.ndarray]) -> np.ndarray: ...


_INPUTS: dict[str, Callable[[Measurements], np.ndarray]] = {
    "forward": lambda m: m.progress,
    "lateral": lambda m: m.drift,
    "turn": lambda m: np.abs(m.turn_error_deg),
    "heading": lambda m: np.abs(m.heading_error_deg),
    "tilt": lambda m: m.ground_tilt_deg,
    "height": lambda m: m.min_height,
    "slip": lambda m: m.foot_slip_m.sum(axis=1),
    "work": lambda m: m.positive_work_j,
    "fallen": lambda m: m.fallen.astype(float),
    "unstable": lambda m: m.unstable.astype(float),
    "body_contact": lambda m: m.body_contact.astype(float),
    "body_on_floor": lambda m: m.body_on_floor.astype(float),
}
"""Each reward input a rule base may name, as read from a transition's measurements."""


def measured_inputs(m: Measurements, names: Iterable[str] | None = None) -> dict[str, np.ndarray]:
    """The reward inputs a rule base may name (or those ``names`` gives), from a
    transition's measurements; only those asked for are read, as the servos' work and
    the feet's slip are computed where read.

    ``forward`` (metres of progress along the walking command: straight ahead,
    along the start heading; turning in place, the arc turned at the turn
    radius), ``lateral`` (metres of translation off the command), ``turn``
    (|degrees| of heading change off the command), ``heading`` (|degrees| of
    heading gathered since the robot was set down, under a command that holds
    its heading: ``Measurements.heading_error_deg``), ``tilt`` (degrees),
    ``height`` (metres), ``slip`` (metres the loaded feet moved over the
    ground, summed over the feet: a dragged foot's), ``work`` (joules of the
    servos' positive work), and the flags ``fallen``, ``unstable``,
    ``body_contact``, ``body_on_floor`` as 0.0 / 1.0. Straight ahead, the
    first three are the body's forward, |sideways| and |turn|.
    """
    return {name: _INPUTS[name](m) for name in (_INPUTS if names is None else names)}


@dataclass(frozen=True)
class MeasuredReward:
    """Reward function of the environment: the rule base's value, then the floor.

    Parts: ``<kind>`` (the rule base's value) and ``floor`` (what the floor
    subtracts from it on a fall, an unstable step or the body on the floor:
    lying there at the end, dropped or dragged), so that the reward is their sum.
    """

    rules: RuleEvaluator

    def __call__(self, m: Measurements) -> dict[str, np.ndarray]:
        """Parts of the reward of a batch of transitions."""
        unknown = set(self.rules.input_names) - _INPUTS.keys()
        if unknown:
            raise ValueError(
                f"rule base inputs {sorted(unknown)} are not measured; "
                f"measured inputs are {', '.join(_INPUTS)}"
            )
        value = self.rules.evaluate(measured_inputs(m, self.rules.input_names))
        floored = np.zeros(len(value), dtype=bool)
        for condition in FLOOR_CONDITIONS:
            if condition not in self.rules.input_names:
                floored |= getattr(m, condition)
        floor = self.rules.output_range[0]
        return {self.rules.kind: value, "floor": np.where(floored, floor - value, 0.0)}
