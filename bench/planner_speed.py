"""The planner's two hot spots, each against the way it ran before, in this process.

1. **A walk judged in one batch.** The search and the planner walk one robot
   at a time, and a single robot's fuzzy reward costs about as much as its
   physics. ``walk_policy`` now carries out every transition and rewards them
   all at the end, in one batch; before, ``env.step`` rewarded each as it
   ended. Both walk the broken robot's best cycle, alternately; same rewards
   (checked).
2. **Karp where a cycle can pass.** Karp's algorithm costs nodes x edges; it
   now runs on the strongly connected components only, against the whole
   graph of safe transitions, for the most forward cycle (the same cycle,
   checked).
3. **The straight search's prices bisected.** It finds the cycle of greatest
   progress less a price of turn at 49 prices; a cycle best at two prices is
   best at every price between, so Karp now runs only where a range's ends
   differ, against Karp at every price (the same cycles, checked), on the graph
   as sensed and, with ``--frame``, in the free gait's frame.
4. **Karp's table without its parents.** Karp's rounds now keep the heaviest
   walks' weights only, and the one walk needed is retraced from the table;
   each loop of that walk's best cycle is summed once. Against the rounds that
   kept every walk's parent and summed every loop (``karp_with_parents``), on
   the most forward search's cycles, as sensed and with ``--frame`` in the free
   gait's frame (the same cycle, checked).

    python bench/planner_speed.py [--fault L3:missing] [--transitions 120] [--rounds 5] [--frame]
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from hexagait.analysis import optimum
from hexagait.env import HexapodGaitEnv
from hexagait.gaits import scripted_policy
from hexagait.learning.config import FREE_FRAME_SIM
from hexagait.scenario import Scenario
from hexagait.sim.config import SimConfig
from hexagait.walk import walk_policy


def stepped_rewards(env: HexapodGaitEnv, actions: list[int], start: int) -> np.ndarray:
    """The walk as it ran before: ``env.step`` rewards each transition as it ends."""
    env.reset(options={"state": start})
    return np.array([env.step(a)[1] for a in actions])


def forward_weights(graph: optimum.TransitionGraph) -> np.ndarray:
    """The most forward search's weights over the graph's nodes, as ``_heaviest_cycle``
    builds them (the heaviest safe edge of each pair)."""
    node_of = np.full(729, -1)
    node_of[graph.nodes] = np.arange(len(graph.nodes))
    src, dst = node_of[graph.source], node_of[graph.target]
    usable = np.flatnonzero(graph.safe & (dst >= 0))
    usable = usable[np.argsort(graph.forward_m[usable], kind="stable")]
    weights = np.full((len(graph.nodes), len(graph.nodes)), -np.inf)
    weights[src[usable], dst[usable]] = graph.forward_m[usable]
    return weights


def on_cycles_only(weights: np.ndarray) -> list[int]:
    """Karp on the strongly connected components (how the search runs it now)."""
    nodes, among = optimum._on_cycles(weights)
    return sorted(int(nodes[i]) for i in optimum.max_mean_cycle(among)[0])


def straight_at_every_price(graph: optimum.TransitionGraph) -> list[optimum.OptimalCycle]:
    """The straight search's cycles as it found them before: Karp at each of its prices."""
    prices = optimum.SearchSettings().turn_prices_m_per_deg
    signed = np.concatenate([-prices[::-1], [0.0], prices])
    priced = [graph.forward_m - p * graph.turn_deg for p in signed]
    priced += [graph.forward_m - p * np.abs(graph.turn_deg) for p in prices]
    found: dict[object, optimum.OptimalCycle] = {}
    for values in priced:
        cycle = optimum._heaviest_cycle(graph, values, "straight", np.inf, 0.4)
        if cycle is not None:
            found.setdefault((cycle.states, cycle.actions), cycle)
    return list(found.values())


def karp_with_parents(weights: np.ndarray) -> list[int]:
    """The most forward cycle's nodes, sorted, as Karp found it before: every round kept
    each node's parent, and every loop of the walk was summed."""
    n = len(weights)
    best = np.full((n + 1, n), -np.inf)
    best[0] = 0.0
    parent = np.zeros((n + 1, n), dtype=np.int64)
    head, tail = np.nonzero(np.isfinite(weights.T))
    weight = weights[tail, head]
    heads, starts, counts = np.unique(head, return_index=True, return_counts=True)
    position = np.arange(len(head))
    for k in range(1, n + 1):
        walks = best[k - 1][tail] + weight
        heaviest = np.maximum.reduceat(walks, starts)
        at_max = walks == np.repeat(heaviest, counts)
        first = np.minimum.reduceat(np.where(at_max, position, len(head)), starts)
        best[k, heads] = heaviest
        reached = np.isfinite(heaviest)
        parent[k, heads[reached]] = tail[first[reached]]
    with np.errstate(invalid="ignore"):
        means = (best[n][None, :] - best[:n]) / (n - np.arange(n))[:, None]
    means = np.where(np.isfinite(best[:n]), means, np.inf).min(axis=0)
    means[~np.isfinite(best[n])] = -np.inf
    walk = [int(np.argmax(means))]
    for k in range(n, 0, -1):
        walk.append(int(parent[k][walk[-1]]))
    walk.reverse()
    first_seen: dict[int, int] = {}
    cycle, cycle_mean = [], -np.inf
    for at, node in enumerate(walk):
        if node in first_seen:
            loop = walk[first_seen[node] : at]
            mean = float(np.mean([weights[a, b] for a, b in optimum._cycle_edges(loop)]))
            if mean > cycle_mean:
                cycle, cycle_mean = loop, mean
        first_seen[node] = at
    return sorted(cycle)


