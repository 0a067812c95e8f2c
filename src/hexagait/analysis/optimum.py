"""The best gait a state-action space allows the robot, found by search instead of learning.

Every transition the space allows is simulated once, from rest in its start
state, on the robot as it is (broken legs included). That gives a graph:
states are nodes, each transition an edge to the state it was sensed to reach,
weighted by its forward progress or its reward. The cycle of greatest mean
weight is the fastest (or most rewarded) gait of the space, a ceiling for what
Q-learning can find there; the ``straight`` weight is the fastest cycle that
turns at most 5 deg in 120 transitions (a broken robot's straight walk). The
learner sees each transition from wherever the walk left the robot rather
than from rest, so the cycle is then walked on the dynamic model to measure
what it really does.

Where the walk's speed and the prediction differ by more than 10% (``agreement``; a cycle
that tilts or slides starts its transitions from poses unlike rest), the
cycle's transitions are measured again from the poses the walk visits (its
steady repeats, each position's outcomes averaged), those edges of the graph
take the measured outcomes, and the search runs again; a few rounds at most
(``SearchSettings.refine_rounds``). Each reported cycle says whether its walk and its
prediction agree.
"""

from __future__ import annotations

import dataclasses
import json
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import connected_components

from hexagait.analysis.gait import analyse_cycle
from hexagait.atomic import atomic_write_text
from hexagait.env import HexapodGaitEnv
from hexagait.facts import STRAIGHT_TURN_DEG
from hexagait.gaits import GAITS, cycle_states, scripted_policy
from hexagait.learning.planning import SearchSettings
from hexagait.learning.spaces import SPACES, action_mask
from hexagait.reward.base import RewardFunction
from hexagait.reward.base import total as total_reward
from hexagait.reward.choice import check_reward, resolve_reward
from hexagait.robot.legs import LEGS, LegState
from hexagait.scenario import Scenario
from hexagait.sim.config import SimConfig
from hexagait.sim.simulator import TransitionSimulator
from hexagait.states import N_STATES, state_legs_table, state_string
from hexagait.walk import Walk, WalkSummary, summarize, walk_policy

WEIGHTS = ("forward", "reward", "straight")
"""What a cycle maximises per transition: forward progress (m), the reward, or forward
progress among cycles that turn at most ``STRAIGHT_TURN_DEG`` a transition."""


@dataclass(frozen=True)
class TransitionGraph:
    """Outcomes of every allowed transition from rest; each field has shape (E,)."""

    source: np.ndarray
    action: np.ndarray
    target: np.ndarray
    forward_m: np.ndarray
    turn_deg: np.ndarray
    tilt_deg: np.ndarray
    reward: np.ndarray
    safe: np.ndarray
    """No fall, no divergence and the belly never on the floor."""
    nodes: np.ndarray
    """The start states, shape (M,)."""

    @property
    def edges(self) -> int:
        """Transitions simulated."""
        return len(self.source)


def start_states(scenario: Scenario | None = None, config: SimConfig | None = None) -> np.ndarray:
    """States the robot can know itself in: sensed (the paper's), a missing leg is always
    LIFTED; as the target last commanded (``SimConfig.state``), any state is one."""
    if (config or SimConfig()).state == "commanded":
        return np.arange(N_STATES)
    missing = [LEGS.index(leg) for leg in (scenario or Scenario()).legs_with("missing")]
    legs = state_legs_table()
    keep = np.all(legs[:, missing] == LegState.LIFTED, axis=1)
    return np.flatnonzero(keep)


