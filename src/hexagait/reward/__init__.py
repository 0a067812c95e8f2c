"""Rewards of a transition, from the sensed motion."""

from hexagait.reward.base import RewardFunction, total
from hexagait.reward.choice import REWARD_KINDS, resolve_reward
from hexagait.reward.progress import ForwardProgress

__all__ = ["REWARD_KINDS", "ForwardProgress", "RewardFunction", "resolve_reward", "total"]
