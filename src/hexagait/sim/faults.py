"""What a scenario's leg faults do to the physics (the faults themselves: ``hexagait.scenario``).

- ``weak``: the leg's servo force limits are scaled by the fault's fraction.
- ``missing``: the foot's collisions are switched off, so it carries nothing.
- ``stuck``: acts through the controls: its joints' targets hold where they are;
  a leg stuck in a given state is driven to that state's pose whatever is
  commanded (``Scenario.pin``, applied by the simulator).
"""

from __future__ import annotations

import mujoco
import numpy as np

from hexagait.robot import names
from hexagait.robot.legs import LEGS
from hexagait.scenario import Scenario


def apply_faults(model: mujoco.MjModel, scenario: Scenario) -> None:
    """Weaken servos and take feet off the ground in ``model``."""
    for fault in scenario.faults:
        if fault.kind == "weak":
            for part in names.LEG_PARTS:
                actuator = model.actuator(names.joint(fault.leg, part)).id
                model.actuator_forcerange[actuator] *= fault.fraction
        elif fault.kind == "missing":
            geom = model.geom(names.foot_geom(fault.leg)).id
            model.geom_contype[geom] = 0
            model.geom_conaffinity[geom] = 0


def stuck_columns(scenario: Scenario) -> np.ndarray:
    """Control columns (of the 18) of the joints stuck where the fault finds them (legs
    stuck in a given state are pinned instead)."""
    pinned = scenario.pinned_legs
    return np.array(
        [
            3 * LEGS.index(leg) + j
            for leg in scenario.legs_with("stuck")
            if LEGS.index(leg) not in pinned
            for j in range(3)
        ],
        dtype=np.int64,
    )