def transition_graph(
    space: str = "reduced",
    reward: str = "fuzzy",
    scenario: Scenario | None = None,
    config: SimConfig | None = None,
    fault_aware: bool = False,
    batch_size: int = 1024,
    progress: Callable[[int, int], None] | None = None,
) -> TransitionGraph:
    """Simulate each (state, action) pair the space allows from rest in the state.

    The space is the learner's, which does not know which legs are missing: its
    rules count a missing leg commanded to the ground as support. With
    ``fault_aware`` only actions that keep missing legs LIFTED are simulated,
    so that the rules judge support by the legs there are. A stuck leg holds
    the pose of each transition's start state, so a cycle whose stuck leg
    keeps one leg state is that leg stuck there (walking it checks that). Where
    the robot's state is the target last commanded (``SimConfig.state``), every
    state is a node, a missing leg's commanded pose included (it still swings).

    ``progress(done, total)`` is called after each batch of ``batch_size``
    transitions. The healthy robot's reduced space is about 23,000 pairs, its
    full space 531,441 (minutes on two cores).
    """
    if batch_size < 1:
        raise ValueError(f"batch_size must be at least 1, got {batch_size}")
    scenario = scenario or Scenario()
    nodes = start_states(scenario, config)
    allowed = action_mask(space, scenario.geometry, scenario.command)[nodes]
    if fault_aware:
        allowed = allowed & np.isin(np.arange(N_STATES), nodes)[None, :]
    sources, actions = np.nonzero(allowed)
    sources = nodes[sources]
    rewarder = resolve_reward(reward, scenario.geometry)
    # Every batch starts from rest: the search resets each robot itself, so a
    # diverged one (flagged unstable, so never safe) needs no environment.
    simulator = TransitionSimulator(min(batch_size, len(sources)), config, scenario)
    try:
        parts = _pair_outcomes(simulator, sources, actions, rewarder, progress)
    finally:
        simulator.close()
    return TransitionGraph(
        source=sources,
        action=actions,
        nodes=nodes,
        **{k: np.concatenate(v) if v else np.zeros(0) for k, v in parts.items()},
    )


def _pair_outcomes(
    simulator: TransitionSimulator,
    sources: np.ndarray,
    actions: np.ndarray,
    rewarder: RewardFunction,
    progress: Callable[[int, int], None] | None,
) -> dict[str, list[np.ndarray]]:
    """Each (source, action) pair's outcome from rest, a batch of the simulator's robots at
    a time: the graph's columns (``_OUTCOMES``), a part a batch."""
    n = simulator.n_robots
    n_pairs = len(sources)
    parts: dict[str, list[np.ndarray]] = {k: [] for k in _OUTCOMES}
    for begin in range(0, n_pairs, n):
        chunk = slice(begin, min(begin + n, n_pairs))
        size = chunk.stop - chunk.start
        # The last batch is padded by repeating its first pair; padding is dropped.
        pad = np.full(n - size, chunk.start)
        outcomes = _batch_outcomes(
            simulator,
            np.concatenate([sources[chunk], sources[pad]]),
            np.concatenate([actions[chunk], actions[pad]]),
            rewarder,
        )
        for key, column in outcomes.items():
            parts[key].append(column[:size])
        if progress is not None:
            progress(chunk.stop, n_pairs)
    return parts


def _batch_outcomes(
    simulator: TransitionSimulator,
    sources: np.ndarray,
    actions: np.ndarray,
    rewarder: RewardFunction,
) -> dict[str, np.ndarray]:
    """One batch of pairs' outcomes from rest, a robot a pair. Its measurements are let go
    on return, so that their work and slip, which the graph does not keep, are never
    computed."""
    simulator.reset(np.arange(simulator.n_robots), sources)
    m = simulator.step(actions)
    return {
        "target": simulator.observed.copy(),
        "forward_m": m.forward,
        "turn_deg": m.turn_deg,
        "tilt_deg": m.tilt_deg,
        "reward": np.asarray(total_reward(rewarder(m))),
        "safe": ~(m.fallen | m.unstable | m.body_contact),
    }


def max_mean_cycle(weights: np.ndarray) -> tuple[list[int], float]:
    """The cycle of greatest mean edge weight in a dense graph, by Karp's algorithm.

    ``weights[i, j]`` is the edge i -> j, ``-inf`` where there is none. Returns
    the cycle's nodes in order and its mean weight; ``([], -inf)`` if the graph
    has no cycle. Written here because neither networkx nor scipy offers a
    maximum (or minimum) mean cycle.
    """
    n = len(weights)
    best = _heaviest_walks(weights)
    reachable = np.isfinite(best[n])
    if not reachable.any():
        return [], -np.inf
    with np.errstate(invalid="ignore"):
        means = (best[n][None, :] - best[:n]) / (n - np.arange(n))[:, None]
    means = np.where(np.isfinite(best[:n]), means, np.inf).min(axis=0)
    means[~reachable] = -np.inf
    # The n-edge walk to the optimal end holds a cycle of the optimal mean.
    return _heaviest_loop(weights, _walk_back(weights, best, int(np.argmax(means))))


