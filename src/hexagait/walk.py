"""Walk a policy on the dynamic model: the one walk runner, and the one summary of a walk.

Every walk (a training run's greedy evaluation, ``hexagait evaluate``, the
scripted gaits, the search's cycles, the video) goes through
:func:`walk_policy` on a :class:`hexagait.env.HexapodGaitEnv`, so that the
environment alone decides what a fall or diverged physics does, and every
walk is summarised, and written to JSON, by :class:`WalkSummary`.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, fields, replace
from typing import Any

import numpy as np

from hexagait.env import HexapodGaitEnv
from hexagait.facts import (
    GRAVITY_M_S2,
    MIN_TRANSPORT_M,
    STRAIGHT_RADIUS_M,
    STRAIGHT_TURN_DEG,
)
from hexagait.fields import check_count
from hexagait.gaits import GAITS, cycle_states, scripted_policy, strokes_per_cycle
from hexagait.robot.command import FORWARD, WalkCommand
from hexagait.robot.footholds import stroke_scale
from hexagait.robot.geometry import DEFAULT_GEOMETRY, HexapodGeometry
from hexagait.sim.sensing import Measurements
from hexagait.states import state_string

Policy = Callable[[int], int]
"""A policy maps the sensed state to the commanded one."""


MAX_WALK_CYCLES = 5_000
"""The longest scripted walk, in cycles (``hexagait gait``)."""

_MEASURED = (
    "x",
    "y",
    "yaw_deg",
    "tilt_deg",
    "min_height",
    "progress",
    "forward",
    "turn_deg",
    "body_contact",
    "fallen",
    "unstable",
    "foot_slip_m",
    "actuator_work_j",
    "positive_work_j",
    "electrical_energy_j",
    "friction_work_j",
)
"""``info`` keys a walk keeps from each transition."""


def along_across_m(dx_m: float, dy_m: float, heading_deg: float) -> tuple[float, float]:
    """A world displacement along ``heading_deg`` (from +x) and across it, to its left."""
    heading = np.radians(heading_deg)
    c, s = np.cos(heading), np.sin(heading)
    return float(c * dx_m + s * dy_m), float(c * dy_m - s * dx_m)


@dataclass(frozen=True)
class Walk:
    """One robot's transitions; each array has shape (T,), poses at the end of each transition.

    ``start`` is the state it started in at rest, at ``start_x``, ``start_y``,
    heading ``start_yaw_deg``; ``sensed`` holds the state reached after each
    transition and ``commanded`` the action. ``command`` is the walking
    command, its heading taken in the world frame (a walk starts facing +x).
    """

    start: int
    start_x: float
    start_y: float
    start_yaw_deg: float
    commanded: np.ndarray
    sensed: np.ndarray
    reward: np.ndarray
    """Per transition: the environment's reward (its own reward function's)."""
    x: np.ndarray
    y: np.ndarray
    yaw_deg: np.ndarray
    tilt_deg: np.ndarray
    min_height: np.ndarray
    progress: np.ndarray
    """Per transition: metres along the command (``Measurements.progress``)."""
    forward: np.ndarray
    turn_deg: np.ndarray
    """Per transition: metres ahead in the heading it started with, and its heading
    change (``Measurements.forward``, ``turn_deg``): a transition's outcome as the
    search's graph records it."""
    body_contact: np.ndarray
    fallen: np.ndarray
    unstable: np.ndarray
    foot_slip_m: np.ndarray
    """Per transition and leg (T, 6): ground distance moved while loaded."""
    actuator_work_j: np.ndarray
    positive_work_j: np.ndarray
    electrical_energy_j: np.ndarray
    friction_work_j: np.ndarray
    """Per transition: the servos' net and positive work, what they drew from the supply,
    and the feet's friction losses."""
    transition_s: float
    command: WalkCommand = FORWARD
    geometry: HexapodGeometry = DEFAULT_GEOMETRY
    mass_kg: float = DEFAULT_GEOMETRY.total_mass_kg
    feet: np.ndarray | None = None
    """Per transition: the state the feet's sensors reported (``Measurements.sensed_state``).
    ``sensed`` is what the policy acted on: the same, except where the state is the target
    last commanded (``SimConfig.state``), where a missing leg's foot never touches."""

    @property
    def transitions(self) -> int:
        """Number of transitions walked."""
        return len(self.commanded)

    def first(self, transitions: int) -> Walk:
        """The same walk cut after ``transitions`` transitions."""
        per_transition = {
            f.name: getattr(self, f.name)[:transitions]
            for f in fields(self)
            if isinstance(getattr(self, f.name), np.ndarray)
        }
        return replace(self, **per_transition)

    def along_across_m(self, skip: int = 0) -> tuple[float, float]:
        """World displacement after the first ``skip`` transitions along the command's
        heading and across it (to its left): +x and +y for the forward command."""
        x0 = self.start_x if skip == 0 else self.x[skip - 1]
        y0 = self.start_y if skip == 0 else self.y[skip - 1]
        return along_across_m(self.x[-1] - x0, self.y[-1] - y0, self.command.heading_deg)

    def speed_m_s(self, skip: int = 0) -> float:
        """Mean speed along the command after the first ``skip`` transitions (from the
        start pose when 0): along its world heading for a translation (+x forward),
        the progress summed over the transitions where the command turns."""
        duration_s = (self.transitions - skip) * self.transition_s
        if self.command.yaw:
            return float(np.sum(self.progress[skip:]) / duration_s)
        return self.along_across_m(skip)[0] / duration_s

    def yaw_rate_deg_s(self, skip: int = 0) -> float:
        """Mean turning rate after the first ``skip`` transitions, counter-clockwise."""
        yaw0 = self.start_yaw_deg if skip == 0 else self.yaw_deg[skip - 1]
        turned = np.sum(np.diff(np.unwrap(np.radians([yaw0, *self.yaw_deg[skip:]]))))
        return float(np.degrees(turned) / ((self.transitions - skip) * self.transition_s))


