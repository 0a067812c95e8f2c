"""Play a servo trajectory on the dynamic model, as a robot's controller streams it.

Each frame is sent one frame period before its time, with a moving speed, and
held until the next is sent: the servo's setpoint runs toward the goal at that
speed (as a Dynamixel's does with its moving-speed register set), so it
reaches the goal at the frame's time. That is what a ``JointTrajectory``
point's ``time_from_start`` means and what the ArbotiX pose engine does. At
the physics rate (200 Hz) the setpoints are exactly the simulator's own
control sequence.

The scenario's faults, friction, body mass and servo strength apply (they
are in its model); its latency and sensor noise do not: a replay is open
loop and on time.

The replay steps one robot with ``mujoco.mj_step`` in Python because it reads
MuJoCo's actuator forces at every step, which a batched rollout does not
return; one robot for a few thousand steps takes well under a second.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from hexagait.facts import SATURATED_SHARE
from hexagait.hardware.trajectory import ServoTrajectory
from hexagait.robot import names
from hexagait.robot.tables import ik_table
from hexagait.scenario import Scenario
from hexagait.sim.config import SimConfig
from hexagait.sim.faults import stuck_columns
from hexagait.sim.hold import tilt_deg_from_quat
from hexagait.sim.sensing import wrap_deg, yaw_rad_from_quat
from hexagait.sim.simulator import TransitionSimulator

_FULL = mujoco.mjtState.mjSTATE_FULLPHYSICS


@dataclass(frozen=True)
class Replay:
    """How a played trajectory went, and what it asked of each servo.

    Per-joint arrays have shape (18,), in ``names.JOINTS`` order.
    """

    duration_s: float
    distance_m: float
    """Body displacement along world +x from the start."""
    sideways_m: float
    heading_drift_deg: float
    max_tilt_deg: float
    fallen: bool
    peak_torque_nm: np.ndarray
    rms_torque_nm: np.ndarray
    saturated_fraction: np.ndarray
    """Share of the physics steps at which the servo gave its whole force range."""
    longest_stall_s: np.ndarray
    """Longest unbroken time at the whole force range: a servo that stays there is stalled."""
    max_tracking_error_deg: np.ndarray
    """Largest gap between a servo's target and where its joint is."""
    calibration: str = ""
    """The calibration a file's servo ticks were read through (its path, or the PhantomX
    defaults); empty where none was (a trajectory in radians)."""

    @property
    def speed_m_s(self) -> float:
        """Mean speed along +x."""
        return self.distance_m / self.duration_s

    def torque_rows(self, stall_nm: float, continuous_nm: float) -> list[dict[str, object]]:
        """One row a joint: peak and RMS torque against stall and the continuous limit."""
        return [
            {
                "joint": joint,
                "peak_torque_nm": float(self.peak_torque_nm[j]),
                "rms_torque_nm": float(self.rms_torque_nm[j]),
                "peak_of_stall": float(self.peak_torque_nm[j] / stall_nm),
                "rms_of_continuous": float(self.rms_torque_nm[j] / continuous_nm),
                "saturated_fraction": float(self.saturated_fraction[j]),
                "longest_stall_s": float(self.longest_stall_s[j]),
                "max_tracking_error_deg": float(self.max_tracking_error_deg[j]),
            }
            for j, joint in enumerate(names.JOINTS)
        ]


def frame_schedule(trajectory: ServoTrajectory, timestep_s: float) -> np.ndarray:
    """Frame held at each physics step (S,): the first frame at or after the step's end."""
    steps = round(trajectory.duration_s / timestep_s)
    ends = np.arange(1, steps + 1) * (timestep_s * trajectory.rate_hz)
    return np.minimum(np.ceil(ends - 1e-9).astype(np.int64), trajectory.frames - 1)


