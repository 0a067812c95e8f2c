"""Adaptation after a leg fails: diagnose on an onboard model, plan there, walk the plan.

One damaged robot (a single simulator instance, as a real robot is one) runs
with physics its onboard model does not know: friction, body mass, servo
strength and latency, each drawn uniformly in the range the robot believes
possible (``ADAPT_BELIEF``: friction 0.4 to 1.5, mass and strength 0.7 to 1.3
of nominal, latency to 40 ms), or given (``adapt --physics``).

What the robot assumes, and nothing more:

- its onboard model is itself as built: geometry, servos, nominal physics;
- at most one leg is broken, in one of the ways ``hypotheses`` lists:
  missing, stuck in a leg state (lifted, front or back) or weak (a fifth of
  its torque); or two legs are missing;
- it may run the onboard model as often as it likes: that is compute, not
  robot time.

Robot time (transitions) is spent on the damaged robot only:

1. **Diagnosis.** It walks the healthy run's greedy gait from s0 and, after
   each transition, replays the same commands on the onboard model under
   every hypothesis. The belief is the hypothesis that reproduces the most
   sensed states so far (ties: the smaller error in forward progress).
2. **Planning.** The search (``hexagait.analysis.optimum``) runs on the
   onboard model with the believed fault, one cycle a weight (most rewarded,
   fastest, fastest straight). The robot does not know its physics, so each
   cycle is walked on the onboard model from s0 for ``ROBUST_TRANSITIONS``
   under ``ROBUST_DRAWS`` physics drawn from the span it assumes, and the
   plan is the one that gets furthest along +x on average: a cycle that is
   fast on the nominal model but turns slowly away from +x, or fails under
   weaker servos, loses to one that holds. No robot time is spent; it takes
   one to two minutes of compute here.
3. **Walking.** The robot commands the plan's states until the budget is
   spent. Every cycle from the second on it checks the plan: when the last
   two cycles walked less than half the speed the plan predicted, it drops
   its belief, ranks the other hypotheses again on every transition so far
   (all commands replayed on the onboard model), and plans anew (at most
   ``MAX_REVISIONS`` times). When they walked at least ``STOP_WITHIN`` of
   the speed it expects of the plan under the physics it believes possible,
   it stops adapting: the gait is as good as it can expect to find.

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
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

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
from hexagait.analysis.robustness import GaitUnderTest, expected_speed_m_s
from hexagait.atomic import atomic_write_text
from hexagait.env import HexapodGaitEnv
from hexagait.facts import (
    ADAPT_BELIEF,
    DIAGNOSIS_TRANSITIONS,
    MAX_REVISIONS,
    REVISE_BELOW,
    ROBUST_DRAWS,
    ROBUST_SEED,
    ROBUST_TRANSITIONS,
    SPEED_WINDOW,
    STOP_WITHIN,
    STRAIGHT_OVER_TRANSITIONS,
)
from hexagait.gaits import cycle_actions, scripted_policy
from hexagait.learning.agent import greedy_policy
from hexagait.learning.config import TrainConfig
from hexagait.learning.rundir import RunDir
from hexagait.robot.command import FORWARD, WalkCommand
from hexagait.robot.legs import LEGS
from hexagait.scenario import Physics, Scenario
from hexagait.sim.config import SimConfig
from hexagait.sim.sensing import wrap_deg
from hexagait.sim.simulator import TransitionSimulator
from hexagait.states import state_string
from hexagait.steering.follow import Steering

HEADING_HOLD = Steering()
"""How a walking robot holds its heading: the path follower's gains and rounding."""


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
    rejected: tuple[str, ...]
    """Beliefs dropped because their plan walked too slowly (or they had none), in order."""
    """Other hypotheses that reproduce the sensed states as well as the belief."""
    plan: tuple[str, ...]
    plan_predicted_m_s: float
    plan_expected_m_s: float
    """The speed the robot expected of the plan, over the physics it believes possible."""
    plan_agrees: bool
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
        """How far the robot turned from its heading over the transitions it walked."""
        return float(wrap_deg(np.array(self.steps[-1].yaw_deg - self.start_yaw_deg)))

    @property
    def settled_at(self) -> int:
        """Transitions spent before the last plan passed its first check (two of its cycles
        walked): from there on the robot walks a gait it trusts."""
        walking = [s for s in self.steps if s.phase == "walk"]
        first = len(walking) - 1
        while first > 0 and walking[first - 1].belief == walking[-1].belief:
            first -= 1  # back to where the last belief's plan began
        return min(len(self.steps), walking[first].transition - 1 + 2 * len(self.plan))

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
    commands = commands or [FORWARD] * len(commanded)
    simulator = TransitionSimulator(1, config, scenario)
    sensed, forward = [], []
    try:
        for action, command in zip(commanded, commands, strict=True):
            if command != simulator.command_of[0]:
                simulator.set_command(np.array([0]), [command])
            m = simulator.step(np.array([action]))
            sensed.append(int(m.sensed_state[0]))
            forward.append(float(m.forward[0]))
    finally:
        simulator.close()
    return sensed, forward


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
    replays = {
        h: _replay(h, commanded, config, commands)
        for h in hypotheses()
        if belief_label(h) not in exclude
    }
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


