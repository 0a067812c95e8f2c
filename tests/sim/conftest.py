"""Shared fixtures of the simulator's tests."""

import numpy as np
import pytest

import hexagait.terrain as terrain_module
from hexagait.robot import mjcf
from hexagait.scenario import Scenario


@pytest.fixture
def crafted_ground(monkeypatch):
    """Makes a scenario whose heightfield is flat but for ``(x0, x1, y0, y1, z)`` blocks."""

    def make(*blocks) -> Scenario:
        def heights(terrain, body_height_m):
            x, y = terrain_module.cell_centres_m()
            xx, yy = np.meshgrid(x, y)
            z = np.zeros_like(xx)
            for x0, x1, y0, y1, height in blocks:
                z[(xx >= x0) & (xx <= x1) & (yy >= y0) & (yy <= y1)] = height
            return z

        monkeypatch.setattr(terrain_module, "_heights", heights)
        monkeypatch.setattr(mjcf, "PLATFORM_HALF_M", 0.01)  # the feet stand on the crafted field
        return Scenario.build(terrain="rough:0.5")  # any kind but flat: the heights are crafted

    return make
