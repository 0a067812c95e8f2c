"""Hold a state's pose in plain ``mj_step`` physics: does the robot stand where the table says?

This is the model's static sanity check (not the learning simulator): start the
robot at rest at its nominal height in a state's IK pose, command that pose,
and report posture and foot contacts after a while.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import mujoco
import numpy as np

from hexagait.facts import STAND_MAX_SAG_M, STAND_MAX_TILT_DEG
from hexagait.robot import names
from hexagait.robot.command import FORWARD, WalkCommand
from hexagait.robot.geometry import DEFAULT_GEOMETRY, HexapodGeometry
from hexagait.robot.legs import LEGS
from hexagait.robot.mjcf import load_model
from hexagait.robot.statics import stability_margins
from hexagait.robot.tables import ik_table


@dataclass(frozen=True)
class HoldResult:
    """Posture and feet after holding a state.

    Attributes
    ----------
    tilt_deg:
        Angle between the body's z axis and the world's vertical.
    height_m:
        Height of the body's centre above the floor.
    touch_n:
        Foot touch sensor readings (normal force), shape (6,), in LEGS order.
    foot_height_m:
        Height of each foot's lowest point above the floor, shape (6,).
    """

    tilt_deg: float
    height_m: float
    touch_n: np.ndarray
    foot_height_m: np.ndarray

    def sag_m(self, geometry: HexapodGeometry = DEFAULT_GEOMETRY) -> float:
        """How far the body's centre is from its nominal height."""
        return abs(self.height_m - geometry.body_height_m)

    def stands(self, geometry: HexapodGeometry = DEFAULT_GEOMETRY) -> bool:
        """Level (``STAND_MAX_TILT_DEG``) at its height (``STAND_MAX_SAG_M``)."""
        return self.tilt_deg < STAND_MAX_TILT_DEG and self.sag_m(geometry) < STAND_MAX_SAG_M


def tilt_deg_from_quat(quat: np.ndarray) -> np.ndarray:
    """Angle of a body's z axis from the vertical, from world quaternion(s) ``(w, x, y, z)``."""
    q = np.asarray(quat, dtype=float)
    cos_tilt = 1.0 - 2.0 * (q[..., 1] ** 2 + q[..., 2] ** 2)
    return np.degrees(np.arccos(np.clip(cos_tilt, -1.0, 1.0)))


def hold_state(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    state: int,
    duration_s: float = 2.0,
    geometry: HexapodGeometry = DEFAULT_GEOMETRY,
    command: WalkCommand = FORWARD,
) -> HoldResult:
    """Put the robot at rest in ``state``'s pose (the command's footholds) at nominal
    height; hold it ``duration_s``."""
    angles = ik_table(geometry, command)[state]
    mujoco.mj_resetData(model, data)
    data.qpos[:7] = [0.0, 0.0, geometry.body_height_m, 1.0, 0.0, 0.0, 0.0]
    data.qpos[7:] = angles
    data.ctrl[:] = angles
    for _ in range(round(duration_s / model.opt.timestep)):
        mujoco.mj_step(model, data)
    sites = [model.site(names.foot_site(leg)).id for leg in LEGS]
    touch = np.array([data.sensor(names.foot_touch(leg)).data[0] for leg in LEGS])
    return HoldResult(
        tilt_deg=float(tilt_deg_from_quat(data.qpos[3:7])),
        height_m=float(data.qpos[2]),
        touch_n=touch,
        foot_height_m=data.site_xpos[sites, 2] - geometry.foot_radius_m,
    )


@dataclass(frozen=True)
class StandCheck:
    """How many of the stable states stand when held, and the worst posture among them."""

    checked: int
    standing: int
    worst_tilt_deg: float
    worst_sag_m: float
    steps_per_s: float
    min_margin_m: float


def stand_check(
    min_margin_m: float = 0.01,
    duration_s: float = 2.0,
    geometry: HexapodGeometry = DEFAULT_GEOMETRY,
    command: WalkCommand = FORWARD,
) -> StandCheck:
    """Hold every state whose stability margin exceeds ``min_margin_m`` for ``duration_s``,
    in the footholds of ``command``."""
    if not duration_s > 0:
        raise ValueError(f"duration_s must be positive, got {duration_s}")
    model = load_model(geometry)
    data = mujoco.MjData(model)
    chosen = np.flatnonzero(stability_margins(geometry, command) > min_margin_m)
    started = time.perf_counter()
    held = [hold_state(model, data, int(s), duration_s, geometry, command) for s in chosen]
    elapsed_s = time.perf_counter() - started
    steps = len(chosen) * round(duration_s / model.opt.timestep)
    return StandCheck(
        checked=len(chosen),
        standing=sum(h.stands(geometry) for h in held),
        worst_tilt_deg=max((h.tilt_deg for h in held), default=0.0),
        worst_sag_m=max((h.sag_m(geometry) for h in held), default=0.0),
        steps_per_s=steps / max(elapsed_s, 1e-9),
        min_margin_m=min_margin_m,
    )
