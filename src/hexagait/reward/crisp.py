"""The crisp reward: a weighted sum of the motion, the fuzzy rules' counterpart."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, fields
from pathlib import Path

import numpy as np

from hexagait.reward.rulefile import RuleBaseError, read_toml
from hexagait.tomlfile import is_finite_number


@dataclass(frozen=True)
class CrispReward:
    """``clip(forward_gain*forward - lateral_gain*lateral - turn_gain*turn - tilt_gain*tilt)``.

    Same interface as :class:`hexagait.reward.FuzzyReward` (``from_toml``,
    ``evaluate``, ``input_names``, ``output_range``), so the two compare directly.
    """

    forward_gain: float = 10.0
    lateral_gain: float = 20.0
    turn_gain: float = 0.05
    tilt_gain: float = 0.02
    min: float = -1.0
    max: float = 1.0
    source: str = "<crisp>"

    kind = "crisp"
    input_names = ("forward", "lateral", "turn", "tilt")

    def __post_init__(self) -> None:
        if not self.min < self.max:
            raise RuleBaseError(f"{self.source}: crisp.min must be less than crisp.max")

    @property
    def output_range(self) -> tuple[float, float]:
        """The reward's bounds."""
        return self.min, self.max

    @classmethod
    def from_toml(cls, path: str | Path) -> CrispReward:
        """Load the weights from a ``[crisp]`` table."""
        return cls.from_dict(read_toml(path), str(path))

    @classmethod
    def from_dict(cls, data: Mapping[str, object], source: str = "<crisp>") -> CrispReward:
        """Build from the parsed TOML structure, checking every key."""
        table = data.get("crisp")
        if not isinstance(table, dict):
            raise RuleBaseError(f"{source}: crisp: a [crisp] table is required")
        names = {f.name for f in fields(cls)} - {"source"}
        for key, value in table.items():
            if key not in names:
                raise RuleBaseError(f"{source}: crisp.{key}: unknown key; expected {sorted(names)}")
            if not isinstance(value, int | float) or isinstance(value, bool):
                raise RuleBaseError(f"{source}: crisp.{key}: must be a number")
            if not is_finite_number(value):
                raise RuleBaseError(f"{source}: crisp.{key}: must be a finite number, got {value}")
        return cls(**{k: float(v) for k, v in table.items()}, source=source)

    def evaluate(self, inputs: Mapping[str, np.ndarray | float]) -> np.ndarray:
        """Reward (N,) of a batch of inputs ``{name: array (N,)}``."""
        missing = set(self.input_names) - inputs.keys()
        if missing:
            raise ValueError(f"{self.source}: inputs missing {sorted(missing)}")
        x = {k: np.atleast_1d(np.asarray(inputs[k], dtype=float)) for k in self.input_names}
        raw = (
            self.forward_gain * x["forward"]
            - self.lateral_gain * np.abs(x["lateral"])
            - self.turn_gain * np.abs(x["turn"])
            - self.tilt_gain * np.abs(x["tilt"])
        )
        return np.clip(raw, self.min, self.max)
