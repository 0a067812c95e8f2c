"""Adaptation after a leg fails: diagnose and identify on an onboard model, plan there, walk.

One damaged robot (a single simulator instance, as a real robot is one) runs
with physics its onboard model does not know: friction, body mass, servo
strength and latency, each drawn uniformly in the range the robot believes
possible (``ADAPT_BELIEF``: friction 0.4 to 1.5, mass and strength 0.7 to 1.3
of nominal, latency to 40 ms), or given (``adapt --physics``).

What the robot assumes, and nothing more:

- its onboard model is itself as built: geometry and servos; its physics are one
  of the belief's, which it identifies;
- at most one leg is broken, in one of the ways ``hypotheses`` lists:
  missing, stuck in a leg state (lifted, front or back) or weak (a fifth of
  its torque); or two legs are missing;
- it may run the onboard model as often as it likes: that is compute, not
  robot time.

Robot time (transitions) is spent on the damaged robot only:

1. **Diagnosis.** It walks the healthy run's greedy gait from s0 and, after
   each transition, replays the same commands on the onboard model under
   every hypothesis, on nominal physics. The hypotheses that reproduce the
   most sensed states, or one fewer, are its contenders.
2. **Identification.** The robot does not know its physics, but the
   transitions it walked tell them apart: every candidate of
   ``physics_candidates`` (nominal, and ``IDENTIFY_DRAWS`` drawn from the
   belief) replays the record on the onboard model with each contender's
   fault (:func:`identify`). The belief is the contender whose
   best-matching physics reproduce the record best
   (:func:`identified_belief`), and the ``IDENTIFY_KEPT`` physics that
   match it best are kept. No robot time is spent.
3. **Planning.** The search (``hexagait.analysis.optimum``) runs on the
   onboard model with the believed fault, one cycle a weight (most
   rewarded, fastest, fastest straight): on nominal physics for the robot
   and its mirror image, as the planner does (:func:`searched_cycles`), and
   on the best-matching physics for the robot. Each cycle, commanded in turn
   or on the sensed state, is walked from s0 on the onboard model holding
   its heading, as the robot will walk it, for ``STRAIGHT_OVER_TRANSITIONS``
   under each physics kept, and the plan is the one fastest along +x on
   average of those that walk straight: a cycle whose one-step prediction is
   fast but that turns, and loses its speed to the heading hold, loses to
   one that walks straight. A minute or two of compute here.
4. **Walking.** The robot commands the plan's states until the budget is
   spent, holding its heading: its mean heading over the last stride (the
   plan's cycle), since a broken robot's gait sways within the stride, outside
   a deadband of ``HOLD_DEADBAND_DEG``.
   At each cycle's first transition, once it walked the cycle it enters by
   and two more, it checks the plan: when the last two
   cycles walked less than half the speed it expects of the plan, it drops
   its belief, ranks the other hypotheses again on every transition so far
   (all commands replayed on the onboard model), identifies the physics anew
   and plans again (at most ``MAX_REVISIONS`` times). When they walked at
   least ``STOP_WITHIN`` of that speed, and its stride's heading is back
   within the deadband, it stops adapting: the gait is as good as it can
   expect to find. Before either, it identifies the physics again on the
   record so far, its plan's walk included (:func:`_replanned`): where they
   are others, with a plan under which the one walking falls short of
   ``STOP_WITHIN``, it walks that plan instead, its belief kept (at most
   ``MAX_REVISIONS`` times).

The robot does not Q-learn on the damaged body here. The run's knowledge
enters through the diagnosis walk (its gait) and the plan replaces it.
Beside this, :func:`from_scratch` learns on one robot with the same budget.
"""

from __future__ import annotations

import dataclasses
import functools
import itertools
import json
import math
import tempfile
from collections.abc import Callable, Sequence
from concurrent.futures import as_completed
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from hexagait import pipeline
from hexagait.analysis.optimum import (
    WEIGHTS,
    CycleWalks,
    Found,
    OptimalCycle,
    SearchQuery,
    healthy_tripod,
    refined_best,
    transition_graph,
)
from hexagait.analysis.planner import toward_cycle
from hexagait.atomic import atomic_write_text
from hexagait.env import HexapodGaitEnv
from hexagait.facts import (
    ADAPT_BELIEF,
    DIAGNOSIS_TRANSITIONS,
    ENTERING_CYCLES,
    HOLD_DEADBAND_DEG,
    HOLD_MAX_TURN,
    HOLD_TURN_PER_DEG,
    IDENTIFY_CONTENDERS,
    IDENTIFY_DRAWS,
    IDENTIFY_KEPT,
    IDENTIFY_MISMATCH_M,
    IDENTIFY_SEED,
    MAX_REVISIONS,
    REVISE_BELOW,
    SPEED_WINDOW,
    STOP_WITHIN,
    STRAIGHT_DRIFT_DEG,
    STRAIGHT_OVER_TRANSITIONS,
)
from hexagait.gaits import cycle_actions, scripted_policy
from hexagait.learning.agent import greedy_policy, mirror_states
from hexagait.learning.config import TrainConfig
from hexagait.learning.rundir import RunDir
from hexagait.learning.spaces import action_mask
from hexagait.pool import stoppable_pool
from hexagait.robot.command import FORWARD, WalkCommand
from hexagait.robot.legs import LEGS
from hexagait.scenario import Physics, Scenario
from hexagait.sim.config import SimConfig
from hexagait.sim.sensing import wrap_deg
from hexagait.sim.simulator import TransitionSimulator
from hexagait.states import state_string
from hexagait.steering.follow import Steering

