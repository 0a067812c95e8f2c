"""hexagait: a six-legged robot learns to walk by Q-learning with a fuzzy reward, in MuJoCo.

Importing the package registers the Gymnasium environment ``hexagait/HexapodGait-v0``
(and its vector entry point); it sets nothing else (the command line chooses MuJoCo's
offscreen GL backend as it starts: ``hexagait.glbackend``).
"""

from importlib.metadata import PackageNotFoundError, version

import gymnasium

ENV_ID = "hexagait/HexapodGait-v0"
DEFAULT_MAX_EPISODE_STEPS = 120
"""Transitions an episode lasts when made by ``gymnasium.make`` (the evaluation's walk)."""

try:
    __version__ = version("hexagait")
except PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0.0.0"

if ENV_ID not in gymnasium.registry:
    gymnasium.register(
        id=ENV_ID,
        entry_point="hexagait.env:HexapodGaitEnv",
        vector_entry_point="hexagait.env:HexapodGaitVectorEnv",
        max_episode_steps=DEFAULT_MAX_EPISODE_STEPS,
    )
