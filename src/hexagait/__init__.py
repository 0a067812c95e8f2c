"""hexagait: a six-legged robot learns to walk by Q-learning with a fuzzy reward, in MuJoCo."""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("hexagait")
except PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0.0.0"