HEADING_HOLD = Steering(
    turn_per_deg=HOLD_TURN_PER_DEG, max_turn=HOLD_MAX_TURN, yaw_deadband_deg=HOLD_DEADBAND_DEG
)
"""How a walking robot holds its heading: the path follower's rounding, with a deadband
and a stiffer gain (``HOLD_*``)."""


def unknown_physics(seed: int) -> Physics:
    """The damaged robot's physics, unknown to its onboard model: drawn from ``seed``
    within the ranges it believes possible (``ADAPT_BELIEF``)."""
    rng = np.random.Generator(np.random.Philox(key=seed, counter=[0, 0, 0, 7]))
    return Physics(**{name: float(rng.uniform(*span)) for name, span in ADAPT_BELIEF.items()})


def hypotheses() -> list[Scenario]:
    """What the robot considers: healthy, one leg missing, stuck (L, F, B) or weak, or two
    legs missing."""
    kinds = ("missing", "stuck:L", "stuck:F", "stuck:B", "weak")
    single = [Scenario.build([f"{leg}:{kind}"]) for leg in LEGS for kind in kinds]
    pairs = [
        Scenario.build([f"{a}:missing", f"{b}:missing"]) for a, b in itertools.combinations(LEGS, 2)
    ]
    return [Scenario(), *single, *pairs]


def belief_label(scenario: Scenario) -> str:
    """How a belief is named: its faults joined by spaces, or ``healthy``."""
    return " ".join(scenario.fault_strings) or "healthy"


@dataclass(frozen=True)
class Step:
    """One transition of the damaged robot."""

    transition: int
    phase: str
    """``diagnose`` or ``walk``."""
    belief: str
    agreement: float
    """Share of the sensed states so far the belief reproduces."""
    commanded: str
    sensed: str
    x: float
    y: float
    yaw_deg: float
    command: str = "forward"
    """The walking command it was walked under (holding the heading turns the footholds)."""


@dataclass(frozen=True)
class Adaptation:
    """How one damaged robot went from its fault to walking again."""

    fault: str
    physics: str
    seed: int
    budget: int
    believed: str
    indistinguishable: tuple[str, ...]
    """Other hypotheses that reproduce the sensed states as well as the belief."""
    rejected: tuple[str, ...]
    """Beliefs dropped because their plan walked too slowly (or they had none), in order."""
    plan: tuple[str, ...]
    plan_predicted_m_s: float
    plan_expected_m_s: float
    """The speed the robot expected of the plan: its heading-held walk from s0 on the
    onboard model, the mean over the physics identified."""
    identified: str
    """The physics that best reproduced the robot's record, which it planned for."""
    plan_agrees: bool
    plan_closed_loop: bool
    """The plan acts on the sensed state (onto its cycle and round it), not in turn."""
    plan_started: int
    """Transitions walked before the last plan began."""
    steps: tuple[Step, ...]
    transition_s: float
    healthy_tripod_m_s: float
    start_yaw_deg: float
    """The heading the robot stood in when the leg failed, which it holds while it walks."""
    from_s0: tuple[float, float]
    """The last plan walked as the planner measures a gait, beside the budget: from s0 on
    the damaged robot (its true physics), ``STRAIGHT_OVER_TRANSITIONS``, holding its
    heading: speed along +x (m/s) and heading drift (deg)."""

    @property
    def transitions(self) -> int:
        """Transitions the robot spent adapting (the budget, or fewer where it stopped once
        its plan walked as fast as it expected)."""
        return len(self.steps)

    @property
    def heading_drift_deg(self) -> float:
        """How far the robot turned from its heading over the transitions it walked: its
        mean heading over its last stride (the plan's cycle), since a broken robot's
        gait sways within the stride (L1 missing: up to 7 deg either way)."""
        return float(np.mean(_stride_yaw_deg(self.start_yaw_deg, self.steps, len(self.plan))))

    @property
    def heading_sway_deg(self) -> float:
        """The most the heading swayed from that mean within the last stride."""
        yaw = _stride_yaw_deg(self.start_yaw_deg, self.steps, len(self.plan))
        return float(np.max(np.abs(yaw - yaw.mean())))

    @property
    def settled_at(self) -> int:
        """The transition of the last plan's first check (the cycles it enters by and two
        more walked, at the next one's first transition): from there on the robot walks
        a gait it trusts, or one it dropped no more."""
        checked = (ENTERING_CYCLES + 2) * len(self.plan) + 1
        return min(len(self.steps), self.plan_started + checked)

    def speed_m_s(self, end: int | None = None, window: int = SPEED_WINDOW) -> float:
        """Speed along +x over the ``window`` transitions before ``end`` (default: the last)."""
        end = len(self.steps) if end is None else end
        begin = max(0, end - window)
        x0 = 0.0 if begin == 0 else self.steps[begin - 1].x
        return (self.steps[end - 1].x - x0) / ((end - begin) * self.transition_s)

    def speeds(self, window: int = SPEED_WINDOW) -> tuple[np.ndarray, np.ndarray]:
        """Transitions after the fault and the speed over the window before each."""
        ends = np.arange(1, len(self.steps) + 1)
        return ends, np.array([self.speed_m_s(int(e), window) for e in ends])

    def as_dict(self) -> dict[str, Any]:
        """Plain values for JSON."""
        return {
            **{k: v for k, v in dataclasses.asdict(self).items() if k != "steps"},
            "final_speed_m_s": self.speed_m_s(),
            "final_of_healthy_tripod": self.speed_m_s() / self.healthy_tripod_m_s,
            "heading_drift_deg": self.heading_drift_deg,
            "heading_sway_deg": self.heading_sway_deg,
            "settled_at": self.settled_at,
            "transitions": self.transitions,
            "steps": [dataclasses.asdict(step) for step in self.steps],
        }


