"""Feet that find the floor: the landing reflex of a walking robot on uneven ground.

A landing leg (LIFTED to FRONT or BACK) swings up, across and straight down
(the swing arc of ``robot.tables``) and aims at the nominal ground. If its
foot touches ``BUMP_M`` higher than the ground its standing feet are on (a
bump, a step up, an obstacle's top: judged against their plane in the
body's frame, so that a body sagging or leaning onto that side is not taken
for a bump), it stops there, held as far into the contact as a foot
standing on flat ground is (``press_m``, what a standing robot shows), so
that it carries its load but neither drives into the bump nor lifts the
body on it; should the body rise off it, it heads for its target again.
A touch on ordinary ground does not stop it: it goes on to its target
and presses in as on flat ground. If it reaches the
nominal ground without a touch (a hollow, a step down, a gap), it keeps
lowering at ``LOWER_M_S`` through the settle, until it touches (and is
then held as pressed) or reaches the end of its reach. Feet that stand the
robot up from its belly (no leg staying on the ground) go all the way down
first: they lift the body. A leg told to hold its state on the ground that
touched nothing at the end of the last transition (the body moved it over a
hollow) lowers in the settle the same way. Each leg on the ground keeps
the height it found, and the body follows the ground: each transition takes
the plane of the supporting feet's heights (:func:`ground_plane`) out of
every foot's, so that the body rises, sinks and turns with the ground and
the legs keep their reach. The leg states keep the paper's meaning and are sensed as on flat
ground.

The reflex needs touch feedback inside a transition, so a transition runs
as a few batched rollouts instead of one, each about ``REFLEX_S`` long
where a landing foot comes down (no per-robot stepping in Python);
docs/performance.md measures the cost. The foot paths are solved by IK as
the heights change: the reflex is the one place that solves kinematics
while walking, because the heights it finds cannot be tabulated.
"""

from __future__ import annotations

import functools
import itertools
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from hexagait.facts import ARC_WAYPOINTS, BUMP_M, LOWER_M_S, REFLEX_S
from hexagait.robot.command import WalkCommand
from hexagait.robot.footholds import candidate_footholds_m, foot_targets_m
from hexagait.robot.geometry import HexapodGeometry
from hexagait.robot.kinematics import leg_ik
from hexagait.robot.legs import N_LEG_STATES, N_LEGS, LegState
from hexagait.robot.tables import _path_shares
from hexagait.sim.sensing import plane_fit
from hexagait.sim.timing import interpolation_matrix, servo_timing


@functools.lru_cache(maxsize=64)
def depth_range_m(geometry: HexapodGeometry, command: WalkCommand) -> tuple[float, float]:
    """How far below (positive) or above (negative) the nominal ground every leg's FRONT
    and BACK footholds stay within reach and joint range, in 1 mm steps."""
    targets = foot_targets_m(geometry, command)
    ground = targets[:, [LegState.FRONT, LegState.BACK]]  # (6, 2, 3)

    def reachable(depth_m: float) -> bool:
        moved = ground - np.array([0.0, 0.0, depth_m])
        try:
            for leg in range(N_LEGS):
                leg_ik(geometry, leg, moved[leg])
        except ValueError:
            return False
        return True

    steps = np.arange(0.0, 0.2, 0.001)
    deepest = max(d for d in steps if reachable(d))
    highest = max(d for d in steps if reachable(-d))
    return -highest, deepest


@functools.lru_cache(maxsize=64)
def _shares(swing: str, n_waypoints: int) -> np.ndarray:
    """Share of each leg move done at each waypoint, (3, 3, W, 3): ``[from, to, w, xyz]``."""
    fraction = np.linspace(0.0, 1.0, n_waypoints)
    table = np.empty((N_LEG_STATES, N_LEG_STATES, n_waypoints, 3))
    for src in range(N_LEG_STATES):
        for dst in range(N_LEG_STATES):
            table[src, dst] = _path_shares(src, dst, fraction, swing)
    table.setflags(write=False)
    return table


