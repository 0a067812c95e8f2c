"""The reward over two inputs with the others held: the paper's Fig. 4."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from hexagait.reward.rule_reward import RuleEvaluator

INPUT_UNITS = {"forward": "m", "lateral": "m", "turn": "deg", "tilt": "deg", "height": "m"}
_SPANS = {
    "forward": (-0.075, 0.075),
    "lateral": (0.0, 0.03),
    "turn": (0.0, 15.0),
    "tilt": (0.0, 30.0),
}


@dataclass(frozen=True)
class RewardSurface:
    """Reward on a grid: ``values[i, j]`` at ``x[j]``, ``y[i]``."""

    x_name: str
    y_name: str
    x: np.ndarray
    y: np.ndarray
    values: np.ndarray
    fixed: dict[str, float]


def input_span(rules: RuleEvaluator, name: str) -> tuple[float, float]:
    """The range to sweep an input over: its universe for fuzzy rules, a default otherwise."""
    for variable in getattr(rules, "inputs", ()):
        if variable.name == name:
            return float(variable.universe[0]), float(variable.universe[-1])
    return _SPANS[name]


def default_axes(rules: RuleEvaluator) -> tuple[str, str] | None:
    """The paper's Fig. 4 axes, forward and tilt, where the rules have them; else their
    first two inputs (forward first if it is one); None with fewer than two inputs."""
    names = list(rules.input_names)
    if len(names) < 2:
        return None
    first = "forward" if "forward" in names else names[0]
    rest = [n for n in names if n != first]
    return first, "tilt" if "tilt" in rest else rest[0]


def reward_surface(
    rules: RuleEvaluator,
    x_name: str = "forward",
    y_name: str = "tilt",
    fixed: Mapping[str, float] | None = None,
    points: int = 61,
) -> RewardSurface:
    """Evaluate ``rules`` on a square grid of two inputs; the others held at ``fixed`` (or 0)."""
    fixed = dict(fixed or {})
    names = rules.input_names
    for name in (x_name, y_name, *fixed):
        if name not in names:
            raise ValueError(
                f"{name!r} is not an input of the rules; inputs are {', '.join(names)}"
            )
    x = np.linspace(*input_span(rules, x_name), points)
    y = np.linspace(*input_span(rules, y_name), points)
    grid_x, grid_y = np.meshgrid(x, y)
    inputs = {name: np.full(grid_x.size, fixed.get(name, 0.0)) for name in names}
    inputs[x_name], inputs[y_name] = grid_x.ravel(), grid_y.ravel()
    values = rules.evaluate(inputs).reshape(grid_x.shape)
    held = {name: fixed.get(name, 0.0) for name in names if name not in (x_name, y_name)}
    return RewardSurface(x_name, y_name, x, y, values, held)


def surface_csv(surface: RewardSurface) -> str:
    """The grid as CSV: one row a point, ``x,y,reward`` (values written exactly)."""
    lines = [f"{surface.x_name},{surface.y_name},reward"]
    for i, y_value in enumerate(surface.y):
        for j, x_value in enumerate(surface.x):
            lines.append(f"{float(x_value)!r},{float(y_value)!r},{float(surface.values[i, j])!r}")
    return "\n".join(lines) + "\n"