def _toward(setpoint: np.ndarray, goal: np.ndarray, max_step: np.ndarray) -> np.ndarray:
    """The setpoint after one physics step at most ``max_step`` toward the goal."""
    gap = goal - setpoint
    arrived = np.abs(gap) <= max_step * (1.0 + 1e-9)
    return np.where(arrived, goal, setpoint + np.sign(gap) * max_step)


def _longest_run(flags: np.ndarray) -> np.ndarray:
    """Longest run of consecutive True rows in each column of (S, J) flags."""
    padded = np.vstack(
        [np.zeros((1, flags.shape[1]), bool), flags, np.zeros((1, flags.shape[1]), bool)]
    )
    longest = np.zeros(flags.shape[1], dtype=np.int64)
    for j in range(flags.shape[1]):
        edges = np.flatnonzero(np.diff(padded[:, j].astype(np.int8)))
        if len(edges):
            longest[j] = int(np.max(edges[1::2] - edges[::2]))
    return longest


def replay(
    trajectory: ServoTrajectory,
    scenario: Scenario | None = None,
    config: SimConfig | None = None,
    speeds_rad_s: np.ndarray | None = None,
) -> Replay:
    """Play ``trajectory`` from s0 at rest on the scenario's robot; measure motion and torques.

    ``speeds_rad_s`` (F, 18) are the moving speeds sent with the frames (an
    exported file's speed column); by default each frame's own move in one
    frame period, :meth:`ServoTrajectory.speeds_rad_s`.
    """
    config = config or SimConfig()
    scenario = scenario or Scenario()
    simulator = TransitionSimulator(1, config, scenario)
    model = simulator.model
    start, _ = simulator.rest_states(np.array([0]))
    simulator.close()
    data = mujoco.MjData(model)
    mujoco.mj_setState(model, data, start[0], _FULL)
    stuck = stuck_columns(scenario)
    held = data.qpos[7 + stuck].copy()
    schedule = frame_schedule(trajectory, config.timestep_s)
    speeds = trajectory.speeds_rad_s() if speeds_rad_s is None else np.asarray(speeds_rad_s)
    setpoint = ik_table(scenario.geometry)[0].copy()  # s0's pose, where the rest state holds
    x0, y0 = float(data.qpos[0]), float(data.qpos[1])
    yaw0 = float(yaw_rad_from_quat(data.qpos[3:7]))
    forces = np.empty((len(schedule), model.nu))
    errors = np.empty((len(schedule), model.nu))
    tilt = np.empty(len(schedule))
    for step, frame in enumerate(schedule):
        setpoint = _toward(
            setpoint, trajectory.angles_rad[frame], speeds[frame] * config.timestep_s
        )
        data.ctrl[:] = setpoint
        data.ctrl[stuck] = held
        mujoco.mj_step(model, data)
        forces[step] = data.actuator_force
        errors[step] = data.ctrl - data.qpos[7:]
        tilt[step] = tilt_deg_from_quat(data.qpos[3:7])
    limit = np.abs(model.actuator_forcerange[:, 1])
    magnitude = np.abs(forces)
    saturated = magnitude >= SATURATED_SHARE * limit
    yaw1 = float(yaw_rad_from_quat(data.qpos[3:7]))
    return Replay(
        duration_s=len(schedule) * config.timestep_s,
        distance_m=float(data.qpos[0]) - x0,
        sideways_m=float(data.qpos[1]) - y0,
        heading_drift_deg=float(wrap_deg(np.degrees(yaw1 - yaw0))),
        max_tilt_deg=float(tilt.max(initial=0.0)),
        fallen=bool(np.any(tilt > config.fall_tilt_deg)),
        peak_torque_nm=magnitude.max(axis=0),
        rms_torque_nm=np.sqrt(np.mean(forces**2, axis=0)),
        saturated_fraction=np.mean(saturated, axis=0),
        longest_stall_s=_longest_run(saturated) * config.timestep_s,
        max_tracking_error_deg=np.degrees(np.abs(errors).max(axis=0)),
    )
