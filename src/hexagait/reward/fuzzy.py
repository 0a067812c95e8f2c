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

import itertools
import tomllib
import warnings
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import skfuzzy

__all__ = ["FuzzyReward", "FuzzyVariable", "RuleBaseError", "evaluate_membership"]


class RuleBaseError(ValueError):
    """A rule file that cannot be used; the message names the file and the key."""


def read_toml(path: str | Path) -> dict[str, object]:
    """Parse a rule file, with errors that name it."""
    try:
        with open(path, "rb") as handle:
            return tomllib.load(handle)
    except tomllib.TOMLDecodeError as exc:
        raise RuleBaseError(f"{path}: malformed TOML: {exc}") from None
    except OSError as exc:
        raise RuleBaseError(f"{path}: cannot read: {exc.strerror}") from None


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
_CHUNK = 2048  # samples a chunk: the (chunk x universe) work arrays stay in cache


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
class _Rule:
    antecedents: tuple[tuple[int, int, bool], ...]  # (input, term, negated)
    consequent: int
    text: str


def segment_index(universe: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Index i of the segment [u_i, u_i+1) holding each x of a uniform universe (clipped).

    Arithmetic, then one step of correction where rounding put x across a
    knot, so that the segment is the one ``np.interp``'s search finds.
    """
    last = len(universe) - 2
    step = (universe[-1] - universe[0]) / (len(universe) - 1)
    index = np.clip(np.floor((x - universe[0]) / step).astype(np.intp), 0, last)
    index -= (x < universe[index]) & (index > 0)
    index += (x >= universe[np.minimum(index + 1, last + 1)]) & (index < last)
    return index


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


class _UnimodalTerm:
    """Where an output term's sampled membership crosses a level: at most twice (unimodal)."""

    def __init__(self, universe: np.ndarray, mf: np.ndarray, where: str) -> None:
        peak_first, peak_last = int(np.argmax(mf)), len(mf) - 1 - int(np.argmax(mf[::-1]))
        rising, falling = mf[: peak_first + 1], mf[peak_last:]
        if np.any(np.diff(rising) < 0) or np.any(np.diff(falling) > 0):
            raise RuleBaseError(f"{where}: membership function is not unimodal")
        self.universe, self.mf = universe, mf
        self.rising, self.falling_reversed = rising, falling[::-1]
        self.peak_last, self.peak = peak_last, float(mf.max())
        # At level 0 skfuzzy looks for mf > 0: fixed indices, found once.
        self._first_positive = int(np.searchsorted(rising, 0.0, side="right"))
        self._falling_zeros = int(np.searchsorted(self.falling_reversed, 0.0, side="right"))

    def crossings(self, level: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Left and right crossing points (N,) of ``level`` and whether each exists.

        Follows skfuzzy's ``_interp_universe_fast``: the points where ``mf >= level``
        (``mf > level`` at level 0) switches, interpolated linearly.
        """
        zero = level == 0.0
        first = np.where(
            zero, self._first_positive, np.searchsorted(self.rising, level, side="left")
        )
        count = len(self.falling_reversed) - np.where(
            zero,
            self._falling_zeros,
            np.searchsorted(self.falling_reversed, level, side="left"),
        )
        last = self.peak_last + count - 1
        nonempty = np.where(zero, self.peak > 0.0, level <= self.peak)
        has_left = nonempty & (first > 0)
        has_right = nonempty & (last < len(self.mf) - 1)
        left = self._point(np.clip(first - 1, 0, len(self.mf) - 2), level)
        right = self._point(np.clip(last, 0, len(self.mf) - 2), level)
        return left, has_left, right, has_right

    def _point(self, idx: np.ndarray, level: np.ndarray) -> np.ndarray:
        u, mf = self.universe, self.mf
        rise = mf[idx + 1] - mf[idx]
        flat = rise == 0.0  # only where no crossing exists; avoids a division by zero
        return u[idx] + (level - mf[idx]) * (u[idx + 1] - u[idx]) / np.where(flat, 1.0, rise)


def _trapezoid_weights(universe: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Weights w, v with area = y @ w and first moment = y @ v for the polyline through y."""
    x1, dx = universe[:-1], np.diff(universe)
    area = np.zeros_like(universe)
    moment = np.zeros_like(universe)
    area[:-1] += 0.5 * dx
    area[1:] += 0.5 * dx
    moment[:-1] += dx * x1 / 2 + dx**2 / 6
    moment[1:] += dx * x1 / 2 + dx**2 / 3
    return area, moment


def _segment_area_moment(
    x1: np.ndarray, y1: np.ndarray, x2: np.ndarray, y2: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    dx = x2 - x1
    return 0.5 * dx * (y1 + y2), dx * (x1 * (y1 + y2) / 2 + dx * (y1 + 2 * y2) / 6)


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
        rules: tuple[_Rule, ...],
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
        self._shapes = [
            _UnimodalTerm(output.universe, output.membership[t], f"{source}: output term {t}")
            for t in self._used
        ]
        self._area_w, self._moment_w = _trapezoid_weights(output.universe)
        self._slopes = np.diff(output.membership, axis=1) / np.diff(output.universe)
        self._support = [
            (
                int(np.flatnonzero(output.membership[t])[0]),
                int(np.flatnonzero(output.membership[t])[-1]) + 1,
            )
            if np.any(output.membership[t])
            else (0, 0)
            for t in self._used
        ]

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
        return _parse_rule_base(data, source)

    def evaluate(self, inputs: Mapping[str, np.ndarray | float]) -> np.ndarray:
        """Crisp reward (N,) for a batch of crisp inputs ``{input name: array (N,)}``."""
        return self.evaluate_detailed(inputs).value

    def evaluate_detailed(self, inputs: Mapping[str, np.ndarray | float]) -> FuzzyResult:
        """Reward, rule firing strengths and no-fire samples for a batch."""
        values = self._check_inputs(inputs)
        n = len(next(iter(values.values())))
        memberships = [evaluate_membership(v, values[v.name]) for v in self.inputs]
        firing = np.ones((len(self.rules), n))
        for r, rule in enumerate(self.rules):
            for var, term, negated in rule.antecedents:
                mu = memberships[var][term]
                np.minimum(firing[r], 1.0 - mu if negated else mu, out=firing[r])
        cuts = np.zeros((len(self._used), n))
        for r, rule in enumerate(self.rules):
            k = self._used.index(rule.consequent)
            np.maximum(cuts[k], firing[r], out=cuts[k])
        value, no_fire = self._centroid(cuts)
        self.no_fire_count += int(no_fire.sum())
        return FuzzyResult(value=value, firing=firing, no_fire=no_fire)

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

    def _centroid(self, cuts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Centroid (N,) of the aggregated output on the upsampled universe, chunk by chunk."""
        n = cuts.shape[1]
        value = np.empty(n)
        for start in range(0, n, _CHUNK):
            part = slice(start, start + _CHUNK)
            value[part] = self._centroid_chunk(cuts[:, part])
        # skfuzzy drops the output when the aggregated membership is zero everywhere.
        no_fire = ~(cuts.max(axis=0, initial=0.0) > 0.0)
        return np.where(no_fire, self.no_fire_value, value), no_fire

    def _centroid_chunk(self, cuts: np.ndarray) -> np.ndarray:
        """The polyline's area and moment: the base universe's (a dot product with
        trapezoid weights), corrected in each base segment that holds crossing
        points, where skfuzzy's upsampled universe inserts them.
        """
        u, mf = self.output.universe, self.output.membership
        # Crossings: two candidates per used term. A zero activation's crossings
        # fall on universe points (where mf leaves 0) and change nothing: skipped.
        points, valid = [], []
        for k, shape in enumerate(self._shapes):
            left, has_left, right, has_right = shape.crossings(cuts[k])
            firing = cuts[k] > 0.0
            points += [left, right]
            valid += [has_left & firing, has_right & firing]
        crossing = np.where(np.stack(valid, axis=1), np.stack(points, axis=1), np.inf)
        crossing.sort(axis=1)
        real = np.isfinite(crossing)
        safe = np.where(real, crossing, u[-1])
        seg = segment_index(u, safe)
        offset = safe - u[seg]
        crossing_value = np.zeros_like(safe)
        for k, term in enumerate(self._used):
            slope = self._slopes[term][seg]
            np.maximum(
                crossing_value,
                np.minimum(cuts[k][:, None], slope * offset + mf[term][seg]),
                out=crossing_value,
            )
        aggregate = self._aggregate(cuts)
        # Row by row, not BLAS: a sample's value must not depend on its batch.
        area = np.einsum("nm,m->n", aggregate, self._area_w, optimize=False)
        moment = np.einsum("nm,m->n", aggregate, self._moment_w, optimize=False)
        rows = np.arange(aggregate.shape[0])[:, None]
        base_y_left, base_y_right = aggregate[rows, seg], aggregate[rows, seg + 1]

        # Within a base segment, the polyline runs u[seg] -> crossings in order -> u[seg + 1].
        same_as_previous = np.zeros_like(real)
        same_as_previous[:, 1:] = real[:, :-1] & real[:, 1:] & (seg[:, 1:] == seg[:, :-1])
        same_as_next = np.zeros_like(real)
        same_as_next[:, :-1] = same_as_previous[:, 1:]
        prev_x = np.where(same_as_previous, np.roll(safe, 1, axis=1), u[seg])
        prev_y = np.where(same_as_previous, np.roll(crossing_value, 1, axis=1), base_y_left)
        a_in, m_in = _segment_area_moment(prev_x, prev_y, safe, crossing_value)
        closes = real & ~same_as_next
        a_out, m_out = _segment_area_moment(safe, crossing_value, u[seg + 1], base_y_right)
        a_base, m_base = _segment_area_moment(u[seg], base_y_left, u[seg + 1], base_y_right)
        area += np.sum(np.where(real, a_in, 0.0) + np.where(closes, a_out - a_base, 0.0), axis=1)
        moment += np.sum(np.where(real, m_in, 0.0) + np.where(closes, m_out - m_base, 0.0), axis=1)
        return moment / np.fmax(area, np.finfo(float).eps)

    def _aggregate(self, cuts: np.ndarray) -> np.ndarray:
        """Max over used terms of min(cut, membership) on the base universe, (n, M)."""
        aggregate = np.zeros((cuts.shape[1], len(self.output.universe)))
        for k, term in enumerate(self._used):
            lo, hi = self._support[k]  # outside its support a term adds nothing to the max
            clipped = np.minimum(cuts[k][:, None], self.output.membership[term][None, lo:hi])
            np.maximum(aggregate[:, lo:hi], clipped, out=aggregate[:, lo:hi])
        return aggregate


def _parse_rule_base(data: Mapping[str, object], source: str) -> FuzzyReward:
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
    raw_output = data.get("output")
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
    if not isinstance(no_fire, int | float) or not lo <= no_fire <= hi:
        raise fail(f"output.{out_name}.no_fire", f"must be a number within [{lo:g}, {hi:g}]")

    raw_rules = data.get("rules")
    if not isinstance(raw_rules, list) or not raw_rules:
        raise fail("rules", "at least one [[rules]] entry is required")
    by_name = {v.name: i for i, v in enumerate(inputs)}
    rules = []
    for r, raw in enumerate(raw_rules):
        key = f"rules[{r}]"
        if not isinstance(raw, dict) or set(raw) != {"if", "then"}:
            raise fail(key, "a rule has exactly the keys 'if' and 'then'")
        condition, then = raw["if"], raw["then"]
        if not isinstance(condition, dict) or not condition:
            raise fail(f"{key}.if", "must be a non-empty table of input = term")
        antecedents = []
        for var_name, term in condition.items():
            if var_name not in by_name:
                raise fail(
                    f"{key}.if.{var_name}", f"unknown input; inputs are {', '.join(by_name)}"
                )
            variable = inputs[by_name[var_name]]
            if not isinstance(term, str):
                raise fail(f"{key}.if.{var_name}", "the term must be a string")
            negated = term.startswith("!")
            name = term[1:] if negated else term
            if name not in variable.terms:
                raise fail(
                    f"{key}.if.{var_name}",
                    f"unknown term {name!r}; terms are {', '.join(variable.terms)}",
                )
            antecedents.append((by_name[var_name], variable.term_index(name), negated))
        if not isinstance(then, str) or then not in output.terms:
            raise fail(
                f"{key}.then", f"unknown output term {then!r}; terms are {', '.join(output.terms)}"
            )
        text = " and ".join(f"{v} is {t}" for v, t in condition.items()) + f" -> {then}"
        rules.append(_Rule(tuple(antecedents), output.term_index(then), text))
    used = {rule.consequent for rule in rules}
    for t, term in enumerate(output.terms):
        if t not in used:
            warnings.warn(
                f"{source}: output.{out_name}.terms.{term}: no rule uses this term", stacklevel=3
            )
    return FuzzyReward(inputs, output, tuple(rules), float(no_fire), source)


def _parse_variable(
    key: str,
    name: str,
    spec: object,
    fail: Callable[[str, str], RuleBaseError],
    is_output: bool = False,
) -> FuzzyVariable:
    if not isinstance(spec, dict):
        raise fail(key, "must be a table")
    allowed = {"universe", "terms"} | ({"defuzzify", "no_fire"} if is_output else set())
    for extra in set(spec) - allowed:
        raise fail(f"{key}.{extra}", f"unknown key; expected {', '.join(sorted(allowed))}")
    universe_spec = spec.get("universe")
    if (
        not isinstance(universe_spec, list)
        or len(universe_spec) != 3
        or not all(isinstance(v, int | float) and not isinstance(v, bool) for v in universe_spec)
    ):
        raise fail(f"{key}.universe", "must be [min, max, number of points]")
    lo, hi, count = universe_spec
    if not lo < hi:
        raise fail(f"{key}.universe", f"min {lo:g} must be less than max {hi:g}")
    if not isinstance(count, int) or count < 2:
        raise fail(f"{key}.universe", f"needs an integer number of points >= 2, got {count}")
    universe = np.linspace(float(lo), float(hi), count)
    terms = spec.get("terms")
    if not isinstance(terms, dict) or not terms:
        raise fail(f"{key}.terms", "at least one term is required")
    rows = []
    for term, term_spec in terms.items():
        term_key = f"{key}.terms.{term}"
        if not isinstance(term_spec, dict) or set(term_spec) != {"mf", "params"}:
            raise fail(term_key, "must be { mf = ..., params = [...] }")
        kind_name, params = term_spec["mf"], term_spec["params"]
        if kind_name not in MEMBERSHIP_FUNCTIONS:
            raise fail(
                f"{term_key}.mf",
                f"unknown membership function {kind_name!r}; "
                f"one of {', '.join(MEMBERSHIP_FUNCTIONS)}",
            )
        kind = MEMBERSHIP_FUNCTIONS[kind_name]
        if (
            not isinstance(params, list)
            or not all(isinstance(p, int | float) and not isinstance(p, bool) for p in params)
            or len(params) != kind.n_params
        ):
            raise fail(f"{term_key}.params", f"{kind_name} takes {kind.n_params} numbers")
        params = [float(p) for p in params]
        problem = kind.check(params, float(lo), float(hi))
        if problem:
            raise fail(f"{term_key}.params", problem)
        rows.append(np.asarray(kind.build(universe, params), dtype=float))
    membership = np.stack(rows)
    membership.setflags(write=False)
    universe.setflags(write=False)
    return FuzzyVariable(name, universe, tuple(terms), membership)
