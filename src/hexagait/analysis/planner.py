"""The search as the learner's planner: a run adopts the search's gait where it walks better.

Tabular Q-learning over the sensed states meets each transition from wherever
exploration left the robot, and the sensed state does not hold the whole pose:
with a rear leg missing, the learner's mean outcome of a pair of the best
cycle is -0.33, the cycle walked over and over meets -0.09 there
(docs/results.md). Averaging, count bonuses and exploring starts do not undo
that (measured there too). The search does: it measures every pair from rest
and then re-measures its cycle as the walk meets it
(``hexagait.analysis.optimum.refined_best``).

With ``TrainConfig.planner == "search"`` a finished run therefore also
searches its own space, reward and robot (and, for a robot that is not its
own mirror image, the mirror image, whose cycles it mirrors), and takes a
candidate gait from each of the search's weights (most rewarded, fastest,
fastest straight): its cycle, and from every state the graph leads to it,
the first transition of a least turning shortest way there (Dijkstra over
the reversed graph). Each candidate, and the learned greedy policy as it
is, walks ``EVALUATION_TRANSITIONS`` from s0 on the dynamic model; the
learner keeps

1. among the straight walks (``WalkSummary.straight``: no fall, at most 5 deg
   of heading drift in 120 transitions and a turning radius of 5 m or more: the
   cycle-level turn term a per-transition reward cannot give, since a
   spiral's turn of a few tenths of a degree a transition stays under the
   rule base's turn penalty), the fastest: what is asked of a
   broken robot's gait;
2. where none is straight, the one that met the most reward over the walk's
   second half (the learner's own objective, measured on the robot).

The searches that do not depend on one another (the robot, its mirror image,
both in the free gait's frame, the next trim) run side by side in worker
processes, one a core (``_search_ahead``): the same searches, into the
process's cache.

The chosen plan is imprinted into the Q table (``QAgent.imprint``), so every
consumer of a run (evaluate, render, export) walks it. What the search
simulated is added to the run's iteration count, and ``plan.json`` records
every candidate.

Where the fastest walk does not hold its heading (a leg stuck in stance drags
the body round by 30 to 40 deg in 120 transitions, and no cycle of the space
holds the heading), the planner trims the walking command against that
walk's drift (``WalkCommand.trim``: the footholds turn, the goal stays
straight ahead), a few trims around the one that should cancel it, smallest
first, and searches and walks each trimmed robot in turn until all its
candidates turn the other way. Then every candidate that still turns and
walks faster than every straight one is walked again with its own policy at
a few more trims, each the secant's root of its drift against trim (walks
only: a robot's drift against trim is steep and its own, and the ladder's
trims are coarse). The kept candidate's trim goes into the plan, and
``RunDir.load_agent`` walks the run with it.

A domain-randomised run (``CurriculumConfig.randomize_physics``) asks for a gait
for physics it does not know, so there the straight candidates are ranked
not by their walk on the nominal robot but by the mean speed along +x of
``PlannerConfig.physics_draws`` walks under physics drawn from the same ranges
(``hexagait.analysis.robustness.expected_speed_m_s``): planned on the
nominal model, a middle leg's missing robot kept a gait that keeps 0.8 of
its speed under 29 % of 200 such draws (docs/results.md).
"""

from __future__ import annotations

import dataclasses
import json
import multiprocessing
import os
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from hexagait.analysis.optimum import (
    WEIGHTS,
    CycleWalks,
    Found,
    OptimalCycle,
    SearchQuery,
    TransitionGraph,
    refined_best,
    transition_graph,
)
from hexagait.analysis.robustness import (
    GaitUnderTest,
    closed_loop,
    draw_variations,
    expected_speed_m_s,
)
from hexagait.env import HexapodGaitEnv
from hexagait.facts import STRAIGHT_OVER_TRANSITIONS
from hexagait.learning.agent import QAgent, greedy_policy, make_agent, mirror_states
from hexagait.learning.config import FREE_FRAME_SIM, TrainConfig
from hexagait.learning.planning import PLANNERS, PlannerConfig
from hexagait.learning.records import CandidateRecord, PlanRecord
from hexagait.learning.rundir import PLAN_KEY, RunDir
from hexagait.learning.trainer import Trainer
from hexagait.pool import SEARCH_WORKERS_VARIABLE, stoppable_pool
from hexagait.states import N_STATES, state_string
from hexagait.walk import Walk, WalkSummary, summarize, walk_policy

