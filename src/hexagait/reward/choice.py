"""Turn the environment's ``reward=`` argument into a reward function."""

from __future__ import annotations

from pathlib import Path

from hexagait.reward.base import RewardFunction
from hexagait.reward.crisp import CrispReward
from hexagait.reward.fuzzy import FuzzyReward, read_toml
from hexagait.reward.progress import ForwardProgress
from hexagait.reward.rule_reward import MeasuredReward
from hexagait.robot.geometry import HexapodGeometry

RULES_DIR = Path(__file__).parent / "rules"
DEFAULT_RULES = RULES_DIR / "walking.toml"
DEFAULT_CRISP = RULES_DIR / "crisp.toml"
STRAIGHT_RULES = RULES_DIR / "straight.toml"
RULE_FILES = {"fuzzy": DEFAULT_RULES, "crisp": DEFAULT_CRISP, "straight": STRAIGHT_RULES}
"""The reward kinds that are rule files, and their files."""
REWARD_KINDS = (*RULE_FILES, "forward")


def load_rules(path: str | Path) -> FuzzyReward | CrispReward:
    """A rule file, or a kind's file (``RULE_FILES``): crisp when it has a
    ``[crisp]`` table, fuzzy otherwise."""
    path = RULE_FILES.get(str(path), path)
    data = read_toml(path)
    if "crisp" in data:
        return CrispReward.from_dict(data, str(path))
    return FuzzyReward.from_dict(data, str(path))


def resolve_reward(spec: str | RewardFunction, geometry: HexapodGeometry) -> RewardFunction:
    """A reward function from a kind (``REWARD_KINDS``), a rule file's path, or a callable."""
    if callable(spec):
        return spec
    if spec in RULE_FILES:
        return MeasuredReward(load_rules(spec))
    if spec == "forward":
        return ForwardProgress(stroke_m=geometry.stroke_m)
    if isinstance(spec, str | Path) and str(spec).endswith(".toml"):
        return MeasuredReward(load_rules(spec))
    raise ValueError(
        f"unknown reward {spec!r}; use one of {', '.join(REWARD_KINDS)}, "
        "a .toml rule file or a callable"
    )
