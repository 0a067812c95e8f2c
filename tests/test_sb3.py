"""Stable-Baselines3 trains on the batched simulator (the ``sb3`` extra; CI installs it).

The cases (tests/sb3_cases.py) run in a fresh interpreter: in this one the
rendering tests may have loaded Mesa's EGL driver, and torch's triton then
crashes on import (two LLVMs in one process).
"""

import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("stable_baselines3", reason="the sb3 extra is not installed")


def test_stable_baselines3_trains_on_the_batched_simulator():
    cases = Path(__file__).with_name("sb3_cases.py")
    result = subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", str(cases)],
        capture_output=True,
        text=True,
        timeout=900,
    )
    assert result.returncode == 0, result.stdout[-4000:] + result.stderr[-2000:]
    assert "3 passed" in result.stdout