def timed(ways: dict[str, object], rounds: int) -> dict[str, tuple[float, object]]:
    """Each way's median wall time over ``rounds``, the ways alternating, and its result."""
    times: dict[str, list[float]] = {name: [] for name in ways}
    results = {}
    for _ in range(rounds):
        for name, way in ways.items():
            began = time.perf_counter()
            results[name] = way()  # type: ignore[operator]
            times[name].append(time.perf_counter() - began)
    return {name: (statistics.median(times[name]), results[name]) for name in ways}


def report(title: str, measured: dict[str, tuple[float, object]], same: bool) -> None:
    """Print each way's time and the ratio of the first (before) to the second (now)."""
    (before, (t0, _)), (now, (t1, _)) = measured.items()
    print(f"{title}:")
    print(f"  {before}: {t0:.3f} s;  {now}: {t1:.3f} s;  speed ratio {t0 / t1:.2f}")
    print(f"  same result: {'yes' if same else 'NO'}")
    if not same:
        raise SystemExit(f"{title}: the two ways differ")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fault", action="append", help="default: L3:missing")
    parser.add_argument("--transitions", type=int, default=120)
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--frame", action="store_true", help="also in the free gait's frame")
    args = parser.parse_args()
    faults = args.fault or ["L3:missing"]
    robot = ", ".join(faults)
    scenario = Scenario.build(faults=faults)
    graph = optimum.transition_graph("reduced", "fuzzy", scenario)
    frames = {"as sensed": graph}
    if args.frame:
        framed = SimConfig(**FREE_FRAME_SIM)
        frames["in the free frame"] = optimum.transition_graph("reduced", "fuzzy", scenario, framed)
    cycle = optimum.ranked_cycles(graph, "reward")[0]
    actions = [cycle.actions[k % len(cycle.actions)] for k in range(args.transitions)]
    env = HexapodGaitEnv("fuzzy", scenario=scenario)
    walks = timed(
        {
            "rewarded as each ends": lambda: stepped_rewards(env, actions, cycle.states[0]),
            "judged in one batch": lambda: (
                walk_policy(
                    env, scripted_policy(cycle.actions), args.transitions, cycle.states[0]
                ).reward
            ),
        },
        args.rounds,
    )
    (_, before), (_, now) = walks.values()
    report(
        f"{robot}: a walk of {args.transitions} transitions",
        walks,
        np.array_equal(before, now),
    )
    weights = forward_weights(graph)
    karp = timed(
        {
            "the whole graph": lambda: sorted(optimum.max_mean_cycle(weights)[0]),
            "where a cycle can pass": lambda: on_cycles_only(weights),
        },
        args.rounds,
    )
    (_, whole), (_, pruned) = karp.values()
    nodes, among = optimum._on_cycles(weights)
    report(
        f"{robot}: Karp for the most forward cycle, {len(graph.nodes)} states and "
        f"{int(np.isfinite(weights).sum())} pairs, {len(nodes)} and "
        f"{int(np.isfinite(among).sum())} on cycles",
        karp,
        whole == pruned,
    )
    for frame, searched in frames.items():
        nodes, among = optimum._on_cycles(forward_weights(searched))
        tables = timed(
            {
                "every walk's parent kept": lambda a=among: karp_with_parents(a),
                "the walk retraced": lambda a=among: sorted(optimum.max_mean_cycle(a)[0]),
            },
            args.rounds,
        )
        (_, kept), (_, retraced) = tables.values()
        report(
            f"{robot}, {frame}: Karp's table for the most forward cycle, {len(nodes)} states "
            f"and {int(np.isfinite(among).sum())} pairs on cycles",
            tables,
            kept == retraced,
        )
    prices = optimum.SearchSettings().turn_prices_m_per_deg
    for frame, searched in frames.items():
        straight = timed(
            {
                "Karp at every price": lambda g=searched: straight_at_every_price(g),
                "prices bisected": lambda g=searched: optimum._straight_cycles(
                    g, np.inf, 0.4, prices
                ),
            },
            args.rounds,
        )
        (_, every), (_, bisected) = straight.values()
        report(
            f"{robot}, {frame}: the straight search's cycles, {len(searched.nodes)} states",
            straight,
            sorted(every, key=repr) == sorted(bisected, key=repr),
        )


if __name__ == "__main__":
    main()