def _heaviest_walks(weights: np.ndarray) -> np.ndarray:
    """Karp's table: ``best[k, v]``, the heaviest walk of k edges ending at v (from
    anywhere).

    A sparse graph (the reduced space: a few dozen edges a node) relaxes its
    edges only, grouped by head so that a round is one ``reduceat``; a dense one
    (the full space) relaxes the whole matrix, which is faster there. The walks
    themselves are not kept: ``_walk_back`` retraces the one that is needed.
    """
    n = len(weights)
    best = np.full((n + 1, n), -np.inf)
    best[0] = 0.0
    head, tail = np.nonzero(np.isfinite(weights.T))
    if 4 * len(head) > n * n:
        for k in range(1, n + 1):
            np.max(best[k - 1][:, None] + weights, axis=0, out=best[k])
        return best
    if len(head) == 0:
        return best
    weight = weights[tail, head]
    heads, starts = np.unique(head, return_index=True)
    every = len(heads) == n  # as on cycles: every node has an edge in
    for k in range(1, n + 1):
        walks = best[k - 1][tail]
        walks += weight
        if every:
            np.maximum.reduceat(walks, starts, out=best[k])
        else:
            best[k, heads] = np.maximum.reduceat(walks, starts)
    return best


def _walk_back(weights: np.ndarray, best: np.ndarray, end: int) -> list[int]:
    """The nodes of the heaviest walk of ``len(weights)`` edges to ``end`` (Karp's table
    ``best``), first to last; of equally heavy ones, the one whose node before each is
    the lowest.

    Each node before is one whose walk plus its edge is the table's entry: the
    same sum of the same floats, so equal exactly.
    """
    into = np.ascontiguousarray(weights.T)  # into[v] holds the edges into v
    walk = [end]
    for k in range(len(weights), 0, -1):
        walk.append(int(np.argmax(best[k - 1] + into[walk[-1]])))
    walk.reverse()
    return walk


def _heaviest_loop(weights: np.ndarray, walk: list[int]) -> tuple[list[int], float]:
    """The loop of ``walk`` (from a node's previous visit to the next) of greatest mean
    weight, and that mean; of equal ones, the first closed.

    The loops' means are screened by the walk's running sum of weights, and only
    those within rounding of the best are summed edge by edge, each cycle once
    (a walk of n edges round a short cycle closes it n times over, from each of
    its nodes: the same cycle, its mean differing in the last bits).
    """
    nodes = np.asarray(walk)
    steps = weights[nodes[:-1], nodes[1:]]
    running = np.concatenate([[0.0], np.cumsum(steps)])
    first_seen: dict[int, int] = {}
    loops: list[tuple[int, int]] = []
    for position, node in enumerate(walk):
        if node in first_seen:
            loops.append((first_seen[node], position))
        first_seen[node] = position
    starts, ends = np.array(loops).T
    screened = (running[ends] - running[starts]) / (ends - starts)
    scale = 1.0 + float(np.abs(steps).max())
    close = np.flatnonzero(screened >= screened.max() - 1e-9 * scale)
    cycle: list[int] = []
    cycle_mean = -np.inf
    seen: set[tuple[int, ...]] = set()
    for i in close:
        loop = walk[starts[i] : ends[i]]
        lowest = loop.index(min(loop))
        if (key := tuple(loop[lowest:] + loop[:lowest])) in seen:
            continue
        seen.add(key)
        mean = float(np.mean([weights[a, b] for a, b in _cycle_edges(loop)]))
        if mean > cycle_mean:
            cycle, cycle_mean = loop, mean
    return cycle, cycle_mean


