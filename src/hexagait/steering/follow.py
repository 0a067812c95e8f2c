"""Closed-loop walking: hold a heading, follow a path, by steering the walking command.

A hexapod is holonomic: it can walk any heading without turning. The
follower keeps the body's yaw where it started and, every transition,
commands the translation toward a point ``lookahead_m`` ahead on the path
(pure pursuit), with a turn that cancels the yaw error. The leg-state policy
is a gait's (the library's learned gait nearest the needed heading, or the
scripted tripod); only the footholds change with the command, so a state
sequence learned for one command walks any other. Commands are rounded
(``heading_step_deg``, ``turn_step``, ``stride_step``) so that the footholds of a
walk are a few dozen cached tables, not one a transition.

A walk stops on its waypoints rather than striding past them. A tripod moves
its body a whole stroke (6 cm) in one transition, so at full stride a corner
lies up to 3 cm from the nearest pose the walk passes through. Near a waypoint the
follower aims at the waypoint itself and picks, every transition, the stride
(``WalkCommand.stride``) whose foreseen pose is nearest it: the feet that
stand through the transition stay where they are on the ground, so the body
moves against their move in its frame (``stance_feet_move_m``). Waypoints
with no edge of ``landing_spacing_m`` or longer either side sample a curve
and are walked through at full stride.
"""

from __future__ import annotations

import csv
import io
import json
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from hexagait.atomic import atomic_write_text
from hexagait.env import HexapodGaitEnv
from hexagait.gaits import tripod_from_s0
from hexagait.robot.codec import state_legs_table
from hexagait.robot.command import WalkCommand
from hexagait.robot.footholds import foot_targets_m, stance_feet_move_m
from hexagait.robot.legs import LegState
from hexagait.robot.names import LEGS
from hexagait.scenario import Scenario
from hexagait.sim.playback import Playback
from hexagait.sim.sensing import wrap_deg
from hexagait.states import parse_state
from hexagait.tomlfile import read_text_file
from hexagait.walk import along_across_m

Policy = Callable[[int], int]

PATH_PRESETS = ("square", "figure-eight")


@dataclass(frozen=True)
class Steering:
    """How pose errors become a command.

    Attributes
    ----------
    lookahead_m:
        How far ahead on the path the follower aims.
    turn_per_deg:
        Turn share (``WalkCommand.from_heading``'s ``turn``) per degree of yaw error.
    max_turn:
        Largest turn share used to hold the yaw.
    heading_step_deg, turn_step:
        Rounding of the commanded heading and turn.
    goal_tolerance_m:
        The walk has reached the path's last point within this.
    stride_step:
        Rounding of the stride near a waypoint, and the shortest stride.
    landing_spacing_m:
        A waypoint at least this far from the one before or after it is stopped on;
        closer ones (a sampled curve) are walked through.
    landing_tolerance_m:
        A stop on a waypoint is done within this of it (or where no stride comes
        closer).
    landing_transitions:
        Most transitions a stop on a waypoint other than the goal may take.
    yaw_deadband_deg:
        Yaw error let be: within it the footholds do not turn (0: every error is
        turned against, as the path follower does).
    """

    lookahead_m: float = 0.08
    turn_per_deg: float = 0.05
    max_turn: float = 0.3
    heading_step_deg: float = 5.0
    turn_step: float = 0.05
    goal_tolerance_m: float = 0.02
    stride_step: float = 0.1
    landing_spacing_m: float = 0.1
    landing_tolerance_m: float = 0.005
    landing_transitions: int = 5
    yaw_deadband_deg: float = 0.0

    def __post_init__(self) -> None:
        for name in (
            "lookahead_m",
            "heading_step_deg",
            "turn_step",
            "goal_tolerance_m",
            "landing_spacing_m",
            "landing_tolerance_m",
            "landing_transitions",
        ):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be positive, got {getattr(self, name)}")
        if not 0.0 <= self.max_turn < 1.0:
            raise ValueError(f"max_turn must be in [0, 1), got {self.max_turn}")
        if not 0.0 < self.stride_step <= 1.0:
            raise ValueError(f"stride_step must be in (0, 1], got {self.stride_step}")
        if not self.yaw_deadband_deg >= 0.0:
            raise ValueError(f"yaw_deadband_deg must be 0 or more, got {self.yaw_deadband_deg}")

    def strides(self) -> np.ndarray:
        """Every stride a stop on a waypoint may use, shortest first, ending at 1."""
        count = math.floor(1.0 / self.stride_step + 1e-9)
        shares = np.round(self.stride_step * np.arange(1, count + 1), 9)  # 0.3, not 0.30..04
        return np.unique(np.append(shares[shares < 1.0 - 1e-9], 1.0))

    def command(self, direction_deg: float, yaw_error_deg: float) -> WalkCommand:
        """The rounded command that walks ``direction_deg`` (body frame) and turns
        against ``yaw_error_deg`` (target minus actual; none within the deadband)."""
        heading = self.heading_step_deg * round(direction_deg / self.heading_step_deg)
        if abs(yaw_error_deg) <= self.yaw_deadband_deg:
            yaw_error_deg = 0.0
        turn = float(np.clip(self.turn_per_deg * yaw_error_deg, -self.max_turn, self.max_turn))
        turn = self.turn_step * round(turn / self.turn_step)
        return WalkCommand.from_heading(float(wrap_deg(np.array(heading))), turn)

    def commands(self) -> list[WalkCommand]:
        """Every command :meth:`command` can give (each rounded heading and turn), at full
        stride: a shorter stride is a shorter move of every leg, never a slower one."""
        turns = self.turn_step * np.arange(
            -math.floor(self.max_turn / self.turn_step),
            math.floor(self.max_turn / self.turn_step) + 1,
        )
        headings = self.heading_step_deg * np.arange(round(360.0 / self.heading_step_deg))
        return [
            WalkCommand.from_heading(float(wrap_deg(np.array(h))), float(t))
            for h in headings
            for t in turns
        ]