@dataclass(frozen=True)
class _Plan:
    """A plan on the onboard model, and the speed the robot expects of it: the mean over
    the physics it believes possible (:func:`expected_m_s`)."""

    found: Found
    expected_m_s: float


@functools.lru_cache(maxsize=16)
def _plan(onboard: Scenario, space: str, reward: str, config: SimConfig) -> _Plan | None:
    """The onboard model's gait for physics it does not know (cached: the model is
    nominal, so every robot with the same belief gets the same plan): of the search's
    cycles, one a weight, the one :func:`most_robust` picks."""
    query = SearchQuery(space=space, reward=reward, scenario=onboard, repeats=20)
    graph = transition_graph(query.space, query.reward, onboard, config)
    walks = CycleWalks(query, config)
    found: dict[tuple[int, ...], Found] = {}
    for weight in WEIGHTS:
        best = refined_best(graph, query, weight, config, walks=walks)
        if best is not None:
            found.setdefault(best.cycle.states, best)
    if not found:
        return None
    chosen = most_robust([f.cycle for f in found.values()], onboard, config)
    # The arguments as most_robust gives them: lru_cache keys on their form.
    expected = expected_m_s(chosen, onboard, config, ROBUST_DRAWS, ROBUST_TRANSITIONS)
    return _Plan(found[chosen.states], expected)


def most_robust(
    cycles: list[OptimalCycle],
    onboard: Scenario,
    config: SimConfig,
    draws: int = ROBUST_DRAWS,
    transitions: int = ROBUST_TRANSITIONS,
) -> OptimalCycle:
    """The cycle whose walk from s0 gets furthest along +x on average over ``draws``
    physics drawn from the span the robot assumes (a fall: nowhere; the first of equals).

    Compute only, on the onboard model: a cycle fast on the nominal model that
    turns slowly away from +x, or stalls under weaker servos, loses to one
    that holds.
    """
    if len(cycles) == 1:
        return cycles[0]
    speeds = [expected_m_s(c, onboard, config, draws, transitions) for c in cycles]
    return cycles[int(np.argmax(speeds))]


@functools.lru_cache(maxsize=64)
def expected_m_s(
    cycle: OptimalCycle,
    onboard: Scenario,
    config: SimConfig,
    draws: int = ROBUST_DRAWS,
    transitions: int = ROBUST_TRANSITIONS,
) -> float:
    """The speed along +x the robot expects of ``cycle``: its walk from s0 for
    ``transitions`` on the onboard model, averaged over ``draws`` physics drawn from the
    range it believes possible (a fall: nowhere). Compute only, and cached."""
    variations = [unknown_physics(ROBUST_SEED + i) for i in range(draws)]

    def make() -> Callable[[int, np.ndarray], np.ndarray]:
        policy = _policy(cycle)
        return lambda step, sensed: np.full(len(sensed), policy(0), dtype=np.int64)

    plan = GaitUnderTest("plan", onboard, make, config)
    return expected_speed_m_s(plan, variations, transitions)


