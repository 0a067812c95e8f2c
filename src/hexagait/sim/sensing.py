"""What the robot senses after a transition: its motion and the leg states it really reached.

Everything here is batched numpy over robots (and over the substeps of the
simulated trajectory); nothing loops over robots in Python.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, fields
from typing import Generic, TypeVar

import mujoco
import numpy as np

from hexagait.robot import names
from hexagait.robot.codec import DIGIT_WEIGHTS
from hexagait.robot.command import FORWARD, WalkCommand, turn_radius_m
from hexagait.robot.footholds import foot_targets_m
from hexagait.robot.geometry import DEFAULT_GEOMETRY, HexapodGeometry
from hexagait.robot.legs import LEGS, LegState
from hexagait.sim.hold import tilt_deg_from_quat


@dataclass(frozen=True)
class SensorLayout:
    """Where each sensor's values sit in ``sensordata``, read from the model by name."""

    foot_touch: np.ndarray  # (6,)
    belly_touch: int
    foot_position: np.ndarray  # (6, 3), torso frame
    actuator_force: np.ndarray  # (18,), N m, in the order of hexagait.robot.names.JOINTS
    actuator_velocity: np.ndarray  # (18,), rad/s

    @classmethod
    def of(cls, model: mujoco.MjModel) -> SensorLayout:
        """Addresses of the hexapod's sensors in ``model``."""

        def adr(name: str) -> int:
            return int(model.sensor(name).adr[0])

        return cls(
            foot_touch=np.array([adr(names.foot_touch(leg)) for leg in LEGS]),
            belly_touch=adr(names.BELLY_TOUCH),
            foot_position=np.array([adr(names.foot_position(leg)) + np.arange(3) for leg in LEGS]),
            actuator_force=np.array([adr(names.actuator_force(j)) for j in names.JOINTS]),
            actuator_velocity=np.array([adr(names.actuator_velocity(j)) for j in names.JOINTS]),
        )


@dataclass(frozen=True)
class WorkAndSlip:
    """The measures of a transition's servo work and foot slip (:class:`Measurements`' fields
    of those names)."""

    foot_slip_m: np.ndarray
    actuator_work_j: np.ndarray
    positive_work_j: np.ndarray
    electrical_energy_j: np.ndarray
    friction_work_j: np.ndarray


T = TypeVar("T")


class Deferred(Generic[T]):
    """A value computed the first time it is read, then kept.

    The servo work and the foot slip are summed over every physics step of a
    transition: a tenth of a training step's time, the largest part after the
    physics, which the default's training never reads. So they are computed
    where read. They are computed from the rollout's arrays, which the
    simulator's next step overwrites: it first settles (:meth:`settle`) a
    deferred value that is still held.
    """

    __slots__ = ("_compute", "_value")

    def __init__(self, compute: Callable[[], T]) -> None:
        self._compute: Callable[[], T] | None = compute
        self._value: T | None = None

    @classmethod
    def known(cls, value: T) -> Deferred[T]:
        """A value already computed."""
        deferred = cls(lambda: value)
        deferred.settle()
        return deferred

    @property
    def settled(self) -> bool:
        """Whether the value has been computed."""
        return self._compute is None

    def settle(self) -> None:
        """Compute the value now, and let go of what it is computed from."""
        if self._compute is not None:
            self._value, self._compute = self._compute(), None

    @property
    def value(self) -> T:
        self.settle()
        return self._value  # type: ignore[return-value]  # settled: computed