def preset_path(name: str, size_m: float = 1.0, points: int = 200) -> np.ndarray:
    """A preset path, shape (M, 2), from the origin: a ``size_m`` square walked
    counter-clockwise, or a figure eight of two ``size_m``-wide loops."""
    if name == "square":
        s = size_m
        return np.array([[0.0, 0.0], [s, 0.0], [s, s], [0.0, s], [0.0, 0.0]])
    if name == "figure-eight":
        t = np.linspace(0.0, 2.0 * np.pi, points)
        # Two circles of diameter size_m touching at the origin, left loop first.
        return np.stack([size_m * np.sin(t), 0.5 * size_m * np.sin(2.0 * t)], axis=1)
    raise ValueError(f"unknown path {name!r}; presets are {', '.join(PATH_PRESETS)} or a CSV file")


def read_path(path: str | Path) -> np.ndarray:
    """Waypoints from a CSV of ``x,y`` rows in metres (a header line allowed)."""
    text = read_text_file(path, "path CSV")
    rows = [r for r in csv.reader(io.StringIO(text)) if r and any(c.strip() for c in r)]
    if rows and not _numeric(rows[0]):
        rows = rows[1:]
    try:
        points = np.array([[float(r[0]), float(r[1])] for r in rows])
    except (ValueError, IndexError):
        raise ValueError(f"{path}: every row must be x,y in metres") from None
    if len(points) < 2 or not np.all(np.isfinite(points)):
        raise ValueError(f"{path}: a path needs at least two finite x,y waypoints")
    return points


def _numeric(row: list[str]) -> bool:
    try:
        [float(c) for c in row[:2]]
    except ValueError:
        return False
    return True


def load_path(spec: str) -> np.ndarray:
    """A preset's name or a CSV file's path."""
    if spec in PATH_PRESETS or not Path(spec).is_file():
        return preset_path(spec)
    return read_path(spec)