def walk_policy(
    env: HexapodGaitEnv,
    policy: Policy,
    transitions: int,
    start_state: int = 0,
    on_step: Callable[[int, int], None] | None = None,
) -> Walk:
    """Reset ``env`` at rest in ``start_state`` and follow ``policy`` for ``transitions``.

    A fall does not stop the walk (it is recorded); what diverged physics
    does is the environment's decision (it puts the robot back in s0).
    ``on_step(sensed, commanded)`` is called after each transition, with the
    state the transition started from and the action.
    """
    observation, info = env.reset(options={"state": start_state})
    sensed = int(observation)
    start = (float(info["x"]), float(info["y"]), float(info["yaw_deg"]))
    rows: dict[str, list[Any]] = {k: [] for k in ("commanded", "sensed")}
    measured = []
    for _ in range(transitions):
        action = int(policy(sensed))
        m, observation = env.carry_out(action)  # judged at the end, in one batch
        if on_step is not None:
            on_step(sensed, action)
        sensed = int(observation)
        rows["commanded"].append(action)
        rows["sensed"].append(sensed)
        measured.append(m)
    walked = {k: np.array(v) for k, v in rows.items()}
    if measured:
        every = Measurements.stacked(measured)
        walked["reward"] = env.rewards(every)
        walked |= {k: getattr(every, k) for k in _MEASURED}
        walked["feet"] = every.sensed_state
    else:
        walked |= {k: np.array([]) for k in ("reward", *_MEASURED)}
    return Walk(
        start_state,
        *start,
        **walked,
        transition_s=env.config.transition_s,
        command=env.scenario.command,
        geometry=env.scenario.geometry,
        mass_kg=env.scenario.total_mass_kg,
    )


def loop_span(sensed: list[int] | np.ndarray, start: int = 0) -> tuple[int, int] | None:
    """Where a deterministic walk starts repeating: positions ``(first, repeat)`` in
    ``start, sensed[0], sensed[1], ...`` of a state's first visit and its first repeat.

    Position ``i`` is the state transition ``i`` starts from, so transitions
    ``first..repeat-1`` are the loop and those before it lead into it. None
    when no state repeats.
    """
    seen: dict[int, int] = {}
    for position, state in enumerate([start, *[int(s) for s in sensed]]):
        if state in seen:
            return seen[state], position
        seen[state] = position
    return None


