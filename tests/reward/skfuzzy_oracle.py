"""scikit-fuzzy's own control system built from a hexagait rule file: the engine's oracle.

Used by the tests (agreement to 1e-6) and by bench/reward.py (speed). It reads
the TOML itself and builds membership functions with skfuzzy directly, so it
shares no code with the engine it checks.
"""

from __future__ import annotations

import tomllib
from functools import reduce
from pathlib import Path

import numpy as np
import skfuzzy
from skfuzzy import control


def _membership(universe: np.ndarray, spec: dict) -> np.ndarray:
    function = getattr(skfuzzy, spec["mf"])
    params = spec["params"]
    return (
        function(universe, params)
        if spec["mf"] in ("trimf", "trapmf")
        else function(universe, *params)
    )


def skfuzzy_simulation(path: str | Path, cache: bool = False) -> control.ControlSystemSimulation:
    """A ``ControlSystemSimulation`` of the rule file at ``path`` (centroid defuzzification)."""
    with open(path, "rb") as handle:
        data = tomllib.load(handle)
    antecedents = {}
    for name, spec in data["inputs"].items():
        variable = control.Antecedent(np.linspace(*spec["universe"][:2], spec["universe"][2]), name)
        for term, term_spec in spec["terms"].items():
            variable[term] = _membership(variable.universe, term_spec)
        antecedents[name] = variable
    ((out_name, out_spec),) = data["output"].items()
    lo, hi, count = out_spec["universe"]
    consequent = control.Consequent(
        np.linspace(lo, hi, count), out_name, defuzzify_method="centroid"
    )
    for term, term_spec in out_spec["terms"].items():
        consequent[term] = _membership(consequent.universe, term_spec)
    rules = []
    for rule in data["rules"]:
        terms = [
            ~antecedents[name][term[1:]] if term.startswith("!") else antecedents[name][term]
            for name, term in rule["if"].items()
        ]
        rules.append(control.Rule(reduce(lambda a, b: a & b, terms), consequent[rule["then"]]))
    return control.ControlSystemSimulation(control.ControlSystem(rules), cache=cache)
