"""Fuzzy rule files: the schema (docs/rules.md), reading them, and errors that name the key.

A rule file is TOML: ``[inputs.NAME]`` and one ``[output.NAME]`` linguistic
variable (a universe and terms, each a scikit-fuzzy membership function
sampled on it) and ``[[rules]]`` (``if`` input = term, ``!term`` for NOT;
``then`` an output term). :func:`parse_rule_base` checks every key and
returns a :class:`RuleBase`, which ``hexagait.reward.fuzzy`` compiles.
"""

from __future__ import annotations

import itertools
import warnings
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import skfuzzy

from hexagait.tomlfile import is_finite_number, read_toml_file

__all__ = [
    "FuzzyRule",
    "FuzzyVariable",
    "RuleBase",
    "RuleBaseError",
    "parse_rule_base",
    "read_toml",
]


class RuleBaseError(ValueError):
    """A rule file that cannot be used; the message names the file and the key."""


def read_toml(path: str | Path) -> dict[str, object]:
    """Parse a rule file, with errors that name it."""
    try:
        return read_toml_file(path, "rule file")
    except ValueError as exc:
        raise RuleBaseError(str(exc)) from None


@dataclass(frozen=True)
class _MembershipKind:
    n_params: int | None
    build: Callable[[np.ndarray, list[float]], np.ndarray]
    check: Callable[[list[float], float, float], str | None]


def _ordered_within(params: list[float], lo: float, hi: float) -> str | None:
    if any(b < a for a, b in itertools.pairwise(params)):
        return "parameters must be in non-decreasing order"
    if min(params) < lo or max(params) > hi:
        return f"parameters must lie within the universe [{lo:g}, {hi:g}]"
    return None


def _centre_width(centre: float, width: float, lo: float, hi: float) -> str | None:
    if not lo <= centre <= hi:
        return f"centre {centre:g} must lie within the universe [{lo:g}, {hi:g}]"
    if width <= 0:
        return "width parameters must be positive"
    return None


MEMBERSHIP_FUNCTIONS: dict[str, _MembershipKind] = {
    "trimf": _MembershipKind(3, lambda x, p: skfuzzy.trimf(x, p), _ordered_within),
    "trapmf": _MembershipKind(4, lambda x, p: skfuzzy.trapmf(x, p), _ordered_within),
    "gaussmf": _MembershipKind(
        2, lambda x, p: skfuzzy.gaussmf(x, *p), lambda p, lo, hi: _centre_width(p[0], p[1], lo, hi)
    ),
    "gauss2mf": _MembershipKind(
        4,
        lambda x, p: skfuzzy.gauss2mf(x, *p),
        lambda p, lo, hi: (
            _centre_width(p[0], p[1], lo, hi)
            or _centre_width(p[2], p[3], lo, hi)
            or (None if p[0] <= p[2] else "the first mean must not exceed the second")
        ),
    ),
    "gbellmf": _MembershipKind(
        3,
        lambda x, p: skfuzzy.gbellmf(x, *p),
        lambda p, lo, hi: _centre_width(p[2], min(p[0], p[1]), lo, hi),
    ),
    "sigmf": _MembershipKind(
        2,
        lambda x, p: skfuzzy.sigmf(x, *p),
        lambda p, lo, hi: _centre_width(p[0], abs(p[1]), lo, hi),
    ),
    "smf": _MembershipKind(2, lambda x, p: skfuzzy.smf(x, *p), _ordered_within),
    "zmf": _MembershipKind(2, lambda x, p: skfuzzy.zmf(x, *p), _ordered_within),
    "pimf": _MembershipKind(4, lambda x, p: skfuzzy.pimf(x, *p), _ordered_within),
}
DEFUZZIFY_MODES = ("centroid",)


@dataclass(frozen=True)
class FuzzyVariable:
    """A linguistic variable: its universe and its terms' membership functions sampled on it."""

    name: str
    universe: np.ndarray  # (M,)
    terms: tuple[str, ...]
    membership: np.ndarray  # (T, M)

    def term_index(self, term: str) -> int:
        """Index of a term, with a clear error."""
        if term not in self.terms:
            raise KeyError(term)
        return self.terms.index(term)


@dataclass(frozen=True)
class FuzzyRule:
    """One rule: its antecedents (input, term, negated), its output term, and its text."""

    antecedents: tuple[tuple[int, int, bool], ...]  # (input, term, negated)
    consequent: int
    text: str