def _project(
    path: np.ndarray, point: np.ndarray, window_m: tuple[float, float] | None = None
) -> tuple[float, float]:
    """Arc length along ``path`` of the point nearest ``point``, and the distance to it;
    within the arc lengths ``window_m`` where given (a closed path passes its start twice)."""
    starts, ends = path[:-1], path[1:]
    edges = ends - starts
    lengths = np.hypot(edges[:, 0], edges[:, 1])
    before = np.concatenate([[0.0], np.cumsum(lengths)[:-1]])
    t = np.einsum("ij,ij->i", point - starts, edges) / np.maximum(lengths**2, 1e-18)
    if window_m is None:
        low, high = np.zeros(len(edges)), np.ones(len(edges))
    else:
        low = (window_m[0] - before) / np.maximum(lengths, 1e-18)
        high = (window_m[1] - before) / np.maximum(lengths, 1e-18)
    usable = (high >= 0.0) & (low <= 1.0)
    t = np.clip(t, np.clip(low, 0.0, 1.0), np.clip(high, 0.0, 1.0))
    nearest = starts + t[:, None] * edges
    distances = np.where(usable, np.hypot(*(point - nearest).T), np.inf)
    best = int(np.argmin(distances))
    return float(before[best] + t[best] * lengths[best]), float(distances[best])


def _point_at(path: np.ndarray, arc_m: float) -> np.ndarray:
    edges = np.diff(path, axis=0)
    lengths = np.hypot(edges[:, 0], edges[:, 1])
    cumulative = np.concatenate([[0.0], np.cumsum(lengths)])
    arc_m = min(max(arc_m, 0.0), cumulative[-1])
    i = min(int(np.searchsorted(cumulative, arc_m, side="right")) - 1, len(lengths) - 1)
    return path[i] + (arc_m - cumulative[i]) / max(lengths[i], 1e-18) * edges[i]


@dataclass(frozen=True)
class PathWalk:
    """A walk along a path: the planned waypoints and the walked poses, per transition."""

    path: np.ndarray
    x: np.ndarray
    y: np.ndarray
    yaw_deg: np.ndarray
    tilt_deg: np.ndarray
    falls: int
    commands: tuple[str, ...]
    transition_s: float
    reached: bool
    progress_m: np.ndarray
    """The follower's progress along the path after each transition (arc length)."""
    start_xy: tuple[float, float] = (0.0, 0.0)
    """Where the walk started (the path's frame: the robot at its origin, heading +x)."""

    @property
    def transitions(self) -> int:
        """Transitions walked."""
        return len(self.x)

    def along_across_m(self, heading_deg: float) -> tuple[float, float]:
        """Where the walk ended, from its start at the origin, along ``heading_deg`` and
        across it."""
        return along_across_m(float(self.x[-1]), float(self.y[-1]), heading_deg)

    def errors_m(self) -> np.ndarray:
        """Distance of each walked pose from the planned path (its nearest point)."""
        points = np.stack([self.x, self.y], axis=1)
        return np.array([_project(self.path, p)[1] for p in points])

    def waypoint_errors_m(self) -> np.ndarray:
        """For every waypoint, the walk's closest approach to it during its own visit.

        A waypoint's visit is the stretch of the walk whose progress along the
        path lies between the middles of the path's edges either side of it (the
        start pose included, at the path's start); where the walk's progress
        jumped over that stretch, the poses either side of the jump. A closed
        path's last waypoint is judged on the walk's end, not on its start.
        """
        points = np.concatenate([[self.start_xy], np.stack([self.x, self.y], axis=1)])
        progress = np.concatenate([[0.0], self.progress_m])
        arc = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(self.path, axis=0).T))])
        middles = (arc[:-1] + arc[1:]) / 2
        low = np.concatenate([[-np.inf], middles])
        high = np.concatenate([middles, [np.inf]])
        errors = []
        for waypoint, lo, hi in zip(self.path, low, high, strict=True):
            visit = np.flatnonzero((progress >= lo) & (progress <= hi))
            if not len(visit):  # jumped over: the last pose before and the first after
                before = np.flatnonzero(progress < lo)
                visit = np.array([before[-1], min(before[-1] + 1, len(progress) - 1)])
            errors.append(float(np.min(np.hypot(*(points[visit] - waypoint).T))))
        return np.array(errors)

    def summary(self) -> dict[str, object]:
        """Path errors, each waypoint's error in its visit, time, speed and yaw, for JSON and
        the CLI."""
        errors = self.errors_m()
        waypoints = self.waypoint_errors_m()
        steps = np.hypot(
            np.diff(np.concatenate([[0.0], self.x])), np.diff(np.concatenate([[0.0], self.y]))
        )
        duration_s = self.transitions * self.transition_s
        return {
            "transitions": self.transitions,
            "duration_s": duration_s,
            "reached_goal": self.reached,
            "mean_path_error_m": float(errors.mean()),
            "max_path_error_m": float(errors.max()),
            "waypoint_errors_m": waypoints.tolist(),
            "mean_waypoint_error_m": float(waypoints.mean()),
            "max_waypoint_error_m": float(waypoints.max()),
            "end_error_m": float(
                np.hypot(self.x[-1] - self.path[-1, 0], self.y[-1] - self.path[-1, 1])
            ),
            "walked_m": float(steps.sum()),
            "speed_m_s": float(steps.sum() / duration_s),
            "max_yaw_error_deg": float(np.max(np.abs(wrap_deg(self.yaw_deg - self.yaw_deg[0])))),
            "max_tilt_deg": float(self.tilt_deg.max()),
            "falls": self.falls,
            "commands_used": len(set(self.commands)),
        }


