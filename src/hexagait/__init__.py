"""hexagait: a six-legged robot learns to walk by Q-learning with a fuzzy reward, in MuJoCo.

Importing the package registers the Gymnasium environment ``hexagait/HexapodGait-v0``
(and its vector entry point).
"""

import ctypes.util
import os
import sys
from importlib.metadata import PackageNotFoundError, version

# MuJoCo picks its GL backend when it is first imported: without a display,
# render offscreen through EGL, unless the user chose otherwise or there is no
# libEGL (then MuJoCo's import itself would fail; rendering just says what to install).
if (
    sys.platform.startswith("linux")
    and not os.environ.get("DISPLAY")
    and "MUJOCO_GL" not in os.environ
    and ctypes.util.find_library("EGL")
):
    os.environ["MUJOCO_GL"] = "egl"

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