@dataclass(frozen=True)
class RuleBase:
    """A checked rule file: its variables sampled on their universes, and its rules."""

    inputs: tuple[FuzzyVariable, ...]
    output: FuzzyVariable
    rules: tuple[FuzzyRule, ...]
    no_fire_value: float
    source: str = "<rules>"


def parse_rule_base(data: Mapping[str, object], source: str = "<rules>") -> RuleBase:
    """A rule base from the parsed TOML structure, checking every key (schema: docs/rules.md)."""

    def fail(key: str, problem: str) -> RuleBaseError:
        return RuleBaseError(f"{source}: {key}: {problem}")

    known = {"inputs", "output", "rules"}
    for key in data:
        if key not in known:
            raise fail(key, f"unknown table; expected {', '.join(sorted(known))}")
    raw_inputs = data.get("inputs")
    if not isinstance(raw_inputs, dict) or not raw_inputs:
        raise fail("inputs", "at least one [inputs.NAME] table is required")
    inputs = tuple(
        _parse_variable(f"inputs.{name}", name, spec, fail) for name, spec in raw_inputs.items()
    )
    output, no_fire = _parse_output(data.get("output"), fail)
    raw_rules = data.get("rules")
    if not isinstance(raw_rules, list) or not raw_rules:
        raise fail("rules", "at least one [[rules]] entry is required")
    by_name = {v.name: i for i, v in enumerate(inputs)}
    rules = [
        _parse_rule(f"rules[{r}]", raw, inputs, by_name, output, fail)
        for r, raw in enumerate(raw_rules)
    ]
    used = {rule.consequent for rule in rules}
    for t, term in enumerate(output.terms):
        if t not in used:
            warnings.warn(
                f"{source}: output.{output.name}.terms.{term}: no rule uses this term",
                stacklevel=3,
            )
    return RuleBase(inputs, output, tuple(rules), float(no_fire), source)


def _parse_output(
    raw_output: object, fail: Callable[[str, str], RuleBaseError]
) -> tuple[FuzzyVariable, float]:
    """The one ``[output.NAME]`` variable and the value given when no rule fires.

    The value is checked to lie within the output's universe (its middle when
    not given); the defuzzification mode, to be one of ``DEFUZZIFY_MODES``.
    """
    if not isinstance(raw_output, dict) or len(raw_output) != 1:
        raise fail("output", "exactly one [output.NAME] table is required")
    ((out_name, out_spec),) = raw_output.items()
    output = _parse_variable(f"output.{out_name}", out_name, out_spec, fail, is_output=True)
    mode = out_spec.get("defuzzify", "centroid")
    if mode not in DEFUZZIFY_MODES:
        raise fail(
            f"output.{out_name}.defuzzify",
            f"unknown mode {mode!r}; one of {', '.join(DEFUZZIFY_MODES)}",
        )
    lo, hi = float(output.universe[0]), float(output.universe[-1])
    no_fire = out_spec.get("no_fire", (lo + hi) / 2)
    if not is_finite_number(no_fire) or not lo <= no_fire <= hi:
        raise fail(f"output.{out_name}.no_fire", f"must be a number within [{lo:g}, {hi:g}]")
    return output, no_fire


def _parse_rule(
    key: str,
    raw: object,
    inputs: tuple[FuzzyVariable, ...],
    by_name: dict[str, int],
    output: FuzzyVariable,
    fail: Callable[[str, str], RuleBaseError],
) -> FuzzyRule:
    """One ``[[rules]]`` entry (``key``: ``rules[i]``): its antecedents on ``inputs``
    (``by_name``: their indices) and its term of ``output``."""
    if not isinstance(raw, dict) or set(raw) != {"if", "then"}:
        raise fail(key, "a rule has exactly the keys 'if' and 'then'")
    condition, then = raw["if"], raw["then"]
    if not isinstance(condition, dict) or not condition:
        raise fail(f"{key}.if", "must be a non-empty table of input = term")
    antecedents = tuple(
        _parse_antecedent(f"{key}.if.{var_name}", var_name, term, inputs, by_name, fail)
        for var_name, term in condition.items()
    )
    if not isinstance(then, str) or then not in output.terms:
        raise fail(
            f"{key}.then", f"unknown output term {then!r}; terms are {', '.join(output.terms)}"
        )
    text = " and ".join(f"{v} is {t}" for v, t in condition.items()) + f" -> {then}"
    return FuzzyRule(antecedents, output.term_index(then), text)