@dataclass(frozen=True)
class Measurements:
    """Per-robot outcome of one transition; every field has shape (N,) unless said.

    Attributes
    ----------
    x, y, yaw_deg:
        World pose of the body at the end (+x is the direction evaluation rewards).
    dx, dy:
        World displacement of the body's centre during the transition.
    forward, sideways:
        The same displacement in the heading frame at the start of the
        transition (metres), whatever way the robot faces.
    turn_deg:
        Heading change, wrapped to (-180, 180].
    progress:
        Metres along the walking command: the body's motion (forward,
        sideways, and the turn as an arc at the turn radius) projected on the
        command's unit twist. Straight ahead, it is ``forward``; turning in
        place, the arc turned. What a reward should judge.
    drift:
        Metres of translation off the command (``|sideways|`` straight ahead;
        the centre's motion when turning in place).
    turn_error_deg:
        Heading change off the command (``turn_deg`` for a pure translation).
    heading_error_deg:
        The heading at the end off the one the robot was set down with (every
        reset faces +x), under a command that holds its heading (a
        translation); 0 under one that turns. What one transition's turn
        cannot show: the yaw a walk has gathered since it started.
    tilt_deg:
        Largest tilt of the body from upright during the transition.
    ground_tilt_deg:
        The tilt beyond the slope of the ground under the loaded feet, where
        the ground is not flat (the reward's ``tilt``: on a slope or a stair
        the body has to lean); ``tilt_deg`` itself on flat ground.
    height, min_height:
        Body centre height at the end, and its minimum during the transition.
    body_contact:
        The belly touched the floor at some point of the transition.
    body_on_floor:
        The belly lies on the floor at the end, or touched it during a
        transition that started with the body off the floor (a drop or a drag).
        Standing up from the belly is not on the floor.
    sensed_state, commanded_state:
        State the sensors report at the end, and the state that was commanded.
    fallen:
        Tilt exceeded the fall threshold.
    unstable:
        The physics diverged; the robot was reset and its motion is reported as zero.
    foot_force_n:
        Foot touch readings at the end, shape (N, 6).
    foot_slip_m:
        How far each foot moved along the ground while loaded (its touch
        sensor above the contact threshold at both ends of a physics step),
        summed over the transition, shape (N, 6). A planted foot barely moves;
        a foot dragged on the ground moves by up to a stroke.
    actuator_work_j:
        Net work the 18 servos did on the robot (J): their force times their
        joint's velocity, summed over joints and physics steps.
    positive_work_j:
        Positive work only, joint by joint (J): what a servo cannot get back
        by braking, the usual numerator of a cost of transport.
    electrical_energy_j:
        What the 18 servos drew from the supply (J), by the geometry's motor
        model (``HexapodGeometry.servo_electrical_power_w``): the work plus
        the copper loss of every torque, holding still included.
    friction_work_j:
        Work lost to sliding friction at the feet (J): Coulomb's ``mu N``
        (the touch sensor's normal force, the foot-floor friction) times the
        distance a loaded foot moved, summed over feet and physics steps. A
        foot held by static friction barely moves and loses almost nothing.
    """

    x: np.ndarray
    y: np.ndarray
    yaw_deg: np.ndarray
    dx: np.ndarray
    dy: np.ndarray
    forward: np.ndarray
    sideways: np.ndarray
    turn_deg: np.ndarray
    progress: np.ndarray
    drift: np.ndarray
    turn_error_deg: np.ndarray
    heading_error_deg: np.ndarray
    tilt_deg: np.ndarray
    ground_tilt_deg: np.ndarray
    height: np.ndarray
    min_height: np.ndarray
    body_contact: np.ndarray
    body_on_floor: np.ndarray
    sensed_state: np.ndarray
    commanded_state: np.ndarray
    fallen: np.ndarray
    unstable: np.ndarray
    foot_force_n: np.ndarray
    work: Deferred[WorkAndSlip] = field(repr=False, compare=False)
    """The servos' work and the feet's slip, computed where first read (:class:`Deferred`)."""

    @property
    def foot_slip_m(self) -> np.ndarray:
        return self.work.value.foot_slip_m

    @property
    def actuator_work_j(self) -> np.ndarray:
        return self.work.value.actuator_work_j

    @property
    def positive_work_j(self) -> np.ndarray:
        return self.work.value.positive_work_j

    @property
    def electrical_energy_j(self) -> np.ndarray:
        return self.work.value.electrical_energy_j

    @property
    def friction_work_j(self) -> np.ndarray:
        return self.work.value.friction_work_j

    @classmethod
    def stacked(cls, batches: Sequence[Measurements]) -> Measurements:
        """The robots of ``batches`` one after another, as one batch (a walk's
        transitions, in order)."""
        works = [b.work.value for b in batches]
        names = [f.name for f in fields(WorkAndSlip)]
        work = WorkAndSlip(**{n: np.concatenate([getattr(w, n) for w in works]) for n in names})
        return cls(
            **{name: np.concatenate([getattr(b, name) for b in batches]) for name in _SENSED},
            work=Deferred.known(work),
        )

    def robot(self, i: int) -> dict[str, float | int | bool | np.ndarray]:
        """Measurements of robot ``i`` (for an ``info`` dict): plain Python scalars, and the
        per-leg ones as arrays (6,)."""
        out: dict[str, float | int | bool | np.ndarray] = {}
        for name in MEASURES:
            value = getattr(self, name)[i]
            out[name] = value.copy() if np.ndim(value) else value.item()
        return out


