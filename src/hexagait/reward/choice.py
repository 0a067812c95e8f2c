"""Turn the environment's ``reward=`` argument into a reward function."""

from __future__ import annotations

from hexagait.reward.base import RewardFunction
from hexagait.reward.progress import ForwardProgress
from hexagait.robot.geometry import HexapodGeometry

REWARD_KINDS = ("forward",)


def resolve_reward(spec: str | RewardFunction, geometry: HexapodGeometry) -> RewardFunction:
    """A reward function from a kind's name or a callable given as it is."""
    if callable(spec):
        return spec
    if spec == "forward":
        return ForwardProgress(stroke_m=geometry.stroke_m)
    raise ValueError(f"unknown reward {spec!r}; use one of {', '.join(REWARD_KINDS)} or a callable")