def gait_cycle(sensed: list[int] | np.ndarray, start: int = 0) -> tuple[int, ...]:
    """The loop a deterministic walk settles into: states from a state's first repeat.

    The states of :func:`loop_span`'s loop, rotated to begin at its lowest
    state index so that the same loop always reads the same. Empty when no
    state repeats.
    """
    span = loop_span(sensed, start)
    if span is None:
        return ()
    loop = [start, *[int(s) for s in sensed]][span[0] : span[1]]
    first = loop.index(min(loop))
    return tuple(loop[first:] + loop[:first])


@dataclass(frozen=True)
class WalkSummary:
    """How a walk went: along its command from its start (+x for forward), drifts, tilt,
    falls, its cycle.

    ``distance_m`` is along the command's world heading for a translation and
    the progress (the arc at the turn radius included) for a command that
    turns; ``sideways_drift_m`` is across the heading (+y for forward);
    ``heading_drift_deg`` the heading change (the turn itself for a turning
    command), ``yaw_rate_deg_s`` its rate.
    """

    transitions: int
    distance_m: float
    speed_m_s: float
    heading_drift_deg: float
    sideways_drift_m: float
    yaw_rate_deg_s: float
    command: str
    mean_tilt_deg: float
    max_tilt_deg: float
    falls: int
    body_contacts_after_standing: int
    sensed_mismatches: int
    cycle: tuple[int, ...]
    positive_work_j: float
    """What the servos put in over the walk, joint by joint (braking not given back)."""
    actuator_work_j: float
    """Their net work."""
    friction_work_j: float
    """Lost to sliding at the feet."""
    cost_of_transport: float | None
    """Positive work / (m g distance): dimensionless, comparable across robots and
    speeds; None where the walk went nowhere (under 1 cm along its command)."""
    electrical_energy_j: float
    """What the servos drew from the supply (``HexapodGeometry.servo_electrical_power_w``)."""
    electrical_cost_of_transport: float | None
    """Electrical energy / (m g distance): what a battery pays, holding torques included."""

    def as_dict(self) -> dict[str, object]:
        """Plain values for JSON, the cycle as leg letters."""
        return asdict(self) | {"cycle": [state_string(s) for s in self.cycle]}

    @property
    def turning_radius_m(self) -> float:
        """Metres along the command a radian of heading change (infinite: no turn)."""
        turned = abs(np.radians(self.heading_drift_deg))
        return float(np.inf if turned == 0.0 else abs(self.distance_m) / turned)

    @property
    def straight(self) -> bool:
        """Whether the walk held its heading: no fall, at most ``STRAIGHT_TURN_DEG`` of
        drift a transition, and a turning radius of ``STRAIGHT_RADIUS_M`` or more."""
        drift_deg = abs(self.heading_drift_deg) / max(self.transitions, 1)
        return bool(
            self.falls == 0
            and drift_deg <= STRAIGHT_TURN_DEG
            and self.turning_radius_m >= STRAIGHT_RADIUS_M
        )


def summarize(walk: Walk) -> WalkSummary:
    """Distance along the command, speed, drifts, tilt, falls and body contact once the
    robot stood up."""
    standing = np.flatnonzero(~walk.body_contact)
    after = walk.body_contact[standing[0] :] if len(standing) else walk.body_contact
    along_m, across_m = walk.along_across_m()
    duration_s = walk.transitions * walk.transition_s
    yaw_rate = walk.yaw_rate_deg_s()
    distance_m = float(np.sum(walk.progress)) if walk.command.yaw else along_m
    return WalkSummary(
        transitions=walk.transitions,
        distance_m=distance_m,
        speed_m_s=walk.speed_m_s(),
        # A turning command's heading change runs past 180 degrees: unwrapped.
        heading_drift_deg=(
            yaw_rate * duration_s
            if walk.command.yaw
            else float(walk.yaw_deg[-1] - walk.start_yaw_deg)
        ),
        sideways_drift_m=across_m,
        yaw_rate_deg_s=yaw_rate,
        command=str(walk.command),
        mean_tilt_deg=float(walk.tilt_deg.mean()),
        max_tilt_deg=float(walk.tilt_deg.max()),
        falls=int(walk.fallen.sum()),
        body_contacts_after_standing=int(after.sum()),
        sensed_mismatches=int((walk.sensed != walk.commanded).sum()),
        cycle=gait_cycle(walk.sensed, walk.start),
        **walk_energy(walk, distance_m),
    )


