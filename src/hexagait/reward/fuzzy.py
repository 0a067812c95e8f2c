"""A batched Mamdani fuzzy system with the semantics of scikit-fuzzy's control system.

Membership functions come from ``skfuzzy.membership``, sampled on each
variable's universe. Inference matches ``skfuzzy.control.ControlSystemSimulation``
on the same rules: inputs clipped to their universe and fuzzified by linear
interpolation, AND as min, NOT as 1 - membership, implication min, aggregation
max, and the centroid of the aggregated output taken over the output universe
upsampled with the points where each used output term crosses its activation
(``CrispValueCalculator.find_memberships``).

Why not call skfuzzy's control layer: it evaluates one sample at a time through
a rule graph, about a millisecond a sample; here a whole batch is a handful of
numpy operations. skfuzzy stays the oracle in the tests.

Where skfuzzy silently drops the output because no rule fires, this engine
returns ``no_fire`` (default: the output universe's midpoint, 0 on [-1, 1]: a
gap in the rule base is "no opinion", not a punishment that would teach the
learner to avoid whatever the rules forgot) and counts such samples.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from hexagait.reward.centroid import SkfuzzyCentroid, segment_index
from hexagait.reward.rulefile import (
    FuzzyRule,
    FuzzyVariable,
    RuleBaseError,
    parse_rule_base,
    read_toml,
)

__all__ = ["FuzzyReward", "FuzzyVariable", "RuleBaseError", "evaluate_membership"]


def interpolate(universe: np.ndarray, membership: np.ndarray, x: np.ndarray) -> np.ndarray:
    """``np.interp`` of every row of ``membership`` (T, M) at x, on a uniform universe.

    The same formula as ``np.interp`` (slope times offset plus left value), but
    the segment is found by arithmetic instead of a binary search per row.
    """
    i = segment_index(universe, x)
    slope = (membership[:, i + 1] - membership[:, i]) / (universe[i + 1] - universe[i])
    return slope * (x - universe[i]) + membership[:, i]


def evaluate_membership(variable: FuzzyVariable, values: np.ndarray) -> np.ndarray:
    """Memberships (T, N) of crisp values, clipped to the universe, by linear interpolation."""
    x = np.clip(values, variable.universe[0], variable.universe[-1])
    return interpolate(variable.universe, variable.membership, x)


@dataclass(frozen=True)
class FuzzyResult:
    """A batch's reward with what produced it.

    Attributes
    ----------
    value:
        The crisp output (N,).
    firing:
        Firing strength of every rule (R, N).
    no_fire:
        Samples where no rule fired (N,); their value is ``no_fire``.
    """

    value: np.ndarray
    firing: np.ndarray
    no_fire: np.ndarray


class FuzzyReward:
    """A Mamdani rule base evaluated over whole batches; see the module docstring."""

    kind = "fuzzy"

    def __init__(
        self,
        inputs: tuple[FuzzyVariable, ...],
        output: FuzzyVariable,
        rules: tuple[FuzzyRule, ...],
        no_fire_value: float,
        source: str = "<rules>",
    ) -> None:
        self.inputs = inputs
        self.output = output
        self.rules = rules
        self.no_fire_value = no_fire_value
        self.source = source
        self.no_fire_count = 0
        self._used = sorted({rule.consequent for rule in rules})
        self._centroid = SkfuzzyCentroid(output, self._used, source)

    @property
    def input_names(self) -> tuple[str, ...]:
        """Names of the inputs, in file order."""
        return tuple(v.name for v in self.inputs)

    @property
    def output_range(self) -> tuple[float, float]:
        """The output universe's bounds: the reward's range."""
        return float(self.output.universe[0]), float(self.output.universe[-1])

    @classmethod
    def from_toml(cls, path: str | Path) -> FuzzyReward:
        """Load a rule base (schema: docs/rules.md)."""
        return cls.from_dict(read_toml(path), str(path))

    @classmethod
    def from_dict(cls, data: Mapping[str, object], source: str = "<rules>") -> FuzzyReward:
        """Build from the parsed TOML structure, checking every key."""
        base = parse_rule_base(data, source)
        return cls(base.inputs, base.output, base.rules, base.no_fire_value, base.source)

    def evaluate(self, inputs: Mapping[str, np.ndarray | float]) -> np.ndarray:
        """Crisp reward (N,) for a batch of crisp inputs ``{input name: array (N,)}``."""
        return self.evaluate_detailed(inputs).value

    def evaluate_detailed(self, inputs: Mapping[str, np.ndarray | float]) -> FuzzyResult:
        """Reward, rule firing strengths and no-fire samples for a batch."""
        firing = self.fire(self.fuzzify(self._check_inputs(inputs)))
        value, no_fire = self.defuzzify(self.aggregate(firing))
        self.no_fire_count += int(no_fire.sum())
        return FuzzyResult(value=value, firing=firing, no_fire=no_fire)

    # The four steps of Mamdani inference --------------------------------------------

    def fuzzify(self, values: Mapping[str, np.ndarray]) -> list[np.ndarray]:
        """Each input's term memberships (T, N), clipped to its universe."""
        return [evaluate_membership(v, values[v.name]) for v in self.inputs]

    def fire(self, memberships: list[np.ndarray]) -> np.ndarray:
        """Each rule's firing strength (R, N): AND as min, NOT as 1 - membership."""
        n = memberships[0].shape[1]
        firing = np.ones((len(self.rules), n))
        for r, rule in enumerate(self.rules):
            for var, term, negated in rule.antecedents:
                mu = memberships[var][term]
                np.minimum(firing[r], 1.0 - mu if negated else mu, out=firing[r])
        return firing

    def aggregate(self, firing: np.ndarray) -> np.ndarray:
        """Each used output term's activation (used terms, N): the max of its rules' strengths."""
        cuts = np.zeros((len(self._used), firing.shape[1]))
        for r, rule in enumerate(self.rules):
            k = self._used.index(rule.consequent)
            np.maximum(cuts[k], firing[r], out=cuts[k])
        return cuts

    def defuzzify(self, cuts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The crisp value (N,) and where no rule fired (N,), which gets ``no_fire_value``.

        skfuzzy drops the output when the aggregated membership is zero everywhere.
        """
        no_fire = ~(cuts.max(axis=0, initial=0.0) > 0.0)
        return np.where(no_fire, self.no_fire_value, self._centroid(cuts)), no_fire

    def _check_inputs(self, inputs: Mapping[str, np.ndarray | float]) -> dict[str, np.ndarray]:
        names = set(self.input_names)
        missing, unknown = names - inputs.keys(), inputs.keys() - names
        if missing or unknown:
            parts = [
                f"missing {sorted(missing)}" if missing else "",
                f"unknown {sorted(unknown)}" if unknown else "",
            ]
            raise ValueError(f"{self.source}: inputs {' and '.join(p for p in parts if p)}")
        values = {k: np.atleast_1d(np.asarray(v, dtype=float)) for k, v in inputs.items()}
        lengths = {len(v) for v in values.values()}
        if len(lengths) != 1:
            raise ValueError(f"{self.source}: inputs must all have the same length, got {lengths}")
        for k, v in values.items():
            if np.isnan(v).any():
                raise ValueError(f"{self.source}: input {k!r} contains NaN")
        return values
