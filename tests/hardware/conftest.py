"""Shared fixtures: the default calibration, the tripod's trajectory, and a run whose greedy
policy is the tripod, built without training (export reads any run)."""

import numpy as np
import pytest

from hexagait.gaits import GAITS, cycle_states
from hexagait.hardware.calibration import Calibration
from hexagait.hardware.trajectory import gait_trajectory
from hexagait.learning.config import preset_config
from hexagait.learning.trainer import Trainer


def tripod_pairs() -> list[tuple[int, int]]:
    """(state, action) pairs of the tripod from s0: stand up in FBFBFB, then cycle."""
    cycle = cycle_states(GAITS["tripod"])
    before = [0, cycle[-1], *cycle[:-1]]
    return list(zip(before, [cycle[-1], *cycle], strict=True))


@pytest.fixture(scope="package")
def calibration():
    return Calibration.load()


@pytest.fixture(scope="package")
def tripod():
    """The scripted tripod from s0 at 50 Hz: stand up in FBFBFB, then two cycles."""
    cycle = cycle_states(GAITS["tripod"])
    return gait_trajectory([cycle[-1]], cycle, 2, 50.0)


@pytest.fixture(scope="package")
def tripod_run(tmp_path_factory):
    run = tmp_path_factory.mktemp("export") / "run"
    trainer = Trainer.create(preset_config("default", robots=2, iterations=2), run)
    q = np.where(trainer.agent.mask, 0.0, -np.inf)
    for state, action in tripod_pairs():
        assert trainer.agent.mask[state, action]
        q[state, action] = 1.0
    trainer.agent.q = q
    trainer.checkpoint()
    trainer.release()
    return run