def cost_of_transport(work_j: float, mass_kg: float, distance_m: float) -> float | None:
    """Energy per weight and distance: ``work / (m g d)``, None under ``MIN_TRANSPORT_M``."""
    if distance_m < MIN_TRANSPORT_M:
        return None
    return work_j / (mass_kg * GRAVITY_M_S2 * distance_m)


def walk_energy(walk: Walk, distance_m: float) -> dict[str, float | None]:
    """A walk's work totals and its cost of transport over ``distance_m``."""
    positive = float(walk.positive_work_j.sum())
    electrical = float(walk.electrical_energy_j.sum())
    return {
        "positive_work_j": positive,
        "actuator_work_j": float(walk.actuator_work_j.sum()),
        "friction_work_j": float(walk.friction_work_j.sum()),
        "cost_of_transport": cost_of_transport(positive, walk.mass_kg, distance_m),
        "electrical_energy_j": electrical,
        "electrical_cost_of_transport": cost_of_transport(electrical, walk.mass_kg, distance_m),
    }


@dataclass(frozen=True)
class GaitWalk:
    """A scripted gait's walk: its summary, and the figures of a gait cycle."""

    gait: str
    cycles: int
    summary: WalkSummary
    body_lengths_per_cycle: float
    stride_efficiency: float | None
    """Distance over the strokes the cycles command (1.0: every stroke carries the body)."""

    def as_dict(self) -> dict[str, object]:
        """Plain values, for JSON."""
        return {
            "gait": self.gait,
            "cycles": self.cycles,
            **self.summary.as_dict(),
            "body_lengths_per_cycle": self.body_lengths_per_cycle,
            "stride_efficiency": self.stride_efficiency,
        }


def walk_gait(env: HexapodGaitEnv, name: str, cycles: int = 20, reverse: bool = False) -> GaitWalk:
    """Walk a scripted gait (``hexagait.gaits.GAITS``) from rest in its start state."""
    if name not in GAITS:
        raise ValueError(f"unknown gait {name!r}; one of {', '.join(GAITS)}")
    check_count(
        "cycles",
        cycles,
        MAX_WALK_CYCLES,
        "at about 70 transitions a second, the wave's 30,000 take 7 minutes",
    )
    cycle = cycle_states(GAITS[name], reverse)
    walk = walk_policy(env, scripted_policy(cycle), cycles * len(cycle), start_state=cycle[-1])
    summary = summarize(walk)
    return GaitWalk(
        gait=name + (" reversed" if reverse else ""),
        cycles=cycles,
        summary=summary,
        body_lengths_per_cycle=summary.distance_m / cycles / env.scenario.geometry.body_length_m,
        # A reversed cycle's strokes are the forward cycle's, run backwards.
        stride_efficiency=stride_efficiency(walk, cycle_states(GAITS[name]), summary.distance_m),
    )


def stride_efficiency(walk: Walk, cycle: Sequence[int], distance_m: float) -> float | None:
    """The walk's ``distance_m`` along the command (its summary's) over the strokes a walk
    of ``cycle`` (state indices, ending where it starts) commands: 1.0 when every stroke
    carries the body its length; None for a cycle without a stroke."""
    geometry = walk.geometry
    stroke_m = stroke_scale(geometry, walk.command) * geometry.stroke_m
    strokes = walk.transitions / len(cycle) * strokes_per_cycle(cycle)
    return distance_m / (strokes * stroke_m) if strokes else None