def leg_angles(geometry: HexapodGeometry, feet_m: np.ndarray) -> np.ndarray:
    """Joint angles of feet at ``feet_m`` (..., 6, 3) in the body frame, (..., 18); a foot
    out of reach gets the nearest angles the leg has (a reflex never stops the robot)."""
    angles = np.stack(
        [leg_ik(geometry, leg, feet_m[..., leg, :], clip=True) for leg in range(N_LEGS)], axis=-2
    )
    return angles.reshape(*feet_m.shape[:-2], 3 * N_LEGS)


@dataclass(frozen=True)
class Chunking:
    """How a transition's substeps are cut: the move's chunks, then the settle's."""

    move_substeps: int
    settle_substeps: int
    timestep_s: float

    @property
    def bounds(self) -> list[tuple[int, int]]:
        """(first, end) substeps of each chunk: the move's first half in one (a landing
        foot is high), then ``REFLEX_S`` apiece, one ending where the move does."""
        step = max(1, round(REFLEX_S / self.timestep_s))
        half, move = self.move_substeps // 2, self.move_substeps
        total = move + self.settle_substeps
        edges = {0, move, total, *range(half, move, step), *range(move, total, step)}
        ordered = sorted(edges)
        return list(itertools.pairwise(ordered))


class FootReflex:
    """Each robot's commanded feet, and transitions that carry the reflex out.

    Parameters
    ----------
    geometry:
        The robot.
    n_robots:
        Robots it commands.
    press_m:
        How far below its foot a standing leg's target lies on flat ground.
    playback:
        Time each leg's move so that its largest joint keeps one speed, as a
        playback at servo speed does (``SimConfig.playback``); evenly otherwise.
    """

    def __init__(
        self, geometry: HexapodGeometry, n_robots: int, press_m: float, playback: bool = False
    ) -> None:
        self.geometry = geometry
        self.press_m = press_m
        self.playback = playback
        self.swing = "arc"
        self.n_waypoints = ARC_WAYPOINTS
        self.feet_m = np.zeros((n_robots, N_LEGS, 3))
        """Where each foot was last commanded, body frame."""
        self.support = np.zeros((n_robots, N_LEGS), dtype=bool)
        """Feet commanded to the ground that touched it at the end of the last transition."""
        self.in_contact = np.zeros((n_robots, N_LEGS), dtype=bool)
        """Feet commanded to the ground that touched it at all then."""
        self.foothold = np.zeros((n_robots, N_LEGS), dtype=np.int8)
        """Which of its candidate footholds (``hexagait.facts.FOOTHOLD_SHARES``) each foot
        on the ground landed on: it keeps that shift along its stroke until it lifts."""

    # Checkpoints ---------------------------------------------------------------

    def state_arrays(self) -> dict[str, np.ndarray]:
        """The commanded feet, their support and footholds, for a checkpoint."""
        return {
            "reflex_feet_m": self.feet_m,
            "reflex_support": self.support,
            "reflex_in_contact": self.in_contact,
            "reflex_foothold": self.foothold,
        }

    def load_state(self, arrays: dict[str, np.ndarray]) -> None:
        """Take what :meth:`state_arrays` saved (checked by the simulator); a checkpoint
        from before foothold choice stands on the paper's footholds."""
        self.feet_m = arrays["reflex_feet_m"].copy()
        self.support = arrays["reflex_support"].copy()
        self.in_contact = arrays["reflex_in_contact"].copy()
        saved = arrays.get("reflex_foothold")
        self.foothold = np.zeros_like(self.foothold) if saved is None else saved.copy()

    def reset(self, robots: np.ndarray, legs: np.ndarray, commands: list[WalkCommand]) -> None:
        """Feet of ``robots`` at their leg states' footholds (``legs``: (M, 6))."""
        for robot, leg_states, command in zip(robots.tolist(), legs, commands, strict=True):
            self.feet_m[robot] = foot_targets_m(self.geometry, command)[
                np.arange(N_LEGS), leg_states
            ]
        self.support[robots] = legs != LegState.LIFTED
        self.in_contact[robots] = legs != LegState.LIFTED
        self.foothold[robots] = 0

    # One transition --------------------------------------------------------------

    def _aims(
        self,
        src: np.ndarray,
        dst: np.ndarray,
        commands: list[WalkCommand],
        footholds: np.ndarray,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Where each foot aims (N, 6, 3); the nominal ground's height (N, 1) and the
        reachable depths below it (N, 2), for each robot's command.

        A leg staying on the ground keeps the height it found, less the ground's
        plane under the supporting feet (:func:`ground_plane`); a landing leg
        aims at the nominal ground; any other at its state's pose. Each on the
        foothold of ``footholds`` (N, 6).
        """
        n = len(dst)
        rows, legs = np.arange(n)[:, None], np.arange(N_LEGS)[None, :]
        targets = np.stack([foot_targets_m(self.geometry, c) for c in commands])  # (N, 6, 3, 3)
        if footholds.any():
            candidates = np.stack([candidate_footholds_m(self.geometry, c) for c in commands])
            aim = candidates[rows, legs, dst, footholds].copy()
        else:  # the paper's footholds
            aim = targets[rows, legs, dst].copy()
        ground_z = targets[:, :1, LegState.FRONT, 2]  # every foothold of a command is level
        depths = np.array([depth_range_m(self.geometry, c) for c in commands])
        depth = ground_z - self.feet_m[:, :, 2]  # below the nominal ground: positive
        ground = ground_plane(self.feet_m[..., :2], depth, self.support)
        kept = np.clip(depth - ground, depths[:, :1], depths[:, 1:])
        stance = (src != LegState.LIFTED) & (dst != LegState.LIFTED)
        aim[..., 2] -= np.where(stance, kept, 0.0)
        return aim, ground_z, depths

    def _move(
        self, aim: np.ndarray, src: np.ndarray, dst: np.ndarray, chunking: Chunking
    ) -> np.ndarray:
        """Servo targets from the commanded feet to ``aim``, then held: (N, K, 18)."""
        shares = _shares(self.swing, self.n_waypoints)[src, dst]  # (N, 6, W, 3)
        start = self.feet_m[:, :, None, :]
        path = start + shares * (aim[:, :, None, :] - start)  # (N, 6, W, 3)
        angles = leg_angles(self.geometry, path.transpose(0, 2, 1, 3))  # (N, W, 18)
        k = chunking.move_substeps
        if self.playback:  # each leg's largest joint at one speed, as the table does
            per_leg = angles.reshape(len(aim), self.n_waypoints, N_LEGS, 3).transpose(0, 2, 1, 3)
            reached = servo_timing(per_leg)  # (N, 6, W)
            moved = np.empty((len(aim), N_LEGS, k, 3))
            for index in np.ndindex(*reached.shape[:2]):
                weights = interpolation_matrix(self.n_waypoints, k, reached[index])
                moved[index] = weights @ per_leg[index]
            move = moved.transpose(0, 2, 1, 3).reshape(len(aim), k, 3 * N_LEGS)
        else:
            move = np.einsum("kw,nwj->nkj", interpolation_matrix(self.n_waypoints, k), angles)
        hold = np.repeat(move[:, -1:], chunking.settle_substeps, axis=1)
        return np.concatenate([move, hold], axis=1)

    def transition(
        self,
        src: np.ndarray,
        dst: np.ndarray,
        commands: list[WalkCommand],
        chunking: Chunking,
        run: Callable[[np.ndarray, slice, bool], tuple[np.ndarray, np.ndarray]],
        touch: np.ndarray,
        foot_position: np.ndarray,
        support_threshold_n: float,
        footholds: np.ndarray | None = None,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Carry out one transition of every robot, leg states ``src`` -> ``dst`` (N, 6),
        each landing foot on its chosen foothold (``footholds`` (N, 6), indices into
        ``hexagait.facts.FOOTHOLD_SHARES``; the paper's where not given).

        ``run(controls, substeps, revised)`` rolls the robots on through
        ``substeps`` of the ``controls`` (N, K, 18) as the servos carry them out
        (stuck joints, late commands; ``revised``: the reflex changed them since
        the last call), and returns that chunk's trajectories and sensor data;
        ``touch`` and ``foot_position`` are the sensor data's columns for the
        feet. Returns the whole transition's trajectories and
        sensor data.
        """
        placed = (src == LegState.LIFTED) & (dst != LegState.LIFTED)
        if footholds is not None:  # a landing foot takes its new one; a standing foot keeps its
            self.foothold = np.where(placed, footholds, self.foothold).astype(np.int8)
        self.foothold[dst == LegState.LIFTED] = 0
        aim, ground_z, depths = self._aims(src, dst, commands, self.foothold)
        feet = _LandingFeet.start(aim, src, dst, placed, self.in_contact)
        controls = self._move(aim, src, dst, chunking)
        states, sensors = [], []
        bounds = chunking.bounds
        revised = True
        for number, (first, end) in enumerate(bounds):
            trajectory, sensordata = run(controls, slice(first, end), revised)
            states.append(trajectory)
            sensors.append(sensordata)
            if number == len(bounds) - 1:
                break
            moving = end < chunking.move_substeps
            changed, positions_m = self._answer_touches(
                feet, sensordata, touch, foot_position, support_threshold_n, moving
            )
            if not moving:  # the move is done: lower what is in the air
                changed |= feet.lower(positions_m, LOWER_M_S * (end - first) * chunking.timestep_s)
            revised = bool(changed.any())
            if revised:
                feet.aim = _within_reach(feet.aim, ground_z, depths)
                held = leg_angles(self.geometry, feet.aim)  # (N, 18)
                columns = np.repeat(changed, 3, axis=1)[:, None, :]  # (N, 1, 18)
                controls[:, end:] = np.where(columns, held[:, None, :], controls[:, end:])
        self.feet_m = feet.aim
        last = sensors[-1][:, -1]
        self.support = (dst != LegState.LIFTED) & (last[:, touch] > support_threshold_n)
        self.in_contact = (dst != LegState.LIFTED) & (last[:, touch] > 0.0)
        return np.concatenate(states, axis=1), np.concatenate(sensors, axis=1)

    def _answer_touches(
        self,
        feet: _LandingFeet,
        sensordata: np.ndarray,
        touch: np.ndarray,
        foot_position: np.ndarray,
        support_threshold_n: float,
        moving: bool,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Answer one chunk's touches (``sensordata`` (N, K, nsensordata)): a landing foot
        that touched a bump stops where it is, pressed as a standing one; one stopped on a
        bump it has lost heads for its target again. Return which feet's aims changed
        (N, 6), and where the feet are at the chunk's end (N, 6, 3), body frame.

        While the move is under way (``moving``), a touch counts only where a
        leg stays on the ground: otherwise the landing feet lift the body.
        """
        force = sensordata[:, :, touch].max(axis=1)
        # Found: a landing foot once it carries load, a holding one at its first contact.
        loaded = force > np.where(feet.holding, 0.0, support_threshold_n)
        touched = feet.landing & ~feet.found & loaded
        if moving:
            touched &= feet.supported[:, None]
        positions_m = sensordata[:, -1, foot_position]  # (N, 6, 3), body frame
        # A touch is a bump when it is higher than the ground the standing feet are on
        # (their plane, in the body's frame, so a low or tilted body does not fool it).
        # A landing foot stops on a bump; on ordinary ground it goes on to its target,
        # pressed in as on flat ground. A holding foot stops where it finds the floor.
        last_force = sensordata[:, -1, touch]
        standing = feet.stance & (last_force > support_threshold_n)
        plane_z = ground_plane(positions_m[..., :2], positions_m[..., 2], standing)
        early = touched & (feet.holding | (positions_m[..., 2] > plane_z + BUMP_M))
        # A foot stopped on a bump that has lost it (the body rose off it) heads for
        # its target again.
        lost = feet.stopped & (last_force <= 0.0)
        feet.aim = np.where(lost[..., None], feet.nominal_aim, feet.aim)
        feet.aim = np.where(early[..., None], positions_m - [0.0, 0.0, self.press_m], feet.aim)
        feet.found = (feet.found & ~lost) | touched
        feet.stopped = (feet.stopped & ~lost) | early
        return early | lost, positions_m


@dataclass
class _LandingFeet:
    """The feet of one transition as the reflex follows them from chunk to chunk, (N, 6)
    each but ``aim`` (N, 6, 3) and ``supported`` (N,).

    Attributes
    ----------
    aim, nominal_aim:
        Where each foot is commanded now, and its target (body frame).
    landing:
        Feet that come down to find the floor: landing legs, and ``holding`` ones.
    holding:
        Legs told to stay down where they are that touched nothing at the end
        of the last transition: they lower to find the floor.
    stance:
        Legs on the ground at both ends of the transition.
    supported:
        Robots with a leg staying on the ground.
    found:
        Feet that are not landing, or have touched.
    stopped:
        Found feet stopped on a bump, short of their target.
    """

    aim: np.ndarray
    nominal_aim: np.ndarray
    landing: np.ndarray
    holding: np.ndarray
    stance: np.ndarray
    supported: np.ndarray
    found: np.ndarray
    stopped: np.ndarray

    @classmethod
    def start(
        cls,
        aim: np.ndarray,
        src: np.ndarray,
        dst: np.ndarray,
        placed: np.ndarray,
        in_contact: np.ndarray,
    ) -> _LandingFeet:
        """The feet at a transition's start, aiming at ``aim``, leg states ``src`` ->
        ``dst``; ``placed``: the legs that land, ``in_contact``: the feet that touched the
        floor at the end of the last transition."""
        # A leg told to stay down where it is, but touching nothing, lowers to find the floor.
        holding = (src == dst) & (dst != LegState.LIFTED) & ~in_contact
        landing = placed | holding
        found = ~landing  # a landing foot is found once it touches
        stance = (src != LegState.LIFTED) & (dst != LegState.LIFTED)
        return cls(
            aim=aim,
            nominal_aim=aim.copy(),
            landing=landing,
            holding=holding,
            stance=stance,
            # With no leg staying on the ground (standing up from the belly), the landing
            # feet lift the body: they touch the floor early and must go on down.
            supported=stance.any(axis=1),
            found=found,
            stopped=np.zeros_like(found),  # ... and stopped there, short of its target
        )

    def lower(self, positions_m: np.ndarray, step_m: float) -> np.ndarray:
        """Lower the landing feet still in the air, at ``positions_m`` (N, 6, 3), by ``step_m``
        (the move is done: they look for the floor below it); return which (N, 6)."""
        lower = self.landing & ~self.found
        # A step below where the foot is: the command leads the foot by one step,
        # and never pulls back a foot the servo has not yet brought to its aim.
        deeper = np.minimum(self.aim[..., 2], positions_m[..., 2] - step_m)
        self.aim[..., 2] = np.where(lower, deeper, self.aim[..., 2])
        return lower


def ground_plane(feet_xy_m: np.ndarray, depth_m: np.ndarray, support: np.ndarray) -> np.ndarray:
    """The plane through the supporting feet's depths, least squares, at every foot (N, 6).

    Feet (N, 6, 2) in the body frame (``sensing.plane_fit``). Taking it out
    of every foot's height turns and lifts the body onto the ground's plane,
    so that the legs keep their reach on a slope or a stair.
    """
    plane = plane_fit(feet_xy_m, depth_m, support)
    design = np.concatenate([np.ones((*depth_m.shape, 1)), feet_xy_m], axis=2)  # (N, 6, 3)
    return np.einsum("nlj,nj->nl", design, plane)


def _within_reach(aim: np.ndarray, ground_z: np.ndarray, depths: np.ndarray) -> np.ndarray:
    """Feet (N, 6, 3) with their depth below the nominal ground within reach."""
    out = aim.copy()
    depth = np.clip(ground_z - aim[..., 2], depths[:, :1], depths[:, 1:])
    out[..., 2] = ground_z - depth
    return out
