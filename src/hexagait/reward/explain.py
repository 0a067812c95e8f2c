"""One reward worked out by hand: the inputs used, the value, and the rules that fired."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from hexagait.reward.crisp import CrispReward
from hexagait.reward.fuzzy import FuzzyReward


@dataclass(frozen=True)
class Explanation:
    """The reward of one set of inputs and, for fuzzy rules, the rules that fired."""

    inputs: dict[str, float]
    value: float
    fired: tuple[tuple[float, str], ...]
    """(firing strength, rule text) of every rule that fired, in file order."""
    no_fire: bool
    kind: str


def parse_assignments(pairs: list[str], what: str) -> dict[str, float]:
    """Inputs from ``NAME=NUMBER`` texts; ``what`` names them in the error."""
    values = {}
    for pair in pairs:
        name, sep, text = pair.partition("=")
        try:
            if not sep:
                raise ValueError
            values[name.strip()] = float(text)
        except ValueError:
            raise ValueError(f"{what} takes NAME=NUMBER, got {pair!r}") from None
    return values


def explain(rules: FuzzyReward | CrispReward, given: Mapping[str, float]) -> Explanation:
    """Evaluate ``rules`` at ``given`` (inputs not named are 0); unknown names are an error."""
    unknown = set(given) - set(rules.input_names)
    if unknown:
        raise ValueError(
            f"unknown input {', '.join(sorted(unknown))}; inputs are {', '.join(rules.input_names)}"
        )
    inputs = {name: float(given.get(name, 0.0)) for name in rules.input_names}
    batch = {name: np.array([value]) for name, value in inputs.items()}
    if isinstance(rules, FuzzyReward):
        result = rules.evaluate_detailed(batch)
        fired = tuple(
            (float(strength), rule.text)
            for rule, strength in zip(rules.rules, result.firing[:, 0], strict=True)
            if strength > 0
        )
        return Explanation(inputs, float(result.value[0]), fired, bool(result.no_fire[0]), "fuzzy")
    return Explanation(inputs, float(rules.evaluate(batch)[0]), (), False, rules.kind)