def _parse_antecedent(
    key: str,
    var_name: str,
    term: object,
    inputs: tuple[FuzzyVariable, ...],
    by_name: dict[str, int],
    fail: Callable[[str, str], RuleBaseError],
) -> tuple[int, int, bool]:
    """One ``input = term`` of a rule's ``if`` (``!term`` for NOT) as (input, term,
    negated) indices."""
    if var_name not in by_name:
        raise fail(key, f"unknown input; inputs are {', '.join(by_name)}")
    variable = inputs[by_name[var_name]]
    if not isinstance(term, str):
        raise fail(key, "the term must be a string")
    negated = term.startswith("!")
    name = term[1:] if negated else term
    if name not in variable.terms:
        raise fail(key, f"unknown term {name!r}; terms are {', '.join(variable.terms)}")
    return by_name[var_name], variable.term_index(name), negated


def _parse_variable(
    key: str,
    name: str,
    spec: object,
    fail: Callable[[str, str], RuleBaseError],
    is_output: bool = False,
) -> FuzzyVariable:
    """The linguistic variable at ``key``: its universe and its terms sampled on it.

    An output variable may also carry ``defuzzify`` and ``no_fire``, which
    :func:`_parse_output` checks.
    """
    if not isinstance(spec, dict):
        raise fail(key, "must be a table")
    allowed = {"universe", "terms"} | ({"defuzzify", "no_fire"} if is_output else set())
    for extra in set(spec) - allowed:
        raise fail(f"{key}.{extra}", f"unknown key; expected {', '.join(sorted(allowed))}")
    universe, lo, hi = _parse_universe(f"{key}.universe", spec.get("universe"), fail)
    terms = spec.get("terms")
    if not isinstance(terms, dict) or not terms:
        raise fail(f"{key}.terms", "at least one term is required")
    rows = [
        _parse_term(f"{key}.terms.{term}", term_spec, universe, lo, hi, fail)
        for term, term_spec in terms.items()
    ]
    membership = np.stack(rows)
    membership.setflags(write=False)
    universe.setflags(write=False)
    return FuzzyVariable(name, universe, tuple(terms), membership)


def _parse_universe(
    key: str, universe_spec: object, fail: Callable[[str, str], RuleBaseError]
) -> tuple[np.ndarray, float, float]:
    """A ``universe = [min, max, number of points]`` sampled, and its bounds."""
    if (
        not isinstance(universe_spec, list)
        or len(universe_spec) != 3
        or not all(isinstance(v, int | float) and not isinstance(v, bool) for v in universe_spec)
    ):
        raise fail(key, "must be [min, max, number of points]")
    for bound in universe_spec[:2]:
        if not is_finite_number(bound):
            raise fail(key, f"bounds must be finite numbers, got {bound}")
    lo, hi, count = universe_spec
    if not lo < hi:
        raise fail(key, f"min {lo:g} must be less than max {hi:g}")
    if not isinstance(count, int) or count < 2:
        raise fail(key, f"needs an integer number of points >= 2, got {count}")
    return np.linspace(float(lo), float(hi), count), float(lo), float(hi)


def _parse_term(
    key: str,
    term_spec: object,
    universe: np.ndarray,
    lo: float,
    hi: float,
    fail: Callable[[str, str], RuleBaseError],
) -> np.ndarray:
    """One term's membership function (``{ mf = ..., params = [...] }``) sampled on
    ``universe``, its parameters checked against the universe's bounds ``lo`` and ``hi``."""
    if not isinstance(term_spec, dict) or set(term_spec) != {"mf", "params"}:
        raise fail(key, "must be { mf = ..., params = [...] }")
    kind_name, params = term_spec["mf"], term_spec["params"]
    if kind_name not in MEMBERSHIP_FUNCTIONS:
        raise fail(
            f"{key}.mf",
            f"unknown membership function {kind_name!r}; one of {', '.join(MEMBERSHIP_FUNCTIONS)}",
        )
    kind = MEMBERSHIP_FUNCTIONS[kind_name]
    if (
        not isinstance(params, list)
        or not all(isinstance(p, int | float) and not isinstance(p, bool) for p in params)
        or len(params) != kind.n_params
    ):
        raise fail(f"{key}.params", f"{kind_name} takes {kind.n_params} numbers")
    for p in params:
        if not is_finite_number(p):
            raise fail(f"{key}.params", f"must be finite numbers, got {p}")
    params = [float(p) for p in params]
    problem = kind.check(params, lo, hi)
    if problem:
        raise fail(f"{key}.params", problem)
    return np.asarray(kind.build(universe, params), dtype=float)