def _replay(
    scenario: Scenario,
    commanded: list[int],
    config: SimConfig,
    commands: list[WalkCommand] | None = None,
) -> tuple[list[int], list[float]]:
    """Sensed states and forward progress of ``commanded`` from s0 on the onboard model,
    each transition under the walking command the robot walked it with (``commands``;
    straight ahead where not given)."""
    sensed, forward = _replay_under(scenario, [scenario.physics], commanded, config, commands)
    return sensed[0].tolist(), forward[0].tolist()


def _replay_under(
    scenario: Scenario,
    physics: list[Physics],
    commanded: list[int],
    config: SimConfig,
    commands: list[WalkCommand] | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`_replay` under each of ``physics`` at once (one robot each, in one
    simulator: one model built): sensed states and forward progress, shape (robots, T)."""
    commands = commands or [FORWARD] * len(commanded)
    robots = np.arange(len(physics))
    simulator = TransitionSimulator(len(physics), config, scenario)
    sensed, forward = [], []
    try:
        if any(p != scenario.physics for p in physics):
            simulator.set_physics(robots, physics)
            simulator.reset(robots, np.zeros(len(physics), dtype=np.int64))  # rest under them
        for action, command in zip(commanded, commands, strict=True):
            if command != simulator.command_of[0]:
                simulator.set_command(robots, [command] * len(physics))
            m = simulator.step(np.full(len(physics), action))
            sensed.append(m.sensed_state.copy())
            forward.append(m.forward.copy())
    finally:
        simulator.close()
    return np.array(sensed, dtype=np.int64).T, np.array(forward, dtype=float).T


def _replays(
    commanded: list[int],
    config: SimConfig,
    exclude: frozenset[str] = frozenset(),
    commands: list[WalkCommand] | None = None,
) -> dict[Scenario, tuple[list[int], list[float]]]:
    """Every hypothesis not in ``exclude`` replaying ``commanded`` on the onboard model."""
    return {
        h: _replay(h, commanded, config, commands)
        for h in hypotheses()
        if belief_label(h) not in exclude
    }


def diagnose(
    commanded: list[int],
    sensed: list[int],
    forward_m: list[float],
    config: SimConfig,
    exclude: frozenset[str] = frozenset(),
    commands: list[WalkCommand] | None = None,
) -> list[tuple[str, float, Scenario, tuple[str, ...]]]:
    """The belief after each transition: (label, agreement, scenario, the other hypotheses
    that reproduce as many sensed states); hypotheses in ``exclude`` are not considered.
    ``commands``: the walking command of each transition (straight ahead where not given)."""
    replays = _replays(commanded, config, exclude, commands)
    beliefs = []
    for t in range(1, len(commanded) + 1):

        def score(h: Scenario, t: int = t) -> tuple[float, float]:
            model_sensed, model_forward = replays[h]
            same = np.mean(np.array(model_sensed[:t]) == np.array(sensed[:t]))
            error = float(np.abs(np.array(model_forward[:t]) - np.array(forward_m[:t])).sum())
            return float(same), -error

        best = max(replays, key=score)
        tied = tuple(
            belief_label(h) for h in replays if h != best and score(h)[0] == score(best)[0]
        )
        beliefs.append((belief_label(best), score(best)[0], best, tied))
    return beliefs


def physics_candidates() -> tuple[Physics, ...]:
    """The physics the identification weighs: nominal, and ``IDENTIFY_DRAWS`` drawn from
    the belief (seeded apart from the study's robots)."""
    drawn = (unknown_physics(IDENTIFY_SEED + i) for i in range(IDENTIFY_DRAWS))
    return (Physics(), *drawn)


def identify(
    onboard: Scenario, record: _RobotRecord, config: SimConfig
) -> tuple[tuple[Physics, ...], float]:
    """The ``IDENTIFY_KEPT`` candidate physics (:func:`physics_candidates`) that best
    reproduce the robot's record with ``onboard``'s fault, best first (the first of
    equals), and the best one's error (m).

    Each is replayed on every transition so far, under the command it was walked
    with; its error is the summed difference in forward progress plus
    ``IDENTIFY_MISMATCH_M`` a sensed state missed. Compute only: the transitions
    already walked, none more.
    """
    candidates = list(physics_candidates())
    sensed, forward = _replay_under(onboard, candidates, record.commanded, config, record.commands)
    missed = np.sum(sensed != np.array(record.sensed), axis=1)
    errors = np.abs(forward - np.array(record.forward)).sum(axis=1) + IDENTIFY_MISMATCH_M * missed
    order = np.argsort(errors, kind="stable")
    return tuple(candidates[i] for i in order[:IDENTIFY_KEPT]), float(errors[order[0]])


def identified_belief(
    record: _RobotRecord, config: SimConfig, rejected: list[str]
) -> tuple[_Belief, tuple[Physics, ...]]:
    """The fault and physics believed together, the ``rejected`` beliefs left out.

    On nominal physics the sensed states alone can mislead: a heavy robot with
    weak servos and R1 missing keeps L3 off the ground too, as L3 and R1 missing
    does on the nominal model. So the hypotheses within one sensed state of the
    best on nominal physics (the ``IDENTIFY_CONTENDERS`` most agreeing) are each
    identified (:func:`identify`), and the belief is the one whose physics
    reproduce the record best (the identification's error; of equals, the first on
    nominal physics). The error, not the sensed states alone, tells L2 and R2
    missing from L2 stuck lifted: both miss no sensed state of the diagnosis
    under their physics, but only the pair progresses as the robot did.
    """
    replays = _replays(record.commanded, config, frozenset(rejected), record.commands)
    sensed = np.array(record.sensed)
    agreement = {h: float(np.mean(np.array(s) == sensed)) for h, (s, _) in replays.items()}
    error = {
        h: float(np.abs(np.array(f) - np.array(record.forward)).sum())
        for h, (_, f) in replays.items()
    }
    ranked = sorted(replays, key=lambda h: (-agreement[h], error[h]))  # diagnose's order
    near = [h for h in ranked if agreement[h] >= agreement[ranked[0]] - 1.0 / len(sensed) - 1e-9]
    identified = {h: identify(h, record, config) for h in near[:IDENTIFY_CONTENDERS]}
    chosen = min(identified, key=lambda h: (identified[h][1], ranked.index(h)))
    tied = tuple(
        belief_label(h) for h in replays if h != chosen and agreement[h] == agreement[chosen]
    )
    return (belief_label(chosen), agreement[chosen], chosen, tied), identified[chosen][0]


@dataclass(frozen=True)
class _Plan:
    """A plan on the onboard model, the physics it was planned for (identified, best
    first), and the speed the robot expects of it: its heading-held walk from s0, the
    mean over those physics."""

    found: Found
    physics: tuple[Physics, ...]
    expected_m_s: float
    way: tuple[tuple[int, int], ...] = ()
    """State -> action on the sensed state, onto the cycle and round it (the planner's
    ``toward_cycle``); empty: the cycle's states commanded in turn, whatever is sensed."""

    def policy(self) -> Callable[[int], int]:
        """The plan as a policy from s0 (a new one each call: the open loop counts)."""
        return _policy(self.found.cycle, self.way)


@functools.lru_cache(maxsize=16)
def _plan(
    onboard: Scenario, physics: tuple[Physics, ...], space: str, reward: str, config: SimConfig
) -> _Plan | None:
    """The gait for the believed fault under the identified ``physics`` (best first).

    Compute only, on the onboard model. The candidates are the search's cycles
    on nominal physics (:func:`searched_cycles`: the robot's and its mirror
    image's; cached, so every robot with the same belief searches once) and on
    the best-matching physics (the robot's own), each commanded in turn (open
    loop) and on the sensed state (closed loop). Each is walked from s0 holding
    its heading, as the robot will walk it, under each of ``physics``, and the
    plan is the one fastest along +x on average (a fall: nowhere; the first of
    equals) of those that walk straight under every one of them (at most
    ``STRAIGHT_DRIFT_DEG`` of mean heading over the last stride of the walk's 120
    transitions; where none does, of
    all). The search's own one-step prediction ranks cycles worse: a broken
    robot's fastest cycle turns, and what holding the heading costs it is the
    walk's. Neither loop wins everywhere: with L2 and R2 missing the closed
    loop walks 0.035 m/s where the open loop walks 0.031, with L3 missing
    0.003 where it walks 0.034. Nor does either search: with R1 missing under
    seed 0's physics, the cycle found on those physics walks 0.047 m/s, the
    nominal search's best 0.035.
    """
    cycles = dict(
        (f.cycle.states, (f, way)) for f, way in searched_cycles(onboard, space, reward, config)
    )
    for found, way in _searched(onboard.with_physics(physics[0]), space, reward, config):
        cycles.setdefault(found.cycle.states, (found, way))
    plans = [
        _Plan(found, physics, 0.0, loop)
        for found, toward in cycles.values()
        for loop in ((), toward)
    ]
    if not plans:
        return None
    judged = [_judged(plan, onboard, physics, reward, config) for plan in plans]
    # The fastest of the straight plans (every physics kept), else the fastest.
    best = max(range(len(plans)), key=lambda i: (*judged[i], -i))
    return dataclasses.replace(plans[best], expected_m_s=judged[best][1])


def _judged(
    plan: _Plan, onboard: Scenario, physics: tuple[Physics, ...], reward: str, config: SimConfig
) -> tuple[bool, float]:
    """``plan`` walked from s0 holding its heading under each of ``physics``: whether it
    walks straight under every one (within ``STRAIGHT_DRIFT_DEG``, no fall), and its mean
    speed along +x."""
    walks = [_held_walk(plan, onboard.with_physics(p), reward, config) for p in physics]
    straight = all(not w.fell and abs(w.drift_deg) <= STRAIGHT_DRIFT_DEG for w in walks)
    return straight, float(np.mean([w.speed_m_s for w in walks]))


def _replanned(
    record: _RobotRecord, onboard: Scenario, planned: _Plan, config: TrainConfig
) -> _Plan | None:
    """The plan for the physics that the walk so far identifies; None where those are
    the physics ``planned`` was made for.

    The diagnosis may tell the physics apart poorly: with L2 and R2 missing, or R3
    missing under seed 0's physics, the healthy gait stands still, and every
    candidate reproduces standing still. Walking the plan shows how the robot
    progresses. Where that identifies other physics, their plan replaces the one
    walking if the one walking, under them, walks less than ``STOP_WITHIN`` of it
    (or does not walk straight under them); else the one walking is kept, with the
    speed expected of it under them.
    """
    physics, _ = identify(onboard, record, config.sim)
    if physics == planned.physics:
        return None
    better = _plan(onboard, physics, config.space, config.reward, config.sim)
    if better is not None and _same_walk(better, planned):  # walked under them just now
        return dataclasses.replace(planned, physics=physics, expected_m_s=better.expected_m_s)
    straight, speed_m_s = _judged(planned, onboard, physics, config.reward, config.sim)
    if better is not None and (not straight or speed_m_s < STOP_WITHIN * better.expected_m_s):
        return better
    return dataclasses.replace(planned, physics=physics, expected_m_s=speed_m_s)


def _same_walk(one: _Plan, other: _Plan) -> bool:
    """Whether two plans command the same: the same cycle, the same loop."""
    return (one.found.cycle.states, one.way) == (other.found.cycle.states, other.way)


def searched_cycles(
    scenario: Scenario, space: str, reward: str, config: SimConfig
) -> list[tuple[Found, tuple[tuple[int, int], ...]]]:
    """The search's best cycle for each weight (most rewarded, fastest, fastest straight)
    on ``scenario``'s robot and, where it is not its own mirror image, on its mirror
    image, mirrored back (those the space allows), each with its closed-loop way onto it
    (``toward_cycle``, state -> action): a robot and its mirror image are searched
    apart, as the planner does, because their outcomes differ in the last bits and with
    them the search's path. One each of equal cycles, the robot's own first."""
    found = dict(
        (f.cycle.states, (f, way)) for f, way in _searched(scenario, space, reward, config)
    )
    if scenario.left_right_symmetric:
        return list(found.values())
    mask, image = action_mask(space, scenario.geometry), mirror_states()
    for best, way in _searched(scenario.mirrored(), space, reward, config):
        cycle = best.cycle
        states, actions = image[list(cycle.states)], image[list(cycle.actions)]
        if not all(mask[s, a] for s, a in zip(states, actions, strict=True)):
            continue  # the mirrored cycle leaves the space
        cycle = dataclasses.replace(
            cycle,
            states=tuple(map(int, states)),
            actions=tuple(map(int, actions)),
            turn_deg=tuple(-t for t in cycle.turn_deg),
        )
        mirrored_way = tuple((int(image[s]), int(image[a])) for s, a in way)
        found.setdefault(
            cycle.states,
            (dataclasses.replace(best, cycle=cycle), tuple(p for p in mirrored_way if mask[p])),
        )
    return list(found.values())


@functools.lru_cache(maxsize=16)
def _searched(
    scenario: Scenario, space: str, reward: str, config: SimConfig
) -> tuple[tuple[Found, tuple[tuple[int, int], ...]], ...]:
    """Each weight's refined best cycle on ``scenario``'s robot and its way onto it
    (cached: a robot and its mirror image each search once a process)."""
    query = SearchQuery(space=space, reward=reward, scenario=scenario, repeats=20)
    graph = transition_graph(query.space, query.reward, scenario, config)
    walks = CycleWalks(query, config)
    searched = []
    for weight in WEIGHTS:
        best = refined_best(graph, query, weight, config, walks=walks)
        if best is not None:
            way = tuple((int(s), int(a)) for s, a in toward_cycle(graph, best.cycle).items())
            searched.append((best, way))
    return tuple(searched)


_Belief = tuple[str, float, Scenario, tuple[str, ...]]
"""A belief as :func:`diagnose` and :func:`identified_belief` give it: label, agreement
(on nominal physics), scenario, the hypotheses that agree as well."""


@dataclass
class _RobotRecord:
    """What the damaged robot has done so far: its steps, and every command with what its
    feet sensed and its forward progress, which the diagnosis replays on the onboard model."""

    start_yaw_deg: float = 0.0
    """The heading it stood in when the leg failed: the one it holds."""
    steps: list[Step] = field(default_factory=list)
    commanded: list[int] = field(default_factory=list)
    commands: list[WalkCommand] = field(default_factory=list)
    sensed: list[int] = field(default_factory=list)
    forward: list[float] = field(default_factory=list)


def adapt(
    run_dir: str | Path,
    fault: str,
    budget: int = 300,
    seed: int = 0,
    diagnosis: int = DIAGNOSIS_TRANSITIONS,
    physics: Physics | None = None,
) -> Adaptation:
    """A healthy run's robot losing ``fault`` (``LEG:KIND``, or two joined by a comma):
    diagnose, plan, walk, under ``physics`` (default: drawn from ``seed``)."""
    if budget <= diagnosis:
        raise ValueError(f"the budget ({budget}) must exceed the diagnosis ({diagnosis})")
    agent, config = RunDir(run_dir).load_agent()
    physics = unknown_physics(seed) if physics is None else physics
    damaged = dataclasses.replace(
        Scenario.build(fault, geometry=config.scenario.geometry), physics=physics
    )
    robot = HexapodGaitEnv(config.reward, config.sim, damaged)
    try:
        state, record = _start(robot)
        gait = greedy_policy(agent, config.seed)
        state = _diagnosis_walk(robot, state, gait, diagnosis, record, config.sim)
        believed, tied, rejected, planned, started = _walk_plan(
            robot, state, range(diagnosis, budget), record, config
        )
    finally:
        robot.close()
    return Adaptation(
        fault=fault,
        physics=str(physics),
        seed=seed,
        budget=budget,
        believed=believed,
        indistinguishable=tied,
        rejected=tuple(rejected),
        plan=tuple(state_string(s) for s in planned.found.cycle.states),
        plan_predicted_m_s=planned.found.cycle.speed_m_s,
        plan_expected_m_s=planned.expected_m_s,
        identified=str(planned.physics[0]),
        plan_agrees=planned.found.agrees,
        plan_closed_loop=bool(planned.way),
        plan_started=started,
        steps=tuple(record.steps),
        transition_s=config.sim.transition_s,
        healthy_tripod_m_s=healthy_tripod(config=config.sim, repeats=5).speed_m_s,
        start_yaw_deg=record.start_yaw_deg,
        from_s0=_from_s0(planned, damaged, config),
    )


def _from_s0(planned: _Plan, damaged: Scenario, config: TrainConfig) -> tuple[float, float]:
    """The plan walked as the planner measures a gait, on the damaged robot (its true
    physics): its speed along +x and its drift (:func:`_held_walk`)."""
    walk = _held_walk(planned, damaged, config.reward, config.sim)
    return walk.speed_m_s, walk.drift_deg


class _HeldWalk(NamedTuple):
    """A cycle's walk from s0, its heading held: speed along +x, drift (its last stride's
    mean heading), whether it fell."""

    speed_m_s: float
    drift_deg: float
    fell: bool


def _held_walk(plan: _Plan, robot: Scenario, reward: str, config: SimConfig) -> _HeldWalk:
    """``plan`` walked from s0 on ``robot`` for ``STRAIGHT_OVER_TRANSITIONS`` (the
    planner's measure of a gait), holding the heading it started in, as adapt walks it."""
    env = HexapodGaitEnv(reward, config, robot)
    fell, policy, stride = False, plan.policy(), len(plan.found.cycle.states)
    try:
        state, record = _start(env)
        for t in range(STRAIGHT_OVER_TRANSITIONS):
            action = policy(state)
            state, info = _act(env, action, record, _heading_hold(record, stride))
            record.steps.append(_step(t, "walk", "", 0.0, action, state, info))
            if info["fallen"] or info["unstable"]:
                fell = True  # nowhere: a diverged walk's pose is not a distance
                break
    finally:
        env.close()
    walked_s = STRAIGHT_OVER_TRANSITIONS * config.transition_s
    speed_m_s = 0.0 if fell else record.steps[-1].x / walked_s
    return _HeldWalk(speed_m_s, -_heading_error_deg(record, stride), fell)


def _diagnosis_walk(
    robot: HexapodGaitEnv,
    state: int,
    gait: Callable[[int], int],
    transitions: int,
    record: _RobotRecord,
    config: SimConfig,
) -> int:
    """Step 1: the healthy ``gait`` walked for ``transitions`` and watched.

    Each step is labelled with the belief after it (on nominal physics);
    returns the state the robot is in.
    """
    for t in range(transitions):
        action = gait(state)
        state, info = _act(robot, action, record)
        record.steps.append(_step(t, "diagnose", "?", 0.0, action, state, info))
    beliefs = diagnose(record.commanded, record.sensed, record.forward, config)
    record.steps = [
        dataclasses.replace(step, belief=belief, agreement=agreement)
        for step, (belief, agreement, _, _) in zip(record.steps, beliefs, strict=True)
    ]
    return state


def _walk_plan(
    robot: HexapodGaitEnv,
    state: int,
    transitions: range,
    record: _RobotRecord,
    config: TrainConfig,
) -> tuple[str, tuple[str, ...], list[str], _Plan, int]:
    """Steps 2 to 4: the fault and physics believed on the transitions so far, a plan on
    the onboard model for them in the run's own space and reward, walked for
    ``transitions`` and checked every cycle.

    A plan walking too slowly (:func:`_check`) drops its belief: the other hypotheses are
    ranked again on every transition so far and the robot plans anew. A plan walking as
    fast as the robot expects ends the adaptation there. Either way, a better plan for
    the physics its walk identifies (:func:`_replanned`) is walked first. Returns the
    last belief, the hypotheses tied with it, the beliefs dropped, the last plan and the
    transitions walked before it began.
    """
    rejected: list[str] = []
    (believed, agreement, onboard, tied), planned = _planned(record, rejected, config)
    plan, started, revisions, replans = planned.policy(), transitions.start, 0, 0
    for t in transitions:
        action, stride = plan(state), len(planned.found.cycle.states)
        state, info = _act(robot, action, record, _heading_hold(record, stride))
        record.steps.append(_step(t, "walk", believed, agreement, action, state, info))
        verdict = _verdict(record, t + 1 - started, planned, revisions, config.sim)
        if verdict and replans < MAX_REVISIONS:
            revised = _replanned(record, onboard, planned, config)
            if revised is not None:  # its walk identified other physics
                replans += 1
                if not _same_walk(revised, planned):  # with a better plan: walk it
                    planned, plan, started = revised, revised.policy(), t + 1
                    continue
                planned = revised  # judged by what it expects under them
                verdict = _verdict(record, t + 1 - started, planned, revisions, config.sim)
        if verdict == "good":
            break
        if verdict == "slow":
            rejected.append(believed)
            revisions += 1
            (believed, agreement, onboard, tied), planned = _planned(record, rejected, config)
            plan, started = planned.policy(), t + 1
    return believed, tied, rejected, planned, started


def _planned(
    record: _RobotRecord, rejected: list[str], config: TrainConfig
) -> tuple[_Belief, _Plan]:
    """The belief on every transition so far (:func:`identified_belief`) and its plan;
    where its onboard model has no safe gait, the belief is dropped (added to
    ``rejected``) and the next one taken."""
    while True:
        belief, physics = identified_belief(record, config.sim, rejected)
        planned = _plan(belief[2], physics, config.space, config.reward, config.sim)
        if planned is not None:
            return belief, planned
        rejected.append(belief[0])
        if len(rejected) >= len(hypotheses()):
            raise ValueError("no hypothesis of the robot's fault has a safe gait to plan")


def _verdict(
    record: _RobotRecord, walked: int, planned: _Plan, revisions: int, config: SimConfig
) -> str:
    """The plan's check (:func:`_check`), ``good`` only once the robot's stride heading
    is back within the deadband (fast enough, but not on its heading yet: walk on)."""
    verdict = _check(record.steps, walked, planned, revisions, config)
    stride = len(planned.found.cycle.states)
    if verdict == "good" and abs(_heading_error_deg(record, stride)) > HOLD_DEADBAND_DEG:
        return ""
    return verdict


def _check(
    steps: list[Step], walked: int, planned: _Plan, revisions: int, config: SimConfig
) -> str:
    """The plan's check, ``walked`` transitions in: ``slow``, ``good`` or ``""`` (walk on).

    It is checked at each cycle's first transition once two cycles after the
    ``ENTERING_CYCLES`` were walked. It is
    ``slow`` when its last two cycles walked less than ``REVISE_BELOW`` of the speed the
    robot expects of it under the physics it identified, or it expected it to fall
    (while fewer than ``MAX_REVISIONS`` beliefs were dropped), and ``good`` when they
    walked at least ``STOP_WITHIN`` of that speed.
    """
    cycle = planned.found.cycle
    span = 2 * len(cycle.states)
    if walked < span + ENTERING_CYCLES * len(cycle.states) + 1 or walked % len(cycle.states) != 1:
        return ""
    speed = _speed(steps, span, config.transition_s)
    expected = planned.expected_m_s  # 0 where the plan falls under every physics kept
    if revisions < MAX_REVISIONS and (expected <= 0 or speed < REVISE_BELOW * expected):
        return "slow"
    return "good" if expected > 0 and speed >= STOP_WITHIN * expected else ""


def _start(robot: HexapodGaitEnv) -> tuple[int, _RobotRecord]:
    """The robot reset at rest in s0: its state, and a record of it holding that heading."""
    observation, info = robot.reset(options={"state": 0})
    return int(observation), _RobotRecord(start_yaw_deg=float(info["yaw_deg"]))


def _heading_hold(record: _RobotRecord, stride: int) -> WalkCommand:
    """The walking command that holds the heading the robot started with, as the path
    follower holds it (``Steering``: a turn of the footholds against the yaw error, the
    translation straight along that heading), on the heading over the last ``stride``
    transitions (the plan's cycle), not against the sway within it: a broken robot's plan
    turns it 9 to 38 deg in 300 transitions otherwise."""
    error_deg = _heading_error_deg(record, stride)
    return HEADING_HOLD.command(error_deg, error_deg)


def _heading_error_deg(record: _RobotRecord, stride: int) -> float:
    """The heading the robot holds less its mean heading over the last ``stride``
    transitions (deg; 0 before the first)."""
    if not record.steps:
        return 0.0
    return -float(np.mean(_stride_yaw_deg(record.start_yaw_deg, record.steps, stride)))


def _stride_yaw_deg(start_yaw_deg: float, steps: Sequence[Step], stride: int) -> np.ndarray:
    """The heading of each of the last ``stride`` steps less ``start_yaw_deg`` (deg,
    wrapped)."""
    return wrap_deg(np.array([s.yaw_deg for s in steps[-stride:]]) - start_yaw_deg)


def _act(
    robot: HexapodGaitEnv, action: int, record: _RobotRecord, command: WalkCommand = FORWARD
) -> tuple[int, dict[str, Any]]:
    """One transition of the damaged robot under the walking ``command``, its commands and
    outcome kept for the diagnosis."""
    if command != robot.command:
        robot.steer(command)
    observation, _, _, _, info = robot.step(action)
    record.commanded.append(action)
    record.commands.append(command)
    record.sensed.append(
        int(info["sensed_state"])
    )  # what the feet sensed, whatever the policy sees
    record.forward.append(float(info["forward"]))
    return int(observation), info


def _policy(cycle: OptimalCycle, way: tuple[tuple[int, int], ...] = ()) -> Callable[[int], int]:
    """The cycle's states commanded in turn, from its first; with ``way``, its action
    for the sensed state instead (the cycle's first state where it has none)."""
    if not way:
        return scripted_policy(cycle_actions(cycle.states), prefix=(cycle.states[0],))
    actions = dict(way)
    return lambda state: actions.get(state, cycle.states[0])


def _speed(steps: list[Step], span: int, transition_s: float) -> float:
    """Speed along +x over the last ``span`` steps."""
    return (steps[-1].x - steps[-1 - span].x) / (span * transition_s)


def _step(
    t: int, phase: str, belief: str, agreement: float, action: int, state: int, info: dict
) -> Step:
    return Step(
        transition=t + 1,
        phase=phase,
        belief=belief,
        agreement=agreement,
        commanded=state_string(action),
        sensed=state_string(state),
        x=float(info["x"]),
        y=float(info["y"]),
        yaw_deg=float(info["yaw_deg"]),
        command=str(info["command"]),
    )


def from_scratch(
    fault: str, budget: int = 300, seed: int = 0, every: int = 50, physics: Physics | None = None
) -> list[tuple[int, float]]:
    """The default preset learning from scratch on one damaged robot (the same unknown
    physics: ``physics``, or drawn from ``seed``) for ``budget`` transitions: its greedy
    gait's speed every ``every``."""
    config = TrainConfig.resolve(
        "default",
        faults=list(Scenario.build(fault).fault_strings),
        seed=seed,
        iterations=budget,
        robots=1,
        eval_every=every,
        checkpoint_every=every * math.ceil(budget / every),
        stop_on_convergence=False,
        planner="none",  # the learner's own curve: what learning alone reaches
    )
    damaged = config.scenario.with_physics(unknown_physics(seed) if physics is None else physics)
    config = config.with_scenario(damaged)
    with tempfile.TemporaryDirectory() as tmp:
        result = pipeline.run(config, Path(tmp) / "scratch")
        metrics = RunDir(result.path).read_metrics(("iteration", "greedy_speed_m_s"))
    return [
        (int(t), float(v))
        for t, v in zip(metrics["iteration"], metrics["greedy_speed_m_s"], strict=True)
    ]


def save_adaptation(
    adaptation: Adaptation, scratch: list[tuple[int, float]], path: str | Path
) -> Path:
    """The adaptation and the from-scratch curve as JSON (written atomically)."""
    data = adaptation.as_dict() | {
        "from_scratch": [{"transitions": t, "speed_m_s": v} for t, v in scratch]
    }
    return atomic_write_text(path, json.dumps(data, indent=1))


def adaptation_study(
    run_dir: str | Path,
    faults: list[str],
    seeds: list[int],
    budget: int = 300,
    out: str | Path | None = None,
    on_result: Callable[[Adaptation, list[tuple[int, float]]], None] | None = None,
    physics: Physics | None = None,
    workers: int = 1,
) -> list[dict[str, Any]]:
    """:func:`adapt` and :func:`from_scratch` for every fault and seed (under ``physics``
    where given, else each seed's draw), on ``workers`` local processes; with ``out``,
    each pair written to ``out/<fault>-seed<N>.json``. Returns one row a pair, in the
    order of ``faults`` then ``seeds`` (whatever the workers)."""
    if budget <= DIAGNOSIS_TRANSITIONS:  # before any worker starts
        raise ValueError(f"budget ({budget}) must exceed the diagnosis ({DIAGNOSIS_TRANSITIONS})")
    rows = []

    def record(adaptation: Adaptation, scratch: list[tuple[int, float]]) -> None:
        if on_result is not None:
            on_result(adaptation, scratch)
        rows.append(_study_row(adaptation, scratch))

    where = None if out is None else str(out)
    jobs = [
        (str(run_dir), fault, seed, budget, physics, where) for fault in faults for seed in seeds
    ]
    batches = _batches(jobs, workers)
    if min(workers, len(batches)) <= 1:
        for job in jobs:
            record(*_adapted(*job))
        return rows
    done: dict[int, tuple[Adaptation, list[tuple[int, float]]]] = {}
    with stoppable_pool(min(workers, len(batches))) as pool:
        futures = {pool.submit(_adapted_each, [jobs[i] for i in b]): b for b in batches}
        for future in as_completed(futures):
            done.update(zip(futures[future], future.result(), strict=True))
            while len(rows) in done:  # in order, as soon as the ones before are done
                record(*done.pop(len(rows)))
    return rows


def _batches(jobs: list[_Job], workers: int) -> list[list[int]]:
    """The study's jobs (their indices) in batches a worker runs one after another: a
    robot's seeds and its mirror image's together, where there are at least ``workers``
    such robots (each is then searched once a process), else one job a batch."""
    groups: dict[tuple[str, ...], list[int]] = {}
    for index, (_, fault, *_) in enumerate(jobs):
        robot = Scenario.build(fault)
        groups.setdefault(min(robot.fault_strings, robot.mirrored().fault_strings), []).append(
            index
        )
    return list(groups.values()) if len(groups) >= workers else [[i] for i in range(len(jobs))]


_Job = tuple[str, str, int, int, Physics | None, str | None]
"""A study's robot: run, fault, seed, budget, physics, the folder for its JSON."""


def _adapted(
    run_dir: str, fault: str, seed: int, budget: int, physics: Physics | None, out: str | None
) -> tuple[Adaptation, list[tuple[int, float]]]:
    """One robot of a study: its adaptation, and learning from scratch beside it; written
    to ``out`` as soon as it ends (in the worker: a stopped study keeps every robot done)."""
    adaptation = adapt(run_dir, fault, budget, seed, physics=physics)
    scratch = from_scratch(fault, budget, seed, physics=physics)
    if out is not None:
        name = f"{fault.replace(':', '-').replace(',', '+')}-seed{seed}.json"
        save_adaptation(adaptation, scratch, Path(out) / name)
    return adaptation, scratch


def _adapted_each(jobs: list[_Job]) -> list[tuple[Adaptation, list[tuple[int, float]]]]:
    """A worker's robots, one after another (their searches cached in this process)."""
    return [_adapted(*job) for job in jobs]


def _study_row(adaptation: Adaptation, scratch: list[tuple[int, float]]) -> dict[str, Any]:
    """A study's row for one robot: what adapt.json and its figure read."""
    _, speeds = adaptation.speeds()
    return {
        "fault": adaptation.fault,
        "seed": adaptation.seed,
        "physics": adaptation.physics,
        "identified": adaptation.identified,
        "believed": adaptation.believed,
        "indistinguishable": list(adaptation.indistinguishable),
        "plan": ">".join(adaptation.plan),
        "plan_closed_loop": adaptation.plan_closed_loop,
        "final_speed_m_s": adaptation.speed_m_s(),
        "heading_drift_deg": adaptation.heading_drift_deg,
        "heading_sway_deg": adaptation.heading_sway_deg,
        "settled_at": adaptation.settled_at,
        "plan_started": adaptation.plan_started,
        "transitions": adaptation.transitions,
        "budget": adaptation.budget,
        "plan_expected_m_s": adaptation.plan_expected_m_s,
        "from_s0_speed_m_s": adaptation.from_s0[0],
        "from_s0_heading_drift_deg": adaptation.from_s0[1],
        "healthy_tripod_m_s": adaptation.healthy_tripod_m_s,
        "speeds_m_s": speeds.tolist(),
        "scratch": [[t, v] for t, v in scratch],
    }
