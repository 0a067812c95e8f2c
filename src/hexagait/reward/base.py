"""What a reward is to the environment: a function of the sensed motion, in named parts."""

from __future__ import annotations

from typing import Protocol

import numpy as np

from hexagait.sim.sensing import Measurements


class RewardFunction(Protocol):
    """Reward of a batch of transitions, split into parts whose sum is the reward.

    The environment reports each part in ``info`` as ``reward_<name>``.
    """

    def __call__(self, measurements: Measurements) -> dict[str, np.ndarray]:
        """Return ``{part_name: array (N,)}``."""
        ...


def total(parts: dict[str, np.ndarray]) -> np.ndarray:
    """The reward: the sum of its parts."""
    return np.sum(list(parts.values()), axis=0)