_Belief = tuple[str, float, Scenario, tuple[str, ...]]
"""A belief as :func:`diagnose` gives it: label, agreement, scenario, the hypotheses tied."""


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

    def belief(self, config: SimConfig, rejected: list[str]) -> _Belief:
        """The belief after every transition so far, the ``rejected`` beliefs left out."""
        return diagnose(
            self.commanded, self.sensed, self.forward, config, frozenset(rejected), self.commands
        )[-1]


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
        state, belief = _diagnosis_walk(robot, state, gait, diagnosis, record, config.sim)
        believed, tied, rejected, planned = _walk_plan(
            robot, state, belief, range(diagnosis, budget), record, config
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
        plan_agrees=planned.found.agrees,
        steps=tuple(record.steps),
        transition_s=config.sim.transition_s,
        healthy_tripod_m_s=healthy_tripod(config=config.sim, repeats=5).speed_m_s,
        start_yaw_deg=record.start_yaw_deg,
        from_s0=_from_s0(planned.found.cycle, damaged, config),
    )


def _from_s0(cycle: OptimalCycle, damaged: Scenario, config: TrainConfig) -> tuple[float, float]:
    """``cycle`` walked as the planner measures a gait: from s0 on the damaged robot for
    ``STRAIGHT_OVER_TRANSITIONS``, holding its heading; its speed along +x and its drift."""
    robot = HexapodGaitEnv(config.reward, config.sim, damaged)
    try:
        state, record = _start(robot)
        plan = _policy(cycle)
        for t in range(STRAIGHT_OVER_TRANSITIONS):
            action = plan(state)
            state, info = _act(robot, action, record, _heading_hold(record))
            record.steps.append(_step(t, "walk", "", 0.0, action, state, info))
    finally:
        robot.close()
    end = record.steps[-1]
    speed_m_s = end.x / (STRAIGHT_OVER_TRANSITIONS * config.sim.transition_s)
    return speed_m_s, float(wrap_deg(np.array(end.yaw_deg - record.start_yaw_deg)))