_TRACKED = ("x", "y", "yaw_deg", "tilt_deg", "fallen")
"""What :func:`follow_path` keeps of each transition's info, besides its command."""


def follow_path(
    env: HexapodGaitEnv,
    path: np.ndarray,
    steering: Steering | None = None,
    gaits: Mapping[str, Policy] | None = None,
    max_transitions: int = 600,
    on_step: Callable[[int, WalkCommand], None] | None = None,
    start_state: int = 0,
) -> PathWalk:
    """Walk ``path`` (M, 2), world metres from the start pose, closed loop, from rest in
    ``start_state`` (s0: on the belly).

    ``gaits`` maps library command names to leg-state policies; each
    transition uses the one whose heading is nearest the needed one (the
    scripted tripod without a library). The walk stops on each waypoint that
    ends or starts a long edge (:class:`_Stops`) and ends on its goal or after
    ``max_transitions``.
    """
    steering = steering or Steering()
    path = _checked_path(path)
    policies = _policies(gaits)
    observation, info = env.reset(options={"state": start_state})
    sensed = int(observation)
    yaw = hold_yaw = info["yaw_deg"]
    rows: dict[str, list] = {k: [] for k in (*_TRACKED, "command", "progress_m")}
    reached = False
    start = here = np.array([info["x"], info["y"]])
    arc = _progress(path, here, 0.0, steering)
    stops = _Stops(path, steering)
    for step in range(max_transitions):
        chosen = stops.transition(env, policies, sensed, here, arc, yaw, hold_yaw)
        if chosen is None:  # on the goal
            reached = True
            break
        command, action = chosen
        env.steer(command)
        observation, _, _, _, info = env.step(action)
        sensed = int(observation)
        here, yaw = np.array([info["x"], info["y"]]), info["yaw_deg"]
        arc = _progress(path, here, arc, steering)
        for key in _TRACKED:
            rows[key].append(info[key])
        rows["command"].append(str(command))
        rows["progress_m"].append(arc)
        if on_step is not None:
            on_step(step, command)
    return _path_walk(path, rows, env.config.transition_s, reached, start)