_SENSED = tuple(f.name for f in fields(Measurements) if f.name != "work")
MEASURES = _SENSED + tuple(f.name for f in fields(WorkAndSlip))
"""Every measure of a transition by name, in the order an ``info`` dict holds them."""


def yaw_rad_from_quat(quat: np.ndarray) -> np.ndarray:
    """Heading (rotation about world z) from quaternion(s) ``(w, x, y, z)``."""
    w, x, y, z = (quat[..., i] for i in range(4))
    return np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def plane_fit(xy_m: np.ndarray, z_m: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """Least-squares planes ``z = a + b x + c y`` through weighted points, (N, 3).

    Points (N, L, 2) and (N, L), weights (N, L) (booleans: which points
    count). With fewer than three points that count, or all in a line, the
    plane is level at their mean height.
    """
    n = len(z_m)
    design = np.concatenate([np.ones((*z_m.shape, 1)), xy_m], axis=2)  # (N, L, 3)
    weighted = design * np.asarray(weights, dtype=float)[..., None]
    normal = np.einsum("nli,nlj->nij", weighted, design)
    right = np.einsum("nli,nl->ni", weighted, z_m)
    plane = np.zeros((n, 3))
    solvable = np.linalg.cond(normal) < 1e8
    if solvable.any():
        plane[solvable] = np.linalg.solve(normal[solvable], right[solvable][..., None])[..., 0]
    counted = np.maximum(np.sum(weights, axis=1), 1)
    level = np.where(weights, z_m, 0.0).sum(axis=1) / counted
    plane[~solvable, 0] = level[~solvable]
    return plane


def rotate_by_quat(quat: np.ndarray, vectors: np.ndarray) -> np.ndarray:
    """Vectors (N, L, 3) in a body's frame turned into the world's by its quaternions
    ``(w, x, y, z)``, (N, 4)."""
    w, x, y, z = (quat[:, i, None] for i in range(4))
    u = np.stack([x, y, z], axis=-1)  # (N, 1, 3)
    t = 2.0 * np.cross(u, vectors)
    return vectors + w[..., None] * t + np.cross(u, t)


def ground_slope_deg(end_qpos: np.ndarray, feet_m: np.ndarray, loaded: np.ndarray) -> np.ndarray:
    """Slope of the ground under the loaded feet at the end (N,): the plane through their
    world positions against the horizontal (0 with fewer than three feet down).

    ``feet_m`` (N, 6, 3) in the torso's frame, ``loaded`` (N, 6).
    """
    world = end_qpos[:, None, :3] + rotate_by_quat(end_qpos[:, 3:7], feet_m)
    plane = plane_fit(world[..., :2], world[..., 2], loaded)
    return np.degrees(np.arctan(np.hypot(plane[:, 1], plane[:, 2])))


def wrap_deg(angle_deg: np.ndarray) -> np.ndarray:
    """Angles wrapped to (-180, 180]."""
    return 180.0 - np.mod(180.0 - angle_deg, 360.0)


@dataclass(frozen=True)
class StrokeFrame:
    """What sensing needs of the footholds and the command: one robot's, or N robots'
    stacked along a leading axis (:meth:`stack`).

    Attributes
    ----------
    neutral_xy:
        Each foot's neutral point in the body frame, shape (6, 2) or (N, 6, 2).
    axes:
        Each leg's unit stroke direction, shape (6, 2) or (N, 6, 2): FRONT is
        ahead of neutral along it.
    twist:
        The command's unit twist ``(vx, vy, radius * yaw)``, shape (3,) or (N, 3).
    turn_radius_m:
        The radius a turn is measured at, as an arc.
    """

    neutral_xy: np.ndarray
    axes: np.ndarray
    twist: np.ndarray
    turn_radius_m: float

    @classmethod
    def stack(cls, frames: list[StrokeFrame]) -> StrokeFrame:
        """One frame a robot, stacked (all of one geometry)."""
        return cls(
            np.stack([f.neutral_xy for f in frames]),
            np.stack([f.axes for f in frames]),
            np.stack([f.twist for f in frames]),
            frames[0].turn_radius_m,
        )


@functools.lru_cache(maxsize=64)
def stroke_frame(geometry: HexapodGeometry, command: WalkCommand = FORWARD) -> StrokeFrame:
    """The stroke frame of a robot's footholds under a command."""
    targets = foot_targets_m(geometry, command)
    front, back = targets[:, LegState.FRONT, :2], targets[:, LegState.BACK, :2]
    stroke = front - back
    length = np.hypot(stroke[:, 0], stroke[:, 1])
    # A foot at the turn's centre has no stroke: its FRONT and BACK are its body-x sides.
    axes = np.where(
        length[:, None] > 1e-12, stroke / np.maximum(length, 1e-12)[:, None], [1.0, 0.0]
    )
    return StrokeFrame(0.5 * (front + back), axes, command.twist(geometry), turn_radius_m(geometry))


def _planar_rotation_rows(quat: np.ndarray) -> np.ndarray:
    """The x and y rows of the rotation matrices of unit quaternions ``(w, x, y, z)``,
    shape (..., 2, 3): all a foot's ground position needs of the torso's orientation."""
    w, x, y, z = (quat[..., i] for i in range(4))
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
            np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
        ],
        -2,
    )