__all__ = ["PLANNERS", "choose", "free_frame_trainers", "plan", "plan_run", "toward_cycle", "trims"]

EVALUATION_TRANSITIONS = STRAIGHT_OVER_TRANSITIONS
"""Walked from s0 by every candidate: the evaluation's length."""
CANDIDATE_NAMES = {
    "forward": "search, most forward",
    "reward": "search, most reward",
    "straight": "search, fastest straight",
}
"""Each search weight's candidate, as ``plan.json`` names it."""
FREE_FRAME_NAME = "learned, free frame"
"""The candidate learned in the free gait's frame (``PlannerConfig.free_frame``)."""
SEARCHES_KEPT = 16
"""Searches a process keeps: a robot's and its mirror image's, untrimmed and at the trims
their seeds tried, and in the free gait's frame (a sweep worker's pair: about ten)."""


def toward_cycle(
    graph: TransitionGraph, cycle: OptimalCycle, way_turn_cost: float = PlannerConfig.way_turn_cost
) -> dict[int, int]:
    """A policy onto ``cycle``: its own actions on its states and, from every state the
    graph leads to it, the first action of a shortest way there, the least turning of
    the shortest (standing up from the belly can turn a broken robot 5 deg).

    The way uses edges without a fall or the belly on the floor, and those
    out of s0 (standing up from the belly always touches it). Dijkstra's
    algorithm from the cycle over the reversed graph, each transition costing
    1 and each degree it turns ``way_turn_cost`` (``PlannerConfig.way_turn_cost``).
    """
    policy = dict(zip(cycle.states, cycle.actions, strict=True))
    usable = np.flatnonzero(graph.safe | (graph.source == 0))
    source, target = graph.source[usable], graph.target[usable]
    cost = 1.0 + way_turn_cost * np.abs(graph.turn_deg[usable])
    # The cheapest edge of each (source, target) pair: sorted by pair, then cost.
    order = np.lexsort((cost, target, source))
    first = np.ones(len(order), dtype=bool)
    first[1:] = (np.diff(source[order]) != 0) | (np.diff(target[order]) != 0)
    cheapest = order[first]
    reversed_graph = csr_matrix(
        (cost[cheapest], (target[cheapest], source[cheapest])), shape=(N_STATES, N_STATES)
    )
    _, closer, _ = dijkstra(
        reversed_graph, indices=list(cycle.states), return_predecessors=True, min_only=True
    )
    action_of = {
        (s, t): a
        for s, t, a in zip(
            source[cheapest].tolist(),
            target[cheapest].tolist(),
            graph.action[usable][cheapest].tolist(),
            strict=True,
        )
    }
    for state in np.flatnonzero(closer >= 0).tolist():
        if state not in policy:
            policy[state] = action_of[(state, int(closer[state]))]
    return policy