class _Stops:
    """The waypoints a walk stops on, and the stride that brings the body onto the next.

    A waypoint is a stop where the edge before it or after it is ``landing_spacing_m``
    or longer (closer waypoints sample a curve); the goal always is. A stop is done
    once the body is within ``landing_tolerance_m`` of it, where no stride foresees it
    closer, after ``landing_transitions`` transitions within reach of it, or once the
    walk's progress has passed it by a lookahead; the goal's stop is done only within
    the goal tolerance.
    """

    def __init__(self, path: np.ndarray, steering: Steering) -> None:
        self.path, self.steering = path, steering
        edges_m = np.hypot(*np.diff(path, axis=0).T)
        self.arcs_m = np.concatenate([[0.0], np.cumsum(edges_m)])
        long = edges_m >= steering.landing_spacing_m
        ends_or_starts = long[:-1] | long[1:]  # of the waypoints between the start and goal
        self.indices = [int(i) + 1 for i in np.flatnonzero(ends_or_starts)]
        self.indices.append(len(path) - 1)
        self.strides = steering.strides()
        self.current = 0
        self.tries = 0
        self.previous: int | None = None
        self.successor: dict[int, int] = {}  # each state the gait commanded: what came next

    @property
    def on_goal(self) -> bool:
        """Whether the walk stops next on the goal."""
        return self.current == len(self.indices) - 1

    def arc_m(self, stop: int) -> float:
        """Arc length of waypoint ``stop`` along the path."""
        return float(self.arcs_m[stop])

    def approaching(self, arc: float, stop: int) -> bool:
        """Whether progress ``arc`` is within two lookaheads of waypoint ``stop`` (a closed
        path's goal is where it starts)."""
        return arc + 2 * self.steering.lookahead_m >= self.arc_m(stop)

    def transition(
        self,
        env: HexapodGaitEnv,
        policies: dict[WalkCommand, Policy],
        sensed: int,
        here: np.ndarray,
        arc: float,
        yaw_deg: float,
        hold_yaw_deg: float,
    ) -> tuple[WalkCommand, int] | None:
        """The next transition's walking command and leg state, from the sensed state at
        ``here`` (progress ``arc``, heading ``yaw_deg``), or None on the goal."""
        if (stop := self.next(arc, here)) is None:
            return None
        command = self.aim(stop, arc, here, yaw_deg, hold_yaw_deg)
        action = _nearest(policies, command)(sensed)
        self.commanded(action)
        while (strided := self.stride(env, command, action, here, arc, yaw_deg, stop)) is None:
            if (stop := self.next(arc, here)) is None:  # that stop is done: aim at the next
                return None
            command = self.aim(stop, arc, here, yaw_deg, hold_yaw_deg)
        return strided, action

    def aim(
        self, stop: int, arc: float, here: np.ndarray, yaw_deg: float, hold_yaw_deg: float
    ) -> WalkCommand:
        """The command toward the pursuit target (:func:`_pursuit_target`, up to waypoint
        ``stop``) from ``here`` at ``yaw_deg``, turning back to ``hold_yaw_deg``, at full
        stride."""
        target = _pursuit_target(self.path, arc, self.steering, self.arc_m(stop))
        world_deg = math.degrees(math.atan2(target[1] - here[1], target[0] - here[0]))
        turn_deg = float(wrap_deg(np.array(hold_yaw_deg - yaw_deg)))
        return self.steering.command(world_deg - yaw_deg, turn_deg)

    def commanded(self, action: int) -> None:
        """Note the state the gait commands next (what follows what, for the foresight)."""
        if self.previous is not None:
            self.successor[self.previous] = action
        self.previous = action

    def next(self, arc: float, here: np.ndarray) -> int | None:
        """The waypoint the walk stops on next, at progress ``arc`` and position ``here``
        (None: the goal is reached)."""
        while self.current < len(self.indices):
            stop = self.indices[self.current]
            goal = self.on_goal
            distance = float(np.hypot(*(self.path[stop] - here)))
            near = self.approaching(arc, stop) and distance < self.steering.landing_tolerance_m
            tired = self.tries >= self.steering.landing_transitions
            if goal:
                done = distance < self.steering.goal_tolerance_m and (near or tired)
            else:
                passed = arc > self.arc_m(stop) + self.steering.lookahead_m
                done = near or passed or tired
            if not done:
                return stop
            self.current, self.tries = self.current + 1, 0
        return None

    def stride(
        self,
        env: HexapodGaitEnv,
        command: WalkCommand,
        action: int,
        here: np.ndarray,
        arc: float,
        yaw_deg: float,
        stop: int,
    ) -> WalkCommand | None:
        """``command`` at the stride that brings the body nearest waypoint ``stop``, where
        it can be reached this transition or the next, at a stride of its own; at full
        stride where neither reaches it (or progress ``arc`` is not near it yet), or where
        no stride brings the body closer (the stop is done then; None on the goal, within
        its tolerance).

        The next transition is foreseen as the one that followed ``action`` when the gait
        last commanded it (none before it has). A gait that pushes with one tripod while
        it lifts the other can only pull the body back in the transition that lands the
        other, and sets there how short its next push may be.
        """
        if not self.approaching(arc, stop):
            return command
        strided = [command.strided(float(k)) for k in self.strides]
        ends = np.stack([foot_targets_m(env.scenario.geometry, c) for c in strided])
        rotation = _body_to_world(yaw_deg)
        start = foot_targets_m(env.scenario.geometry, env.command)
        state = env.simulator.commanded[0]
        first = _foreseen_m(env.scenario, start, state, action, ends) @ rotation
        after = self.successor.get(action, action)  # unknown: the same state held
        second = np.stack(
            [_foreseen_m(env.scenario, end, action, after, ends) @ rotation for end in ends]
        )  # (K, K, 2): this transition's stride, then the next one's
        waypoint = self.path[stop]
        distance = float(np.hypot(*(waypoint - here)))
        heading = (waypoint - here) / max(distance, 1e-12)
        reach = distance - self.steering.landing_tolerance_m
        one = here + first  # (K, 2)
        two = one[:, None, :] + second  # (K, K, 2)
        if float(np.max((one - here) @ heading)) >= reach:
            errors = np.hypot(*(one - waypoint).T)
        elif float(np.max((two - here) @ heading)) >= reach:
            errors = np.min(np.linalg.norm(two - waypoint, axis=2), axis=1)
        else:
            return command  # out of reach for two transitions: walk on at full stride
        best = int(np.argmin(errors))
        self.tries += 1
        near_goal = distance < self.steering.goal_tolerance_m
        if errors[best] > distance - 0.001 and (near_goal or not self.on_goal):
            self.current, self.tries = self.current + 1, 0  # no stride brings it closer
            return None
        return strided[best]