def loaded_steps_m(qpos: np.ndarray, foot_torso_m: np.ndarray, loaded: np.ndarray) -> np.ndarray:
    """Ground distance each foot moves in each physics step while loaded, (N, K-1, 6).

    ``qpos`` (N, K, nq) gives the torso's world pose, ``foot_torso_m``
    (N, K, 6, 3) the feet in the torso frame, ``loaded`` (N, K, 6) whether
    each foot carries load; a step counts where it does at both of its ends.
    """
    rows = _planar_rotation_rows(qpos[:, :, 3:7])  # (N, K, 2, 3)
    ground = qpos[:, :, None, :2] + foot_torso_m @ rows.swapaxes(-1, -2)  # (N, K, 6, 2)
    moved = np.diff(ground, axis=1)
    step = np.sqrt(moved[..., 0] ** 2 + moved[..., 1] ** 2)  # (N, K-1, 6)
    return np.where(loaded[:, 1:] & loaded[:, :-1], step, 0.0)


def servo_work_j(
    sensordata: np.ndarray,
    layout: SensorLayout,
    timestep_s: float,
    geometry: HexapodGeometry = DEFAULT_GEOMETRY,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Net and positive work of the servos over trajectories (N, K, nsensordata), and the
    electrical energy they drew (``geometry``'s motor model): (N,) each.

    Power is each servo's force times its velocity after each physics step,
    taken as held over the step.
    """
    force = sensordata[:, :, layout.actuator_force]
    velocity = sensordata[:, :, layout.actuator_velocity]
    power = force * velocity
    return (
        power.sum(axis=(1, 2)) * timestep_s,
        np.maximum(power, 0.0).sum(axis=(1, 2)) * timestep_s,
        geometry.servo_electrical_power_w(force, velocity).sum(axis=(1, 2)) * timestep_s,
    )


def sense_states(
    foot_force_n: np.ndarray, foot_xy_m: np.ndarray, frame: StrokeFrame, threshold_n: float
) -> np.ndarray:
    """Robot states from foot forces (N, 6) and foot positions in the body frame (N, 6, 2):
    a loaded foot is FRONT when it lies ahead of its neutral point along its stroke."""
    on_ground = foot_force_n > threshold_n
    offset = foot_xy_m - frame.neutral_xy
    ahead = offset[..., 0] * frame.axes[..., 0] + offset[..., 1] * frame.axes[..., 1]
    legs = np.where(
        on_ground, np.where(ahead >= 0.0, LegState.FRONT, LegState.BACK), LegState.LIFTED
    )
    return legs @ DIGIT_WEIGHTS


@dataclass(frozen=True)
class SensingSettings:
    """What reading a transition's trajectories takes besides the trajectories: the same
    for every transition of a simulator.

    Attributes
    ----------
    layout:
        Where each sensor's values sit in the sensor data.
    contact_force_threshold_n, body_contact_threshold_n:
        Touch readings above which a foot carries load and the belly touches.
    fall_tilt_deg:
        Tilt beyond which a robot has fallen.
    timestep_s:
        The physics step, for the work done and lost.
    uneven:
        The ground is not flat: the tilt the reward sees is taken beyond its slope.
    geometry:
        The robot, whose servo figures give the electrical energy.
    contact_substeps:
        The last physics steps whose largest touch reading is a foot's force,
        which the state is sensed from (``SimConfig.contact_window_s``).
    """

    layout: SensorLayout
    contact_force_threshold_n: float
    body_contact_threshold_n: float
    fall_tilt_deg: float
    timestep_s: float
    uneven: bool = False
    geometry: HexapodGeometry = DEFAULT_GEOMETRY
    contact_substeps: int = 1


def measure(
    start_qpos: np.ndarray,
    qpos: np.ndarray,
    sensordata: np.ndarray,
    commanded: np.ndarray,
    completed: np.ndarray,
    frame: StrokeFrame,
    foot_friction: np.ndarray,
    settings: SensingSettings,
) -> Measurements:
    """Measurements of N transitions from their simulated trajectories.

    Parameters
    ----------
    start_qpos:
        Generalised positions before the transition, (N, nq).
    qpos, sensordata:
        Trajectories, (N, K, nq) and (N, K, nsensordata).
    commanded:
        Commanded target states, (N,).
    completed:
        False where the physics diverged, (N,).
    frame:
        Each robot's stroke frame: its footholds and its command.
    foot_friction:
        Each robot's sliding friction between foot and floor, (N,): for the
        work lost.
    settings:
        The sensors, thresholds and physics step of the simulator.
    """
    layout = settings.layout
    end_qpos = qpos[:, -1]
    end_sensors = sensordata[:, -1]
    foot_force = sensordata[:, -settings.contact_substeps :, layout.foot_touch].max(axis=1)
    foot_xy = end_sensors[:, layout.foot_position[:, :2]]
    friction = np.array(foot_friction, dtype=float)  # the simulator's changes with its robots
    return Measurements(
        **_motion_fields(start_qpos, end_qpos, completed, frame),
        **_tilt_fields(start_qpos, qpos, end_sensors, foot_force, completed, settings),
        **_belly_fields(sensordata, settings),
        height=end_qpos[:, 2].copy(),
        min_height=qpos[:, :, 2].min(axis=1),
        sensed_state=sense_states(foot_force, foot_xy, frame, settings.contact_force_threshold_n),
        commanded_state=np.asarray(commanded).copy(),
        unstable=~completed,
        foot_force_n=foot_force,
        work=Deferred(functools.partial(work_and_slip, qpos, sensordata, friction, settings)),
    )


def _motion_fields(
    start_qpos: np.ndarray, end_qpos: np.ndarray, completed: np.ndarray, frame: StrokeFrame
) -> dict[str, np.ndarray]:
    """The body's pose at the end and its motion during the transition, in the world, in
    its starting heading's frame and against the command (:class:`Measurements`' fields).

    A diverged transition (not ``completed``) reports no motion: its pose is
    what MuJoCo left, not where the robot walked.
    """
    yaw0 = yaw_rad_from_quat(start_qpos[:, 3:7])
    yaw1 = yaw_rad_from_quat(end_qpos[:, 3:7])
    dx = np.where(completed, end_qpos[:, 0] - start_qpos[:, 0], 0.0)
    dy = np.where(completed, end_qpos[:, 1] - start_qpos[:, 1], 0.0)
    cos0, sin0 = np.cos(yaw0), np.sin(yaw0)
    turn_deg = np.where(completed, wrap_deg(np.degrees(yaw1 - yaw0)), 0.0)
    forward = cos0 * dx + sin0 * dy
    sideways = -sin0 * dx + cos0 * dy
    return {
        "x": end_qpos[:, 0].copy(),
        "y": end_qpos[:, 1].copy(),
        "yaw_deg": np.degrees(yaw1),
        "dx": dx,
        "dy": dy,
        "forward": forward,
        "sideways": sideways,
        "turn_deg": turn_deg,
        **_command_fields(forward, sideways, turn_deg, yaw1, completed, frame),
    }


def _command_fields(
    forward: np.ndarray,
    sideways: np.ndarray,
    turn_deg: np.ndarray,
    yaw1: np.ndarray,
    completed: np.ndarray,
    frame: StrokeFrame,
) -> dict[str, np.ndarray]:
    """The motion along the walking command and off it: ``progress``, ``drift``,
    ``turn_error_deg`` and ``heading_error_deg`` (:class:`Measurements`).

    The turn counts as an arc at the frame's turn radius, so that a turn and a
    translation are judged in the same metres.
    """
    cx, cy, c_turn = np.moveaxis(frame.twist, -1, 0)
    arc = frame.turn_radius_m * np.radians(turn_deg)
    progress = cx * forward + cy * sideways + c_turn * arc
    # Residuals: the turn's is kept in degrees so that a pure translation's is turn_deg itself.
    drift = np.hypot(forward - progress * cx, sideways - progress * cy)
    turn_error_deg = turn_deg - np.degrees(progress * c_turn / frame.turn_radius_m)
    holds_heading = completed & (c_turn == 0.0)
    heading_error_deg = np.where(holds_heading, wrap_deg(np.degrees(yaw1)), 0.0)
    return {
        "progress": progress,
        "drift": drift,
        "turn_error_deg": turn_error_deg,
        "heading_error_deg": heading_error_deg,
    }


def _tilt_fields(
    start_qpos: np.ndarray,
    qpos: np.ndarray,
    end_sensors: np.ndarray,
    foot_force: np.ndarray,
    completed: np.ndarray,
    settings: SensingSettings,
) -> dict[str, np.ndarray]:
    """The body's largest tilt, the tilt beyond the ground's slope, and whether it fell
    (:class:`Measurements`' ``tilt_deg``, ``ground_tilt_deg`` and ``fallen``).

    On uneven ground the slope is that of the plane under the feet loaded at
    the end (``foot_force`` (N, 6)), whose positions ``end_sensors`` gives.
    """
    tilt_deg = np.maximum(
        tilt_deg_from_quat(start_qpos[:, 3:7]), tilt_deg_from_quat(qpos[:, :, 3:7]).max(axis=1)
    )
    if settings.uneven:
        slope_deg = ground_slope_deg(
            qpos[:, -1],
            end_sensors[:, settings.layout.foot_position],
            foot_force > settings.contact_force_threshold_n,
        )
        ground_tilt_deg = np.maximum(tilt_deg - slope_deg, 0.0)
    else:
        ground_tilt_deg = tilt_deg
    return {
        "tilt_deg": tilt_deg,
        "ground_tilt_deg": ground_tilt_deg,
        "fallen": completed & (tilt_deg > settings.fall_tilt_deg),
    }


def _belly_fields(sensordata: np.ndarray, settings: SensingSettings) -> dict[str, np.ndarray]:
    """Whether the belly touched the floor and lies on it (:class:`Measurements`'
    ``body_contact`` and ``body_on_floor``), from the touch readings of every physics step."""
    belly_touch = sensordata[:, :, settings.layout.belly_touch] > settings.body_contact_threshold_n
    belly = belly_touch.any(axis=1)
    return {
        "body_contact": belly,
        "body_on_floor": belly_touch[:, -1] | (belly & ~belly_touch[:, 0]),
    }


def work_and_slip(
    qpos: np.ndarray,
    sensordata: np.ndarray,
    foot_friction: np.ndarray,
    settings: SensingSettings,
) -> WorkAndSlip:
    """The servos' work and energy, how far the loaded feet slid and the work friction took,
    from the trajectories (N, K, nq) and (N, K, nsensordata) of a transition (:func:`measure`)."""
    layout = settings.layout
    foot_touch_n = sensordata[:, :, layout.foot_touch]
    slid = loaded_steps_m(
        qpos,
        sensordata[:, :, layout.foot_position],
        foot_touch_n > settings.contact_force_threshold_n,
    )
    net_work, positive_work, electrical = servo_work_j(
        sensordata, layout, settings.timestep_s, settings.geometry
    )
    return WorkAndSlip(
        foot_slip_m=slid.sum(axis=1),
        actuator_work_j=net_work,
        positive_work_j=positive_work,
        electrical_energy_j=electrical,
        friction_work_j=np.asarray(foot_friction)
        * np.sum(np.maximum(foot_touch_n[:, 1:], 0.0) * slid, axis=(1, 2)),
    )
