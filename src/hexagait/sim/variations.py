"""What a physics variation does to a model (the variation itself: ``hexagait.scenario``).

- ``friction``: every geom's sliding friction is scaled (MuJoCo takes the larger
  of two geoms' friction, so the floor is scaled with the feet).
- ``mass``: the body's mass and inertia are scaled; the legs keep theirs.
- ``strength``: every servo's force limit is scaled (after any weak-leg fault).
- ``latency_s`` and ``sensor_noise_n`` act in the simulator: controls are
  delayed, touch readings are noisy when the state is sensed.
"""

from __future__ import annotations

import copy

import mujoco
import numpy as np

from hexagait.robot import names
from hexagait.robot.legs import LEGS
from hexagait.scenario import Physics


def set_physics(model: mujoco.MjModel, built: mujoco.MjModel, physics: Physics) -> None:
    """Give ``model`` the friction, body mass and servo strength of ``built`` scaled by
    ``physics`` (``model`` is ``built`` or a copy of it; only these fields change)."""
    torso = built.body(names.TORSO).id
    model.geom_friction[:, 0] = built.geom_friction[:, 0] * physics.friction
    model.body_mass[torso] = built.body_mass[torso] * physics.mass
    model.body_inertia[torso] = built.body_inertia[torso] * physics.mass
    model.actuator_forcerange[:] = built.actuator_forcerange * physics.strength


def varied_copy(built: mujoco.MjModel, physics: Physics) -> mujoco.MjModel:
    """A copy of ``built`` with ``physics`` applied."""
    model = copy.deepcopy(built)
    set_physics(model, built, physics)
    return model


def foot_friction(model: mujoco.MjModel) -> float:
    """Sliding friction between a foot and the floor: MuJoCo takes the larger of the two."""
    foot = model.geom(names.foot_geom(LEGS[0])).id
    floor = model.geom(names.FLOOR).id
    return float(max(model.geom_friction[foot, 0], model.geom_friction[floor, 0]))


def latency_steps(physics: Physics, timestep_s: float) -> int:
    """Physics steps a command is delayed by."""
    return round(physics.latency_s / timestep_s)


def delay(controls: np.ndarray, held: np.ndarray, steps: int) -> np.ndarray:
    """Controls (K, 18) arriving ``steps`` late: the previous target ``held`` until then."""
    if steps == 0:
        return controls
    return np.concatenate([np.repeat(held[None, :], steps, axis=0), controls[:-steps]])