def _diagnosis_walk(
    robot: HexapodGaitEnv,
    state: int,
    gait: Callable[[int], int],
    transitions: int,
    record: _RobotRecord,
    config: SimConfig,
) -> tuple[int, _Belief]:
    """Step 1: the healthy ``gait`` walked for ``transitions`` and watched.

    Each step is labelled with the belief after it; returns the state the
    robot is in and the belief after the last step.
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
    return state, beliefs[-1]


def _walk_plan(
    robot: HexapodGaitEnv,
    state: int,
    belief: _Belief,
    transitions: range,
    record: _RobotRecord,
    config: TrainConfig,
) -> tuple[str, tuple[str, ...], list[str], _Plan]:
    """Steps 2 and 3: a plan on the onboard model, in the run's own space and reward, for
    ``belief``, walked for ``transitions`` and checked every cycle.

    A plan walking too slowly (:func:`_check`) drops its belief: the other hypotheses are
    ranked again on every transition so far and the robot plans anew. A plan walking as
    fast as the robot expects ends the adaptation there. Returns the last belief, the
    hypotheses tied with it, the beliefs dropped and the last plan.
    """
    rejected: list[str] = []
    (believed, agreement, _, tied), planned = _planned(belief, record, rejected, config)
    plan, started, revisions = _policy(planned.found.cycle), transitions.start, 0
    for t in transitions:
        action = plan(state)
        state, info = _act(robot, action, record, _heading_hold(record))
        record.steps.append(_step(t, "walk", believed, agreement, action, state, info))
        verdict = _check(record.steps, t + 1 - started, planned, revisions, config.sim)
        if verdict == "good":
            break
        if verdict == "slow":
            rejected.append(believed)
            revisions += 1
            belief = record.belief(config.sim, rejected)
            (believed, agreement, _, tied), planned = _planned(belief, record, rejected, config)
            plan, started = _policy(planned.found.cycle), t + 1
    return believed, tied, rejected, planned


def _planned(
    belief: _Belief, record: _RobotRecord, rejected: list[str], config: TrainConfig
) -> tuple[_Belief, _Plan]:
    """The plan for ``belief``; where its onboard model has no safe gait, the belief is
    dropped (added to ``rejected``) and the next one ranked on every transition so far."""
    while (planned := _plan(belief[2], config.space, config.reward, config.sim)) is None:
        rejected.append(belief[0])
        if len(rejected) >= len(hypotheses()):
            raise ValueError("no hypothesis of the robot's fault has a safe gait to plan")
        belief = record.belief(config.sim, rejected)
    return belief, planned


def _check(
    steps: list[Step], walked: int, planned: _Plan, revisions: int, config: SimConfig
) -> str:
    """The plan's check, ``walked`` transitions in: ``slow``, ``good`` or ``""`` (walk on).

    It is checked from its second cycle on, at each cycle's first transition. It is
    ``slow`` when its last two cycles walked less than ``REVISE_BELOW`` of the speed it
    predicted on the nominal model (while fewer than ``MAX_REVISIONS`` beliefs were
    dropped), and ``good`` when they walked at least ``STOP_WITHIN`` of the speed the
    robot expects of it under the physics it believes possible.
    """
    cycle = planned.found.cycle
    span = 2 * len(cycle.states)
    if walked < span + 1 or walked % len(cycle.states) != 1:
        return ""
    speed = _speed(steps, span, config.transition_s)
    if revisions < MAX_REVISIONS and speed < REVISE_BELOW * cycle.speed_m_s:
        return "slow"
    expected = planned.expected_m_s  # 0 where the plan falls under every physics drawn
    return "good" if expected > 0 and speed >= STOP_WITHIN * expected else ""


def _start(robot: HexapodGaitEnv) -> tuple[int, _RobotRecord]:
    """The robot reset at rest in s0: its state, and a record of it holding that heading."""
    observation, info = robot.reset(options={"state": 0})
    return int(observation), _RobotRecord(start_yaw_deg=float(info["yaw_deg"]))


def _heading_hold(record: _RobotRecord) -> WalkCommand:
    """The walking command that holds the heading the robot started with, as the path
    follower holds it (``Steering``: a turn of the footholds against the yaw error, the
    translation straight along that heading): a broken robot's plan turns it 9 to 38 deg
    in 300 transitions otherwise."""
    yaw_deg = record.steps[-1].yaw_deg if record.steps else record.start_yaw_deg
    error_deg = float(wrap_deg(np.array(record.start_yaw_deg - yaw_deg)))
    return HEADING_HOLD.command(error_deg, error_deg)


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


def _policy(cycle: OptimalCycle) -> Callable[[int], int]:
    """The cycle's states commanded in turn, from its first."""
    return scripted_policy(cycle_actions(cycle.states), prefix=(cycle.states[0],))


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
) -> list[dict[str, Any]]:
    """:func:`adapt` and :func:`from_scratch` for every fault and seed (under ``physics``
    where given, else each seed's draw); with ``out``, each pair written to
    ``out/<fault>-seed<N>.json``. Returns one row a pair."""
    rows = []
    for fault in faults:
        for seed in seeds:
            adaptation = adapt(run_dir, fault, budget, seed, physics=physics)
            scratch = from_scratch(fault, budget, seed, physics=physics)
            if out is not None:
                name = f"{fault.replace(':', '-').replace(',', '+')}-seed{seed}.json"
                save_adaptation(adaptation, scratch, Path(out) / name)
            if on_result is not None:
                on_result(adaptation, scratch)
            _, speeds = adaptation.speeds()
            rows.append(
                {
                    "fault": fault,
                    "seed": seed,
                    "physics": adaptation.physics,
                    "believed": adaptation.believed,
                    "indistinguishable": list(adaptation.indistinguishable),
                    "plan": ">".join(adaptation.plan),
                    "final_speed_m_s": adaptation.speed_m_s(),
                    "heading_drift_deg": adaptation.heading_drift_deg,
                    "settled_at": adaptation.settled_at,
                    "transitions": adaptation.transitions,
                    "budget": adaptation.budget,
                    "plan_expected_m_s": adaptation.plan_expected_m_s,
                    "from_s0_speed_m_s": adaptation.from_s0[0],
                    "from_s0_heading_drift_deg": adaptation.from_s0[1],
                    "healthy_tripod_m_s": adaptation.healthy_tripod_m_s,
                    "speeds_m_s": speeds.tolist(),
                    "scratch": [[t, v] for t, v in scratch],
                }
            )
    return rows