def _on_cycles(weights: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The nodes a cycle can pass through (those of a strongly connected component of more
    than one node, or with an edge to themselves; ascending) and the weights among them,
    less the edges that join two components (no cycle uses one).

    Karp's algorithm costs nodes x edges, and a search's graph is mostly nodes and
    edges no cycle passes: with L3 stuck lifted, 135 of its 729 states lie on cycles,
    joined by 1,184 of its 11,207 pairs of states (docs/performance.md).
    """
    _, component = connected_components(
        csr_matrix(np.isfinite(weights)), directed=True, connection="strong"
    )
    sizes = np.bincount(component)
    nodes = np.flatnonzero((sizes[component] > 1) | np.isfinite(np.diagonal(weights)))
    joined = component[nodes][:, None] == component[nodes][None, :]
    return nodes, np.where(joined, weights[np.ix_(nodes, nodes)], -np.inf)


def _cycle_edges(loop: list[int]) -> list[tuple[int, int]]:
    """Consecutive node pairs of a cycle, the last back to the first."""
    return list(zip(loop, loop[1:] + loop[:1], strict=True))


@dataclass(frozen=True)
class OptimalCycle:
    """A gait found in the transition graph: each state, the action commanded in it,
    and that transition's outcome from rest."""

    weight: str
    states: tuple[int, ...]
    actions: tuple[int, ...]
    forward_m: tuple[float, ...]
    turn_deg: tuple[float, ...]
    tilt_deg: tuple[float, ...]
    reward: tuple[float, ...]
    transition_s: float

    @property
    def speed_m_s(self) -> float:
        """Mean forward speed of the one-step outcomes."""
        return float(np.mean(self.forward_m)) / self.transition_s

    @property
    def mean_reward(self) -> float:
        """Mean reward per transition."""
        return float(np.mean(self.reward))

    @property
    def mean_turn_deg(self) -> float:
        """Mean heading change per transition (counter-clockwise positive)."""
        return float(np.mean(self.turn_deg))


def ranked_cycles(
    graph: TransitionGraph,
    weight: str = "forward",
    max_tilt_deg: float = np.inf,
    transition_s: float = SimConfig().transition_s,
    search: SearchSettings | None = None,
) -> list[OptimalCycle]:
    """The best cycles by ``weight``, best first, among the safe transitions (those tilting
    at most ``max_tilt_deg``; where several actions lead from one state to the same sensed
    state, the heaviest counts): the one of greatest mean weight for ``forward`` and
    ``reward`` (none where the safe transitions hold no cycle), and for ``straight``
    every cycle the relaxation finds (the straight ones fastest first, then the others
    least turning first; ``search`` prices the straight search's turns)."""
    if weight not in WEIGHTS:
        raise ValueError(f"unknown weight {weight!r}; one of {', '.join(WEIGHTS)}")
    if weight == "straight":
        prices = (search or SearchSettings()).turn_prices_m_per_deg
        return _straight_cycles(graph, max_tilt_deg, transition_s, prices)
    values = graph.forward_m if weight == "forward" else graph.reward
    cycle = _heaviest_cycle(graph, values, weight, max_tilt_deg, transition_s)
    return [] if cycle is None else [cycle]


def _straight_cycles(
    graph: TransitionGraph, max_tilt_deg: float, transition_s: float, prices_m_per_deg: np.ndarray
) -> list[OptimalCycle]:
    """Cycles found turning at most ``STRAIGHT_TURN_DEG`` a transition, fastest first,
    then the others, least turning first.

    A constrained maximum mean cycle, by Lagrangian relaxation: for each price of a
    degree of turn (``prices_m_per_deg``), either sign, the cycle of greatest mean
    progress less its priced turn (each finds a cycle on the hull of mean turn
    against mean progress, from the fastest to the most turning either way), and for
    each price of a degree of turn in any one transition, the cycle of greatest
    progress less that (cycles that turn little at every step). A straight cycle that
    is neither can be missed: the search says what its walk did.
    """
    found: dict[tuple[tuple[int, ...], tuple[int, ...]], OptimalCycle] = {}
    prices = np.concatenate([-prices_m_per_deg[::-1], [0.0], prices_m_per_deg])

    def priced(turn_deg: np.ndarray) -> Callable[[float], OptimalCycle | None]:
        return lambda price: _heaviest_cycle(
            graph, graph.forward_m - price * turn_deg, "straight", max_tilt_deg, transition_s
        )

    cycles = _along_prices(priced(graph.turn_deg), prices) + _along_prices(
        priced(np.abs(graph.turn_deg)), prices_m_per_deg
    )
    for cycle in cycles:
        if cycle is not None:
            # Keyed by states and actions: two actions can lead from a state to the same one.
            found.setdefault((cycle.states, cycle.actions), cycle)
    straight = [c for c in found.values() if abs(c.mean_turn_deg) <= STRAIGHT_TURN_DEG]
    turning = [c for c in found.values() if abs(c.mean_turn_deg) > STRAIGHT_TURN_DEG]
    return sorted(straight, key=lambda c: -c.speed_m_s) + sorted(
        turning, key=lambda c: abs(c.mean_turn_deg)
    )


def _along_prices(
    best_at: Callable[[float], OptimalCycle | None], prices: np.ndarray
) -> list[OptimalCycle | None]:
    """``best_at(price)`` for each of ``prices`` (ascending), found at fewer of them.

    The best mean over cycles of progress less a price of turn is a maximum of
    lines in the price, so convex: a cycle best at two prices is best at every
    price between (another as good there is a tie in both progress and turn), and
    only a range whose two ends differ is split, at its middle price.
    """
    cycles: list[OptimalCycle | None] = [None] * len(prices)
    if len(prices) == 0:
        return cycles

    def key(cycle: OptimalCycle | None) -> object:
        return None if cycle is None else (cycle.states, cycle.actions)

    def fill(low: int, high: int) -> None:  # the ends are known
        if key(cycles[low]) == key(cycles[high]):
            cycles[low + 1 : high] = [cycles[low]] * (high - low - 1)
        elif high - low > 1:
            middle = (low + high) // 2
            cycles[middle] = best_at(float(prices[middle]))
            fill(low, middle)
            fill(middle, high)

    cycles[0] = best_at(float(prices[0]))
    if len(prices) > 1:
        cycles[-1] = best_at(float(prices[-1]))
        fill(0, len(prices) - 1)
    return cycles


def _heaviest_cycle(
    graph: TransitionGraph,
    values: np.ndarray,
    weight: str,
    max_tilt_deg: float,
    transition_s: float,
) -> OptimalCycle | None:
    """The safe cycle of greatest mean ``values`` (one per edge), tilting at most
    ``max_tilt_deg``; each transition's outcome is the graph's, not ``values``."""
    node_of = np.full(N_STATES, -1)
    node_of[graph.nodes] = np.arange(len(graph.nodes))
    src, dst = node_of[graph.source], node_of[graph.target]
    usable = np.flatnonzero(graph.safe & (graph.tilt_deg <= max_tilt_deg) & (dst >= 0))
    # Heaviest edge per (source, target): sort by weight so the last write wins.
    usable = usable[np.argsort(values[usable], kind="stable")]
    n = len(graph.nodes)
    weights = np.full((n, n), -np.inf)
    edge = np.full((n, n), -1)
    weights[src[usable], dst[usable]] = values[usable]
    edge[src[usable], dst[usable]] = usable
    on_cycles, among = _on_cycles(weights)
    loop, _ = max_mean_cycle(among)
    if not loop:
        return None
    loop = [int(on_cycles[i]) for i in loop]
    chosen = [int(edge[a, b]) for a, b in _cycle_edges(loop)]
    # Start the cycle at its lowest state so that the same gait always reads the same.
    first = int(np.argmin(graph.nodes[loop]))
    chosen = chosen[first:] + chosen[:first]
    return OptimalCycle(
        weight=weight,
        states=tuple(int(graph.source[e]) for e in chosen),
        actions=tuple(int(graph.action[e]) for e in chosen),
        forward_m=tuple(float(graph.forward_m[e]) for e in chosen),
        turn_deg=tuple(float(graph.turn_deg[e]) for e in chosen),
        tilt_deg=tuple(float(graph.tilt_deg[e]) for e in chosen),
        reward=tuple(float(graph.reward[e]) for e in chosen),
        transition_s=transition_s,
    )


def walk_sequence(
    actions: tuple[int, ...],
    start_state: int,
    scenario: Scenario | None = None,
    config: SimConfig | None = None,
    repeats: int = 20,
) -> WalkSummary:
    """Command ``actions`` in turn, ``repeats`` times over, from rest in ``start_state``."""
    return summarize(_open_loop(actions, start_state, "forward", scenario, config, repeats))


def _open_loop(
    actions: tuple[int, ...],
    start_state: int,
    reward: str,
    scenario: Scenario | None,
    config: SimConfig | None,
    repeats: int,
) -> Walk:
    """``actions`` commanded in turn, ``repeats`` times over, from rest in ``start_state``,
    each transition judged by ``reward``."""
    if repeats < 1:
        raise ValueError(f"repeats must be at least 1, got {repeats}")
    env = HexapodGaitEnv(reward, config, scenario)
    try:
        return walk_policy(env, scripted_policy(actions), repeats * len(actions), start_state)
    finally:
        env.close()


def walk_and_outcomes(
    cycle: OptimalCycle,
    reward: str,
    scenario: Scenario | None = None,
    config: SimConfig | None = None,
    repeats: int = 20,
) -> tuple[WalkSummary, dict[str, np.ndarray]]:
    """A found cycle walked on the dynamic model from rest in its first state: the
    walk's summary (of its first ``repeats`` cycles, as :func:`walk_sequence` gives
    it) and each cycle position's outcome as the walk meets it (at least two cycles
    walked: the first, leaving rest, is left out).

    One simulation gives both, so a search round that re-measures the cycle it
    walked simulates it once, not twice.
    """
    length = len(cycle.actions)
    walk = _open_loop(cycle.actions, cycle.states[0], reward, scenario, config, max(repeats, 2))
    return summarize(walk.first(repeats * length)), _outcomes(walk, length)


def _outcomes(walk: Walk, length: int) -> dict[str, np.ndarray]:
    """Each position of a cycle of ``length`` walked over and over: the first cycle
    (leaving rest) left out, the others averaged; the sensed target the one reached
    most often, safe only if safe every time. Arrays of shape (length,) keyed as
    :class:`TransitionGraph`'s fields."""
    cycles = walk.transitions // length
    by_position = {
        "target": walk.sensed,
        "forward_m": walk.forward,
        "turn_deg": walk.turn_deg,
        "tilt_deg": walk.tilt_deg,
        "reward": walk.reward,
        "safe": ~(walk.fallen | walk.unstable | walk.body_contact),
    }
    rows = {
        k: v[length : cycles * length].reshape(cycles - 1, length) for k, v in by_position.items()
    }
    # Each position's column averaged as a 1-D array: numpy sums one pairwise, and
    # down a 2-D array's columns row by row, which differs in the last bits (and
    # the searches measured before averaged 1-D arrays).
    out = {
        k: np.array([np.mean(column.copy()) for column in rows[k].T])
        for k in ("forward_m", "turn_deg", "tilt_deg", "reward")
    }
    out["target"] = np.array(
        [np.bincount(column).argmax() for column in rows["target"].T.astype(np.int64)]
    )
    out["safe"] = rows["safe"].all(axis=0)
    return out


_OUTCOMES = ("target", "forward_m", "turn_deg", "tilt_deg", "reward", "safe")


def remeasured(
    graph: TransitionGraph, cycle: OptimalCycle, outcomes: dict[str, np.ndarray]
) -> TransitionGraph:
    """The graph with the cycle's edges taking the outcomes measured along its walk."""
    edges = np.array(
        [
            int(np.flatnonzero((graph.source == s) & (graph.action == a))[0])
            for s, a in zip(cycle.states, cycle.actions, strict=True)
        ]
    )
    changed = {}
    for key in _OUTCOMES:
        column = getattr(graph, key).copy()
        column[edges] = outcomes[key].astype(column.dtype)
        changed[key] = column
    return dataclasses.replace(graph, **changed)


def agrees(
    cycle: OptimalCycle, walked: WalkSummary, agreement: float = SearchSettings.agreement
) -> bool:
    """Whether a walk's speed is within ``agreement`` (a share) of its cycle's prediction,
    and for a straight cycle whether the walk is straight too."""
    scale = max(abs(walked.speed_m_s), abs(cycle.speed_m_s), 1e-9)
    speed_agrees = abs(walked.speed_m_s - cycle.speed_m_s) <= agreement * scale
    return speed_agrees and (cycle.weight != "straight" or walked.straight)


@dataclass(frozen=True)
class Found:
    """A weight's best cycle, its walk, and how the search got there."""

    cycle: OptimalCycle
    walked: WalkSummary
    rounds: int
    """Searches run: 1 when the first cycle's walk agreed with its prediction."""
    agrees: bool


class CycleWalks:
    """The cycles walked from rest on a query's robot, each simulated once.

    A walk is deterministic, so the searches of every weight (and each search's
    later rounds) take a cycle walked before without walking it again.
    ``transitions`` counts what was simulated.
    """

    def __init__(self, query: SearchQuery, config: SimConfig | None = None) -> None:
        self.query = query
        self.config = config
        self.transitions = 0
        self._walked: dict[tuple[tuple[int, ...], ...], tuple[WalkSummary, dict]] = {}

    @classmethod
    def of(
        cls, query: SearchQuery, config: SimConfig | None, walks: CycleWalks | None
    ) -> CycleWalks:
        """``walks`` where given (refused unless of the same query and configuration), else
        walks of their own."""
        if walks is None:
            return cls(query, config)
        if (walks.query, walks.config) != (query, config):
            raise ValueError("walks must be of the same query and simulator configuration")
        return walks

    def __call__(self, cycle: OptimalCycle) -> tuple[WalkSummary, dict[str, np.ndarray]]:
        """The cycle's walk and its outcomes (:func:`walk_and_outcomes`)."""
        # Keyed by states and actions: two actions can lead from a state to the same one.
        key = (cycle.states, cycle.actions)
        if key not in self._walked:
            q = self.query
            self._walked[key] = walk_and_outcomes(
                cycle, q.reward, q.scenario, self.config, q.repeats
            )
            self.transitions += max(q.repeats, 2) * len(cycle.actions)
        return self._walked[key]


def refined_best(
    graph: TransitionGraph,
    query: SearchQuery,
    weight: str,
    config: SimConfig | None = None,
    rounds: int | None = None,
    walks: CycleWalks | None = None,
) -> Found | None:
    """The best cycle by ``weight``, searched again with its edges re-measured along its
    walk until the walk agrees with the prediction (at most ``rounds`` searches, by
    default the query's ``SearchSettings.rounds``).

    The straight search ends only at a walk that agrees and is the fastest
    straight walk so far: a prediction from rest can rank a cycle above a
    faster one it walks worse than (with R1 missing, the first straight walk
    to agree was 0.93 of the speed of one walked before it). When no search
    ends it, the cycle that walked best by ``weight`` (its walked speed, the
    mean reward its walk met, or for ``straight`` the fastest straight walk,
    else the least turning) is returned, marked as disagreeing where it does.
    A search that finds a cycle walked before takes its outcomes again
    without walking it (a walk is deterministic); the straight search takes
    the best cycle not walked yet instead, and stops when there is none.
    ``walks``: the robot's walks so far, shared with the other weights' searches
    (the query's and ``config``'s).
    """
    walks = CycleWalks.of(query, config, walks)
    settings = query.search
    if rounds is None:
        rounds = settings.rounds(weight)
    tilt = np.inf if query.max_tilt_deg is None else query.max_tilt_deg
    transition_s = (config or SimConfig()).transition_s
    tried: list[tuple[tuple[float, float], Found]] = []
    fastest_straight_m_s = -np.inf
    # This search's walks, by states and actions, as ``walks`` keys them.
    walked_before: dict[tuple[tuple[int, ...], ...], tuple[tuple[float, float], Found, dict]] = {}
    for round_ in range(1, rounds + 1):
        ranked = ranked_cycles(graph, weight, tilt, transition_s, settings)
        untried = [c for c in ranked if (c.states, c.actions) not in walked_before]
        if untried:
            cycle = untried[0]
            walked, outcomes = walks(cycle)
            found = Found(cycle, walked, round_, agrees(cycle, walked, settings.agreement))
            if found.agrees and (weight != "straight" or walked.speed_m_s >= fastest_straight_m_s):
                return found
            if walked.straight:
                fastest_straight_m_s = max(fastest_straight_m_s, walked.speed_m_s)
            value = _walked_value(weight, walked, outcomes)
            walked_before[cycle.states, cycle.actions] = (value, found, outcomes)
        elif ranked and weight != "straight":
            cycle = ranked[0]
        else:
            break
        value, found, outcomes = walked_before[cycle.states, cycle.actions]
        tried.append((value, found))
        graph = remeasured(graph, cycle, outcomes)
    if not tried:
        return None
    _, best = max(tried, key=lambda item: item[0])
    return dataclasses.replace(best, rounds=len(tried))


def _walked_value(
    weight: str, walked: WalkSummary, outcomes: dict[str, np.ndarray]
) -> tuple[float, float]:
    """How well a disagreeing cycle walked by ``weight``, greatest best."""
    if weight == "straight":
        if walked.straight:
            return (1.0, walked.speed_m_s)
        return (0.0, -abs(walked.heading_drift_deg) / max(walked.transitions, 1))
    if weight == "forward":
        return (1.0, walked.speed_m_s)
    return (1.0, float(outcomes["reward"].mean()))


def healthy_tripod(
    scenario: Scenario | None = None, config: SimConfig | None = None, repeats: int = 20
) -> WalkSummary:
    """The scripted tripod on the healthy robot, walked as a found cycle is: the reference."""
    tripod = tuple(cycle_states(GAITS["tripod"]))
    return walk_sequence(tripod, tripod[-1], (scenario or Scenario()).healthy(), config, repeats)


def cycle_record(found: Found, tripod: WalkSummary) -> dict:
    """A cycle, its walk on the dynamic model and its speed against the tripod, for JSON."""
    cycle, walked = found.cycle, found.walked
    return {
        "rounds": found.rounds,
        "walk_agrees_with_prediction": found.agrees,
        "weight": cycle.weight,
        "cycle": [state_string(s) for s in cycle.states],
        "actions": [state_string(a) for a in cycle.actions],
        "length": len(cycle.states),
        "from_rest": {
            "speed_m_s": cycle.speed_m_s,
            "mean_reward": cycle.mean_reward,
            "forward_m": list(cycle.forward_m),
            "turn_deg": list(cycle.turn_deg),
            "tilt_deg": list(cycle.tilt_deg),
        },
        "gait": asdict(analyse_cycle(cycle.states)),
        "walked": walked.as_dict(),
        "speed_ratio": walked.speed_m_s / tripod.speed_m_s,
    }


@dataclass(frozen=True)
class SearchQuery:
    """What to search: a space, a reward, the robot, and how found cycles are walked.

    Attributes
    ----------
    space, reward:
        The learner's state-action space and reward.
    scenario:
        The robot and its world (broken legs included).
    fault_aware:
        Keep missing legs LIFTED, so that the space's rules count only real legs.
    max_tilt_deg:
        Leave out transitions that tilt the body more (None: keep all).
    repeats:
        Cycles each found gait is walked on the dynamic model.
    search:
        How each weight's best cycle is refined (a run's ``[planner.search]``).
    """

    space: str = "reduced"
    reward: str = "fuzzy"
    scenario: Scenario = field(default_factory=Scenario)
    fault_aware: bool = False
    max_tilt_deg: float | None = None
    repeats: int = 20
    search: SearchSettings = field(default_factory=SearchSettings)

    def __post_init__(self) -> None:
        if self.space not in SPACES:
            raise ValueError(f"unknown space {self.space!r}; one of {', '.join(SPACES)}")
        check_reward(self.reward)
        if self.repeats < 1:
            raise ValueError(f"repeats must be at least 1, got {self.repeats}")
        if self.max_tilt_deg is not None and not self.max_tilt_deg >= 0.0:
            raise ValueError(f"max_tilt_deg must be a non-negative angle, got {self.max_tilt_deg}")


@dataclass(frozen=True)
class SearchResult:
    """The transition graph's size, the reference tripod, and each weight's best cycle walked."""

    query: SearchQuery
    transitions_simulated: int
    start_states: int
    graph_s: float
    tripod: WalkSummary
    best: dict[str, Found | None]

    def as_dict(self) -> dict[str, object]:
        """Plain values, for JSON."""
        q = self.query
        out: dict[str, object] = {
            "space": q.space,
            "reward": q.reward,
            "faults": list(q.scenario.fault_strings),
            "fault_aware": q.fault_aware,
            "max_tilt_deg": q.max_tilt_deg,
            "transitions_simulated": self.transitions_simulated,
            "healthy_tripod_speed_m_s": self.tripod.speed_m_s,
        }
        # Under their own key: a weight named "reward" would overwrite the reward's name.
        out["best_by"] = {
            weight: None if found is None else cycle_record(found, self.tripod)
            for weight, found in self.best.items()
        }
        return out

    def save(self, path: str | Path) -> Path:
        """Write :meth:`as_dict` as JSON, atomically."""
        return atomic_write_text(path, json.dumps(self.as_dict(), indent=2) + "\n")


def search(
    query: SearchQuery,
    config: SimConfig | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> SearchResult:
    """The space's transition graph, its best cycle by each weight, each walked on the model."""
    began = time.perf_counter()
    graph = transition_graph(
        query.space,
        query.reward,
        query.scenario,
        config,
        fault_aware=query.fault_aware,
        progress=progress,
    )
    graph_s = time.perf_counter() - began
    tripod = healthy_tripod(query.scenario, config, query.repeats)
    walks = CycleWalks(query, config)
    best = {weight: refined_best(graph, query, weight, config, walks=walks) for weight in WEIGHTS}
    return SearchResult(query, graph.edges, len(graph.nodes), graph_s, tripod, best)