@dataclass(frozen=True)
class Candidate:
    """A gait the planner weighs: where it comes from, its walk from s0, and what it
    imprints."""

    gait: str
    """Where the policy comes from: ``"learned"`` or a search weight's name, with
    ``", mirrored"`` for the mirror image's search."""
    walk: Walk
    policy: Mapping[int, int]
    """State -> action imprinted into the table (empty: the learned values as they are)."""
    steered_from: Candidate | None = None
    """The candidate whose policy this one walks at another trim (``_steered``)."""
    expected_speed_m_s: float | None = None
    """Mean speed along +x under drawn physics (a domain-randomised run's straight
    candidates, ``_expected``); None where not walked so."""
    sim: Mapping[str, str] | None = None
    """The simulator's settings it walks with where not the run's (the free gait's
    frame, ``FREE_FRAME_SIM``); None: the run's."""

    def walked_in(self, config: TrainConfig) -> TrainConfig:
        """``config`` with the simulator settings this candidate walks with."""
        return config if self.sim is None else config.with_sim(self.sim)

    @property
    def name(self) -> str:
        """The gait and the trim it walked with, as ``plan.json`` names it: a steered
        walk says whose policy it walks (``search, most reward, steered to +0.05``),
        so that no two candidates share a name."""
        if self.steered_from is not None:
            return f"{self.steered_from.name}, steered to {self.trim:+.2f}"
        return self.gait + (f", trim {self.trim:+.2f}" if self.trim else "")

    @cached_property
    def summary(self) -> WalkSummary:
        """The walk's summary (computed once)."""
        return summarize(self.walk)

    @property
    def trim(self) -> float:
        """The trim of the command it walked (``WalkCommand.trim``)."""
        return self.walk.command.trim

    @property
    def straight(self) -> bool:
        """A straight walk without a fall (``WalkSummary.straight``: a crawl turning a
        tight circle may turn only a few degrees, and is not)."""
        return self.summary.straight

    @property
    def ranking_speed_m_s(self) -> float:
        """What ranks straight walks: the speed expected under drawn physics where it
        was measured, else the nominal walk's."""
        if self.expected_speed_m_s is not None:
            return self.expected_speed_m_s
        return self.summary.speed_m_s

    @property
    def steady_reward(self) -> float:
        """Mean reward over the walk's second half."""
        return float(np.mean(self.walk.reward[len(self.walk.reward) // 2 :]))

    def record(self) -> CandidateRecord:
        """Plain values, for ``plan.json``."""
        summary = self.summary
        record = {
            "name": self.name,
            "straight": self.straight,
            "trim": self.trim,
            "steady_reward": self.steady_reward,
            "speed_m_s": summary.speed_m_s,
            "heading_drift_deg": summary.heading_drift_deg,
            # JSON has no infinity: a walk that never turned has no radius.
            "turning_radius_m": None if np.isinf(r := summary.turning_radius_m) else r,
            "falls": summary.falls,
            "cycle": [state_string(s) for s in summary.cycle],
            "states_imprinted": len(self.policy),
        }
        if self.expected_speed_m_s is not None:  # a nominal run's plan.json is as before
            record["expected_speed_m_s"] = self.expected_speed_m_s
        if self.sim is not None:
            record["sim"] = dict(self.sim)
        return record


def _imprinted(agent: QAgent, config: TrainConfig, policy: Mapping[int, int]) -> QAgent:
    """A copy of the agent with ``policy`` imprinted."""
    planned = QAgent(agent.mask, agent.alpha, agent.gamma, agent.epsilon, config.seed)
    planned.q = agent.q.copy()
    planned.imprint(policy)
    return planned


def _walk(agent: QAgent, config: TrainConfig, policy: Mapping[int, int]) -> Walk:
    """The agent's greedy walk from s0 with ``policy`` imprinted (on a copy)."""
    planned = _imprinted(agent, config, policy)
    env = HexapodGaitEnv(config.reward, config.sim, config.scenario)
    try:
        return walk_policy(env, greedy_policy(planned, config.seed), EVALUATION_TRANSITIONS)
    finally:
        env.close()


def _expected(
    agent: QAgent, config: TrainConfig, candidates: list[Candidate]
) -> tuple[list[Candidate], int]:
    """The candidates, each straight one with its speed expected under
    ``PlannerConfig.physics_draws`` physics drawn from the documented ranges, and the
    transitions that took.

    Each walks as on the nominal robot: its policy imprinted, closed loop, at its
    trim, ``EVALUATION_TRANSITIONS`` from s0.
    """
    settings = config.planner
    variations = draw_variations(settings.physics_draws, settings.physics_seed)
    measured = []
    for candidate in candidates:
        if candidate.straight:
            planned = _imprinted(agent, config, candidate.policy)
            gait = GaitUnderTest(
                candidate.name,
                config.with_command(candidate.walk.command).scenario,
                closed_loop(lambda planned=planned: greedy_policy(planned, config.seed)),
                candidate.walked_in(config).sim,
            )
            speed = expected_speed_m_s(gait, variations, EVALUATION_TRANSITIONS)
            candidate = dataclasses.replace(candidate, expected_speed_m_s=speed)
        measured.append(candidate)
    walked = sum(c.expected_speed_m_s is not None for c in measured)
    return measured, walked * (settings.physics_draws + 1) * EVALUATION_TRANSITIONS


def plan(
    agent: QAgent, config: TrainConfig, free: Sequence[tuple[QAgent, bool]] = ()
) -> tuple[Candidate, list[Candidate], int]:
    """The chosen candidate, every candidate, and the transitions the planning simulated
    (the search's included, also where this process had searched the robot already).

    A robot that is not its own mirror image also weighs its mirror image's
    search, mirrored. Where the fastest candidate without a fall does not walk
    straight and the command does not turn, the command is trimmed against that
    candidate's drift (``trims``) and every trimmed robot's candidates join,
    until all of a trim's candidates turn the other way (a larger trim turns
    them further); then the turning candidates faster than every straight one
    are steered (``_steered``). The gaits that walk in the free gait's frame join
    after them (so that the others are as without them), steered where they turn
    (``_in_free_frame``): those of ``free``, the robot (and, flagged True, its mirror
    image) learned in that frame, and the robot's search in that frame. A
    domain-randomised run's straight candidates then walk under drawn physics
    (``_expected``), which ranks them.
    """
    frames = [None, FREE_FRAME_SIM] if _searches_free_frame(config) else [None]
    _search_ahead([_searched_robot(config, m, f) for f in frames for m in _images(config)])
    candidates, simulated = [], 0
    for mirrored in _images(config):
        more, cost = _candidates(agent, config, mirrored)
        candidates += more
        simulated += cost
    command = config.scenario.command
    upright = [c for c in candidates if c.summary.falls == 0]
    fastest = max(upright, key=lambda c: c.summary.speed_m_s, default=None)
    if not (fastest is None or fastest.straight or command.yaw):
        candidates, cost = _trimmed(agent, config, candidates, fastest)
        simulated += cost
    framed, cost = _in_free_frame(agent, config, free)
    steered = [] if command.yaw else _steered(agent, config, [*candidates, *framed], framed)
    candidates += [*framed, *steered]
    simulated += cost + EVALUATION_TRANSITIONS * len(steered)
    if config.curriculum.randomize_physics:
        candidates, cost = _expected(agent, config, candidates)
        simulated += cost
    return choose(candidates), candidates, simulated


def _trimmed(
    agent: QAgent, config: TrainConfig, candidates: list[Candidate], fastest: Candidate
) -> tuple[list[Candidate], int]:
    """The candidates, and those of the robot trimmed against ``fastest``'s drift and
    steered (``plan``), and the transitions the new ones took."""
    command = config.scenario.command
    candidates = list(candidates)
    simulated = 0
    drift_deg = fastest.summary.heading_drift_deg
    trimmed = [  # a user's trim, and more
        config.with_command(command.trimmed(float(np.clip(command.trim + trim, -1.0, 1.0))))
        for trim in trims(drift_deg, fastest.summary.transitions, config.planner)
    ]
    for at, robot in enumerate(trimmed):
        _search_ahead(trimmed[at : at + search_workers()])  # the next trims on idle cores
        more, cost = _candidates(agent, robot)
        candidates += more
        simulated += cost
        if all(c.summary.heading_drift_deg * drift_deg < 0 for c in more):
            break
    steered = _steered(agent, config, candidates)
    candidates += steered
    simulated += EVALUATION_TRANSITIONS * len(steered)
    return candidates, simulated


def _in_free_frame(
    agent: QAgent, config: TrainConfig, free: Sequence[tuple[QAgent, bool]]
) -> tuple[list[Candidate], int]:
    """The candidates that walk in the free gait's frame, and the transitions they took:
    the gaits of ``free`` (``_free_frame``), then, where the run's planner weighs that
    frame (``PlannerConfig.free_frame``) and the run is not in it, the search of the
    robot in that frame (and of its mirror image, mirrored): there the state holds the
    pose, so a cycle's transitions are measured from the pose it walks in."""
    framed = [c for learner, image in free if (c := _free_frame(agent, config, learner, image))]
    simulated = sum(learner.iteration for learner, _ in free)
    simulated += EVALUATION_TRANSITIONS * len(framed)
    if _searches_free_frame(config):
        for mirrored in _images(config):
            searched, cost = _candidates(agent, config, mirrored, FREE_FRAME_SIM)
            framed += searched
            simulated += cost
    return framed, simulated


def _searches_free_frame(config: TrainConfig) -> bool:
    """Whether the run's planner also searches its robot in the free gait's frame
    (``PlannerConfig.free_frame``, for a run not already in it)."""
    return config.planner.free_frame and config.with_sim(FREE_FRAME_SIM) != config


def _images(config: TrainConfig) -> tuple[bool, ...]:
    """Whether each robot to search is the mirror image: the robot, and its image where it
    is not its own."""
    return (False,) if config.scenario.left_right_symmetric else (False, True)


def _free_frame(
    agent: QAgent, config: TrainConfig, free: QAgent, mirrored: bool = False
) -> Candidate | None:
    """The gait learned in the free gait's frame (``mirrored``: on the robot's mirror
    image, mirrored onto it) as a candidate for ``agent``'s run; None where the mirrored
    gait leaves the run's space.

    There the state is the target last commanded, so the greedy walk from s0 meets
    only the states of its own orbit: those choices, imprinted, are the whole gait,
    and it walks in that frame (``Candidate.sim``) as it walked for its learner.
    """
    greedy = greedy_policy(free, config.seed)
    orbit: dict[int, int] = {}
    state = 0
    while state not in orbit:
        action = greedy(state)
        orbit[state] = action
        state = action
    image = mirror_states() if mirrored else np.arange(N_STATES)  # s0 is its own image
    policy = {int(image[s]): int(image[a]) for s, a in orbit.items()}
    if not all(agent.mask[s, a] for s, a in policy.items()):
        return None
    walk = _walk(agent, config.with_sim(FREE_FRAME_SIM), policy)
    name = FREE_FRAME_NAME + (", mirrored" if mirrored else "")
    return Candidate(name, walk, policy, sim=FREE_FRAME_SIM)


def trims(drift_deg: float, transitions: int, settings: PlannerConfig | None = None) -> list[float]:
    """The trims to try against a walk's heading drift, smallest first: each of the
    ``trim_shares`` of the trim that cancels it at ``drift_deg_per_trim``, on multiples
    of ``trim_step`` (a few footholds tables), none twice and none 0."""
    settings = settings or PlannerConfig()
    per_evaluation = drift_deg * EVALUATION_TRANSITIONS / max(transitions, 1)
    cancelling = -per_evaluation / settings.drift_deg_per_trim
    found: list[float] = []
    for share in settings.trim_shares:
        trim = _on_step(share * cancelling, settings.trim_step)
        if trim and trim not in found:
            found.append(trim)
    return found


def _steered(
    agent: QAgent,
    config: TrainConfig,
    candidates: list[Candidate],
    turning: list[Candidate] | None = None,
) -> list[Candidate]:
    """Each upright candidate (of ``turning``, by default all) that turns and walks faster
    than every straight one, walked again with its own policy at up to
    ``PlannerConfig.secant_walks`` other trims, each the secant's root of its drift
    against trim so far (the first at the slope ``drift_deg_per_trim``), until it walks
    straight, falls or is no faster.

    Walks only, no search: the ladder's trims are few and coarse, and it stops
    where a whole trim's candidates turn the other way (with L3 stuck lifted at
    +0.10, while the fastest cycle, -68.7 deg untrimmed, walks straight at
    +0.19; docs/results.md).
    """
    command = config.scenario.command

    def fastest_straight() -> float:
        return max((c.summary.speed_m_s for c in candidates + steered if c.straight), default=0.0)

    steered: list[Candidate] = []
    seen: set[tuple[str, tuple[tuple[int, int], ...]]] = set()
    tried_first = candidates if turning is None else turning
    for candidate in sorted(tried_first, key=lambda c: -c.summary.speed_m_s):
        key = (candidate.gait, tuple(sorted(candidate.policy.items())))
        if key in seen:
            continue
        seen.add(key)
        tried = [candidate]
        while len(tried) <= config.planner.secant_walks:
            last = tried[-1]
            if last.straight or last.summary.falls:
                break
            if last.summary.speed_m_s <= fastest_straight():
                break
            points = [(c.trim, c.summary.heading_drift_deg) for c in tried[-2:]]
            trim = _secant(points, config.planner)
            if trim is None or any(trim == c.trim for c in tried):
                break
            trimmed = candidate.walked_in(config.with_command(command.trimmed(trim)))
            walk = _walk(agent, trimmed, candidate.policy)
            tried.append(
                Candidate(candidate.gait, walk, candidate.policy, candidate, sim=candidate.sim)
            )
            steered.append(tried[-1])
    return steered


def _secant(points: list[tuple[float, float]], settings: PlannerConfig) -> float | None:
    """The trim where the drift should vanish, from the last one or two (trim, drift
    per evaluation) points, on ``settings.trim_step``; None where two drifts are equal."""
    (trim, drift_deg), *rest = points[::-1]
    if rest:
        (other, other_drift_deg), *_ = rest
        if drift_deg == other_drift_deg:
            return None
        root = trim - drift_deg * (trim - other) / (drift_deg - other_drift_deg)
    else:
        root = trim - drift_deg / settings.drift_deg_per_trim
    return _on_step(root, settings.trim_step)


def _on_step(trim: float, step: float) -> float:
    """``trim`` on the nearest multiple of ``step`` in [-1, 1] (the float as written:
    rounded to 10 places; no -0.0)."""
    return float(np.clip(round(step * round(trim / step), 10), -1.0, 1.0)) + 0.0


def _candidates(
    agent: QAgent,
    config: TrainConfig,
    mirrored: bool = False,
    frame: Mapping[str, str] | None = None,
) -> tuple[list[Candidate], int]:
    """The learned gait and the search's, walked on ``config``'s robot, and the
    transitions that took; a trimmed command's names say its trim.

    ``mirrored``: the search's cycles of the robot's mirror image instead, mirrored
    onto it (no learned gait). A robot and its mirror image are searched apart
    because their outcomes differ in the last bits, and with them Karp's ties and
    the refinement's path: with L1 stuck lifted the most rewarded cycle walks
    0.372 of the tripod at -10.1 deg, with R1 stuck lifted 0.391 at +0.3.
    ``frame``: searched and walked with these simulator settings (the free gait's
    frame, ``FREE_FRAME_SIM``; no learned gait).
    """
    walked = config if frame is None else config.with_sim(frame)
    graph, searched, simulated = _search(_searched_robot(config, mirrored, frame))
    image = mirror_states() if mirrored else np.arange(N_STATES)
    suffix = (", free frame" if frame else "") + (", mirrored" if mirrored else "")
    candidates = [] if mirrored or frame else [Candidate("learned", _walk(agent, config, {}), {})]
    for weight, found in searched.items():
        if found is None:
            continue
        cycle = zip(image[list(found.cycle.states)], image[list(found.cycle.actions)], strict=True)
        if not all(agent.mask[s, a] for s, a in cycle):
            continue  # the mirrored cycle leaves the learner's space
        way = toward_cycle(graph, found.cycle, config.planner.way_turn_cost).items()
        policy = {int(image[s]): int(image[a]) for s, a in way if agent.mask[image[s], image[a]]}
        name = CANDIDATE_NAMES[weight] + suffix
        candidates.append(Candidate(name, _walk(agent, walked, policy), policy, sim=frame))
    return candidates, simulated + EVALUATION_TRANSITIONS * len(candidates)


Searched = tuple[TransitionGraph, dict[str, Found | None], int]
"""A robot's search: its transition graph, each weight's refined best, and the
transitions it simulated (the graph's and its walks')."""
_searched: dict[str, Searched] = {}
"""The last ``SEARCHES_KEPT`` searches this process ran, keyed by their run's
configuration less the seed."""


def _searched_robot(
    config: TrainConfig, mirrored: bool = False, frame: Mapping[str, str] | None = None
) -> TrainConfig:
    """The configuration a candidate's search runs (``_candidates``): the robot or its
    mirror image, in the run's frame or ``frame``."""
    walked = config if frame is None else config.with_sim(frame)
    return walked.with_scenario(config.scenario.mirrored() if mirrored else config.scenario)


def _search(config: TrainConfig) -> Searched:
    """The run's robot searched (``Searched``).

    The search does not depend on the seed, and a sweep runs a robot's seeds
    one after another, so each worker process searches a robot (and each of
    its trims) once.
    """
    key = _search_key(config)
    if key not in _searched:
        _keep(key, _searched_anew(config))
    return _searched[key]


def _search_key(config: TrainConfig) -> str:
    return dataclasses.replace(config, seed=0).to_toml()


def _keep(key: str, search: Searched) -> None:
    while len(_searched) >= SEARCHES_KEPT:
        del _searched[next(iter(_searched))]  # the oldest
    _searched[key] = search


def _searched_anew(config: TrainConfig) -> Searched:
    """``_search`` without the process's cache (a worker's task)."""
    graph = transition_graph(config.space, config.reward, config.scenario, config.sim)
    query = SearchQuery(config.space, config.reward, config.scenario, search=config.planner.search)
    walks = CycleWalks(query, config.sim)
    found = {w: refined_best(graph, query, w, config.sim, walks=walks) for w in WEIGHTS}
    return graph, found, graph.edges + walks.transitions


def _search_ahead(
    configs: Sequence[TrainConfig], search: Callable[[TrainConfig], Searched] = _searched_anew
) -> None:
    """Search (``search``) the robots of ``configs`` this process has not, side by side in
    worker processes (``search_workers``), into its cache: the searches ``_search`` runs.

    A search is mostly Karp's rounds and single-robot walks, each on one core;
    a robot, its mirror image and both in the free gait's frame are four
    searches that do not depend on one another.
    """
    todo = {_search_key(c): c for c in configs}
    todo = {key: c for key, c in todo.items() if key not in _searched}
    workers = min(len(todo), search_workers())
    if workers < 2:
        return
    with stoppable_pool(workers) as pool:
        for key, searched in zip(todo, pool.map(search, todo.values()), strict=True):
            _keep(key, searched)


@contextmanager
def searching_alone() -> Iterator[None]:
    """Within the block, a run's searches run in this process, one after another: a task
    given one core (a sweep's, on a Ray cluster or a local worker)."""
    previous = os.environ.get(SEARCH_WORKERS_VARIABLE)
    os.environ[SEARCH_WORKERS_VARIABLE] = "1"
    try:
        yield
    finally:
        if previous is None:
            del os.environ[SEARCH_WORKERS_VARIABLE]
        else:
            os.environ[SEARCH_WORKERS_VARIABLE] = previous


def search_workers() -> int:
    """Worker processes for a run's searches: ``HEXAGAIT_SEARCH_WORKERS``, which the
    command line sets to one a core; 1 (this process) where it is not set, and in a worker
    process (a sweep's, whose siblings have the other cores).

    Not one a core by default: a spawned worker imports the main module again, and a
    script without ``if __name__ == "__main__":`` would run itself in each.
    """
    if multiprocessing.parent_process() is not None:
        return 1
    given = os.environ.get(SEARCH_WORKERS_VARIABLE, "1")
    if not given.isdigit() or int(given) < 1:
        raise ValueError(f"{SEARCH_WORKERS_VARIABLE} must be a count of workers, got {given!r}")
    return int(given)


def choose(candidates: list[Candidate]) -> Candidate:
    """The fastest straight walk (``Candidate.ranking_speed_m_s``: under drawn physics
    where measured); where none is straight, the one that met the most reward (the
    first of equals: the learned gait)."""
    straight = [c for c in candidates if c.straight]
    if straight:
        return max(straight, key=lambda c: c.ranking_speed_m_s)
    return max(candidates, key=lambda c: c.steady_reward)


def plan_run(run_dir: str | Path) -> PlanRecord | None:
    """Plan a finished run whose configuration asks for it: imprint the chosen gait into
    its checkpoint, with the record (``PLAN_KEY``) in the same atomic write, and write
    ``plan.json``. None where the run has no planner; a run planned already keeps its
    plan."""
    run = RunDir(run_dir)
    config = run.load_config()
    if config.planner_used == "none":
        return None
    with run.lock():
        arrays = run.load_checkpoint()
        if PLAN_KEY in arrays:
            record = json.loads(str(arrays[PLAN_KEY]))
        else:
            agent = make_agent(config)
            agent.load_state(arrays, str(run.agent_path))
            chosen, candidates, simulated = plan(agent, config, _free_learners(run, config))
            record = {
                "planner": config.planner_used,
                "chosen": chosen.name,
                "trim": chosen.trim,
                "learned_iterations": agent.iteration,
                "planning_transitions": simulated,
                "candidates": [c.record() for c in candidates],
            }
            if chosen.sim is not None:
                record["sim"] = dict(chosen.sim)
            agent.imprint(chosen.policy)
            arrays["q"] = agent.q
            arrays["iteration"] = np.array(agent.iteration + simulated)
            arrays[PLAN_KEY] = np.array(json.dumps(record))
            run.save_checkpoint(arrays)
        run.save_plan(record)
    return record


def _free_frames(run: RunDir, config: TrainConfig) -> list[tuple[RunDir, TrainConfig, bool]]:
    """Where the run's planner weighs gaits learned in the free gait's frame
    (``PlannerConfig.free_frame``): each learner's folder, configuration, and whether it
    learns the mirror image. A robot that is not its own mirror image has both: a
    learner's gait depends on its seed's path (with L1 missing four seeds of five find
    a 0.653 cycle, the fifth 0.568; R1 missing's seeds find 0.575 to 0.678, and each
    mirrored walks as fast on the other robot; docs/results.md)."""
    if config.planner_used == "none" or not config.planner.free_frame:
        return []
    framed = config.in_free_frame()
    frames = []
    for mirrored in _images(config):
        scenario = config.scenario.mirrored() if mirrored else config.scenario
        frames.append((run.free_frame(mirrored), framed.with_scenario(scenario), mirrored))
    return frames


_free_learned: dict[str, RunDir] = {}
"""The free-frame learners this process trained to their end, by configuration. A
robot's mirror image's learner is the image's own run's (L1 missing's, seed 2, is R1
missing's, seed 2), and a sweep gives a robot's seeds and its image's to one worker."""


def free_frame_trainers(run_dir: str | Path) -> Iterator[Trainer]:
    """The trainers of a run's free-frame learners (``_free_frames``), one at a time,
    where it has not planned yet: each new, or resumed where a stopped run left it. A
    learner this process trained before on the same configuration is copied instead
    (``_free_learned``: the same bytes, since learning is deterministic)."""
    run = RunDir(run_dir)
    if run.planned():
        return
    for folder, framed, _ in _free_frames(run, run.load_config()):
        key = framed.to_toml()
        if folder.agent_path.is_file() and folder.load_config() == framed:
            yield Trainer.resume(folder.path)
        elif _copied(_free_learned.get(key), framed, folder):
            continue
        else:
            yield Trainer.create(framed, folder.path, replace=True)
        _free_learned[key] = folder


def _copied(source: RunDir | None, framed: TrainConfig, folder: RunDir) -> bool:
    """Whether ``folder`` now holds a copy of ``source``, a learner of ``framed`` this
    process trained (False where there is none, or it has gone or changed since)."""
    if source is None or source.path == folder.path or not source.agent_path.is_file():
        return False
    if source.load_config() != framed:
        return False
    folder.copy_run(source)
    return True


def _free_learners(run: RunDir, config: TrainConfig) -> list[tuple[QAgent, bool]]:
    """The run's free-frame learners (``free_frame_trainers``), each with whether it
    learned the mirror image."""
    learners = []
    for folder, _, mirrored in _free_frames(run, config):
        if not folder.agent_path.is_file():
            raise ValueError(
                f"{folder} holds no run: the planner weighs the gait learned in the free "
                f"gait's frame there (hexagait train --resume {run})"
            )
        learners.append((folder.load_agent()[0], mirrored))
    return learners