def foreseen_moves_m(
    scenario: Scenario,
    footing: WalkCommand,
    state: int,
    action: int,
    commands: list[WalkCommand],
) -> np.ndarray:
    """The body's move in its own frame's x, y over the transition from ``state`` on the
    footholds of ``footing`` to ``action`` under each of ``commands``, foreseen from the
    feet that stand through it, shape (K, 2)
    (:func:`~hexagait.robot.footholds.stance_feet_move_m`; a missing leg stands on
    nothing, and a stuck one's foot does not move in the body's frame, whatever is
    commanded)."""
    start = foot_targets_m(scenario.geometry, footing)
    ends = np.stack([foot_targets_m(scenario.geometry, c) for c in commands])
    return _foreseen_m(scenario, start, state, action, ends)


def _foreseen_m(
    scenario: Scenario, start: np.ndarray, state: int, action: int, ends: np.ndarray
) -> np.ndarray:
    """:func:`foreseen_moves_m` from the foot targets (:func:`foot_targets_m`) the
    transition starts on (6, 3, 3) and may end on (K, 6, 3, 3)."""
    legs = state_legs_table()
    src, dst = (legs[int(s)].copy() for s in scenario.pin(np.array([state, action])))
    for leg in scenario.legs_with("missing"):
        src[LEGS.index(leg)] = dst[LEGS.index(leg)] = LegState.LIFTED
    stuck = [LEGS.index(leg) for leg in scenario.legs_with("stuck")]
    if stuck:
        ends = ends.copy()  # the caller's targets stay as they are
    for leg in stuck:
        ends[:, leg, dst[leg]] = start[leg, src[leg]]
    count = len(ends)
    feet = stance_feet_move_m(
        np.broadcast_to(start, ends.shape), ends, np.tile(src, (count, 1)), np.tile(dst, (count, 1))
    )
    return -feet[:, :2]


def _body_to_world(yaw_deg: float) -> np.ndarray:
    """The matrix that turns body-frame row vectors x, y into the world's at ``yaw_deg``."""
    c, s = math.cos(math.radians(yaw_deg)), math.sin(math.radians(yaw_deg))
    return np.array([[c, s], [-s, c]])


