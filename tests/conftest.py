"""The suite renders as the command line does: MuJoCo's offscreen backend chosen before any
test imports MuJoCo (``hexagait.glbackend``)."""

import pytest

from hexagait.glbackend import choose_gl_backend

choose_gl_backend()


@pytest.fixture(autouse=True)
def _searches_in_this_process(monkeypatch):
    """A run's searches run in the test's own process, one after another, as they do
    outside the command line (``hexagait.analysis.planner.search_workers``): tests replace
    them with fakes that worker processes would not see, and the suite's workers have the
    cores already (the worker processes themselves: tests/analysis/test_planner.py)."""
    from hexagait.pool import SEARCH_WORKERS_VARIABLE

    monkeypatch.setenv(SEARCH_WORKERS_VARIABLE, "1")
