"""Rewards of a transition, from the sensed motion: fuzzy rules, a crisp function, or your own."""

from hexagait.reward.base import RewardFunction, total
from hexagait.reward.choice import (
    DEFAULT_CRISP,
    DEFAULT_RULES,
    EFFICIENT_RULES,
    REWARD_KINDS,
    RULE_FILES,
    STRAIGHT_RULES,
    load_rules,
    resolve_reward,
)
from hexagait.reward.crisp import CrispReward
from hexagait.reward.fuzzy import FuzzyReward, RuleBaseError
from hexagait.reward.progress import ForwardProgress
from hexagait.reward.rule_reward import MeasuredReward, measured_inputs

__all__ = [
    "DEFAULT_CRISP",
    "DEFAULT_RULES",
    "EFFICIENT_RULES",
    "REWARD_KINDS",
    "RULE_FILES",
    "STRAIGHT_RULES",
    "CrispReward",
    "ForwardProgress",
    "FuzzyReward",
    "MeasuredReward",
    "RewardFunction",
    "RuleBaseError",
    "load_rules",
    "measured_inputs",
    "resolve_reward",
    "total",
]