def _progress(path: np.ndarray, here: np.ndarray, arc: float, steering: Steering) -> float:
    """The follower's progress along ``path`` at ``here``, from its progress ``arc`` before:
    it only moves on, by at most a little more than a stroke (a closed path passes its
    start twice)."""
    progress, _ = _project(path, here, (arc - 0.02, arc + steering.lookahead_m + 0.1))
    return progress


def _checked_path(path: np.ndarray) -> np.ndarray:
    """``path`` as an (M, 2) float array of at least two waypoints, or a ValueError."""
    path = np.asarray(path, dtype=float)
    if path.ndim != 2 or path.shape[1] != 2 or len(path) < 2:
        raise ValueError("a path is at least two x,y waypoints")
    return path


def _pursuit_target(
    path: np.ndarray, arc: float, steering: Steering, stop_arc_m: float
) -> np.ndarray:
    """The point the follower aims at: ``lookahead_m`` ahead of arc length ``arc`` on
    ``path``, or the waypoint it stops on next (at ``stop_arc_m``) once the lookahead
    passes it."""
    if arc + steering.lookahead_m >= stop_arc_m:
        return _point_at(path, stop_arc_m)
    return _point_at(path, arc + steering.lookahead_m)


def _path_walk(
    path: np.ndarray,
    rows: dict[str, list],
    transition_s: float,
    reached: bool,
    start: np.ndarray,
) -> PathWalk:
    """The walk of ``path`` from the per-transition ``rows`` :func:`follow_path` kept."""
    return PathWalk(
        path=path,
        x=np.array(rows["x"]),
        y=np.array(rows["y"]),
        yaw_deg=np.array(rows["yaw_deg"]),
        tilt_deg=np.array(rows["tilt_deg"]),
        falls=int(np.sum(rows["fallen"])),
        commands=tuple(rows["command"]),
        transition_s=transition_s,
        reached=reached,
        progress_m=np.array(rows["progress_m"]),
        start_xy=(float(start[0]), float(start[1])),
    )


def _policies(gaits: Mapping[str, Policy] | None) -> dict[WalkCommand, Policy]:
    if not gaits:
        return {WalkCommand(): tripod_from_s0()}
    return {WalkCommand.parse(name): policy for name, policy in gaits.items()}


def _nearest(policies: dict[WalkCommand, Policy], command: WalkCommand) -> Policy:
    """The policy of the library command nearest ``command`` (by twist direction)."""
    if len(policies) == 1:
        return next(iter(policies.values()))
    wanted = np.array([command.vx, command.vy, command.yaw])
    wanted = wanted / np.linalg.norm(wanted)

    def closeness(c: WalkCommand) -> float:
        v = np.array([c.vx, c.vy, c.yaw])
        return float(v @ wanted / np.linalg.norm(v))

    return policies[max(policies, key=closeness)]


STANDING = parse_state("FBFBFB")
"""Where a playback starts: standing in the tripod's stance (its low swing lift would not
clear the floor with the body lying on it, as s0 does)."""


def playback_env(
    playback: Playback,
    steering: Steering | None = None,
    scenario: Scenario | None = None,
    reward: str = "fuzzy",
) -> HexapodGaitEnv:
    """An environment that plays every command the follower can give at servo speed."""
    scenario = scenario or Scenario()
    commands = (steering or Steering()).commands()
    return HexapodGaitEnv(
        reward, playback.config(scenario, commands=commands), playback.scenario(scenario)
    )


def line_path(heading_deg: float, length_m: float = 10.0) -> np.ndarray:
    """A straight path from the origin along ``heading_deg`` (world, from +x)."""
    h = math.radians(heading_deg)
    return np.array([[0.0, 0.0], [length_m * math.cos(h), length_m * math.sin(h)]])


def save_path_walk(walk: PathWalk, path: str | Path) -> Path:
    """The walk's summary, planned path and track as JSON (written atomically)."""
    data = {
        **walk.summary(),
        "planned_m": walk.path.tolist(),
        "track": {"x": walk.x.tolist(), "y": walk.y.tolist(), "yaw_deg": walk.yaw_deg.tolist()},
        "commands": list(walk.commands),
    }
    return atomic_write_text(path, json.dumps(data, indent=1))
