"""The simplest reward: progress along the walking command, a penalty for falling."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hexagait.sim.sensing import Measurements


@dataclass(frozen=True)
class ForwardProgress:
    """Progress along the command in strokes (1.0 is one full stroke), minus
    ``fall_penalty`` on a fall."""

    stroke_m: float = 0.06
    fall_penalty: float = 1.0

    def __call__(self, measurements: Measurements) -> dict[str, np.ndarray]:
        """Parts ``forward`` and ``fall``."""
        failed = measurements.fallen | measurements.unstable
        return {
            "forward": measurements.progress / self.stroke_m,
            "fall": np.where(failed, -self.fall_penalty, 0.0),
        }
