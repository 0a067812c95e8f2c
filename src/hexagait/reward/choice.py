"""Turn the environment's ``reward=`` argument into a reward function."""

from __future__ import annotations

from pathlib import Path

from hexagait.reward.base import RewardFunction
from hexagait.reward.crisp import CrispReward
from hexagait.reward.fuzzy import FuzzyReward
from hexagait.reward.progress import ForwardProgress
from hexagait.reward.rule_reward import MeasuredReward
from hexagait.reward.rulefile import RuleBaseError, read_toml
from hexagait.robot.geometry import HexapodGeometry

RULES_DIR = Path(__file__).parent / "rules"
DEFAULT_RULES = RULES_DIR / "walking.toml"
DEFAULT_CRISP = RULES_DIR / "crisp.toml"
STRAIGHT_RULES = RULES_DIR / "straight.toml"
EFFICIENT_RULES = RULES_DIR / "efficient.toml"
RULE_FILES = {
    "fuzzy": DEFAULT_RULES,
    "crisp": DEFAULT_CRISP,
    "straight": STRAIGHT_RULES,
    "efficient": EFFICIENT_RULES,
}
"""The reward kinds that are rule files, and their files."""
REWARD_KINDS = (*RULE_FILES, "forward")
"""Every reward kind by name: the rule files', and plain forward progress."""


def is_rule_base(spec: str | Path) -> bool:
    """Whether a reward is a rule base: a kind with a rule file, or a .toml file."""
    return str(spec) in RULE_FILES or str(spec).endswith(".toml")


def check_reward(spec: str | Path) -> None:
    """Refuse a reward that is neither a kind (``REWARD_KINDS``) nor a .toml rule file."""
    if str(spec) not in REWARD_KINDS and not is_rule_base(spec):
        raise ValueError(
            f"unknown reward {str(spec)!r}; use one of {', '.join(REWARD_KINDS)} "
            "or a .toml rule file"
        )


def load_rules(path: str | Path) -> FuzzyReward | CrispReward:
    """A rule file, or a kind's file (``RULE_FILES``): crisp when it has a
    ``[crisp]`` table, fuzzy otherwise."""
    path = RULE_FILES.get(str(path), path)
    data = read_toml(path)
    if "crisp" in data:
        fuzzy_tables = sorted(set(data) & {"inputs", "output", "rules"})
        if fuzzy_tables:
            raise RuleBaseError(
                f"{path}: has a [crisp] table and fuzzy tables ({', '.join(fuzzy_tables)}); "
                "a rule file is one or the other"
            )
        return CrispReward.from_dict(data, str(path))
    return FuzzyReward.from_dict(data, str(path))


def resolve_reward(spec: str | RewardFunction, geometry: HexapodGeometry) -> RewardFunction:
    """A reward function from a kind (``REWARD_KINDS``), a rule file's path, or a callable."""
    if callable(spec):
        return spec
    check_reward(spec)
    if spec == "forward":
        return ForwardProgress(stroke_m=geometry.stroke_m)
    return MeasuredReward(load_rules(spec))
