"""The gait search: Karp's cycle on hand-made graphs, then the robot's own spaces."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from hexagait import facts
from hexagait.analysis import optimum as opt
from hexagait.analysis.gait import analyse_cycle
from hexagait.gaits import GAITS
from hexagait.robot.legs import LegState
from hexagait.scenario import Scenario
from hexagait.sim.config import SimConfig
from hexagait.states import state_legs_table

L2_MISSING = Scenario.build(["L2:missing"])

NO = -np.inf


def brute_force_best_mean(weights: np.ndarray) -> float:
    """Greatest mean over every simple cycle of a small graph."""
    n = len(weights)
    best = NO
    for length in range(1, n + 1):
        for nodes in itertools.permutations(range(n), length):
            if nodes[0] != min(nodes):
                continue
            edges = [weights[a, b] for a, b in zip(nodes, nodes[1:] + nodes[:1], strict=True)]
            if np.all(np.isfinite(edges)):
                best = max(best, float(np.mean(edges)))
    return best


def best_cycle(graph, weight, **kwargs):
    """The best cycle by ``weight``, or None where the safe transitions hold none."""
    ranked = opt.ranked_cycles(graph, weight, **kwargs)
    return ranked[0] if ranked else None


def test_max_mean_cycle_prefers_the_better_mean_to_the_longer_sum() -> None:
    w = np.full((4, 4), NO)
    w[0, 1], w[1, 0] = 3.0, 1.0  # mean 2
    w[1, 2], w[2, 3], w[3, 1] = 2.5, 2.5, 2.5  # mean 2.5, the best
    w[2, 2] = 2.4  # a self-loop just below
    cycle, mean = opt.max_mean_cycle(w)
    assert mean == pytest.approx(2.5)
    assert sorted(cycle) == [1, 2, 3]


@pytest.mark.parametrize(
    ("density", "sizes", "seed"),
    # Dense graphs relax the whole matrix; under a quarter of the pairs joined, the edges.
    [(0.45, (2, 7), 0), (0.2, (4, 8), 1)],
)
def test_max_mean_cycle_agrees_with_brute_force_on_random_graphs(density, sizes, seed) -> None:
    rng = np.random.default_rng(seed)
    for _ in range(40):
        n = int(rng.integers(*sizes))
        w = np.where(rng.random((n, n)) < density, rng.normal(size=(n, n)), NO)
        cycle, mean = opt.max_mean_cycle(w)
        expected = brute_force_best_mean(w)
        assert mean == pytest.approx(expected, abs=1e-12)
        if cycle:
            edges = [w[a, b] for a, b in zip(cycle, cycle[1:] + cycle[:1], strict=True)]
            assert np.mean(edges) == pytest.approx(mean, abs=1e-12)


def test_sparse_and_dense_relaxations_break_ties_alike() -> None:
    # Integer weights tie often; the edge-wise table must be the dense one exactly, and
    # the walk retraced from it the walk of lowest nodes before (the dense argmax's).
    rng = np.random.default_rng(2)
    for density in (0.1, 0.2):
        n = 12
        w = np.where(rng.random((n, n)) < density, rng.integers(-2, 3, (n, n)) * 1.0, NO)
        best = opt._heaviest_walks(w)
        dense_best = np.full((n + 1, n), NO)
        dense_best[0] = 0.0
        parent = np.zeros((n + 1, n), dtype=np.int64)
        for k in range(1, n + 1):
            walks = dense_best[k - 1][:, None] + w
            dense_best[k] = walks.max(axis=0)
            parent[k] = walks.argmax(axis=0)
        np.testing.assert_array_equal(best, dense_best)
        for end in np.flatnonzero(np.isfinite(best[n])):
            walk = opt._walk_back(w, best, int(end))
            assert len(walk) == n + 1 and walk[-1] == end
            for k in range(n, 0, -1):
                assert walk[k - 1] == parent[k][walk[k]]


def test_the_heaviest_loop_of_a_walk_is_its_best_cycle_once_each() -> None:
    # A walk round a short cycle closes it from each of its nodes; a longer loop worse.
    w = np.full((4, 4), NO)
    w[0, 1], w[1, 0] = 1.0, 2.0  # mean 1.5
    w[1, 2], w[2, 3], w[3, 1] = 1.0, 1.0, 1.0  # mean 1
    walk = [2, 3, 1, 0, 1, 0, 1, 0, 1]
    cycle, mean = opt._heaviest_loop(w, walk)
    assert sorted(cycle) == [0, 1] and mean == 1.5


def test_the_cycle_is_sought_only_where_a_cycle_can_pass() -> None:
    # Karp runs on the nodes of strongly connected components, without the edges between
    # them: the same best cycle as on the whole graph, tails and bridges left out.
    rng = np.random.default_rng(5)
    for _ in range(60):
        n = int(rng.integers(3, 8))
        w = np.where(rng.random((n, n)) < 0.3, rng.normal(size=(n, n)), NO)
        w[:, 0] = NO  # no edge into node 0: it lies on no cycle
        nodes, among = opt._on_cycles(w)
        assert 0 not in nodes and among.shape == (len(nodes), len(nodes))
        cycle, mean = opt.max_mean_cycle(w)
        found, found_mean = opt.max_mean_cycle(among)
        assert found_mean == pytest.approx(brute_force_best_mean(w), abs=1e-12)
        # The same cycle; its mean summed from another of its nodes differs in the last bit.
        assert sorted(nodes[found].tolist()) == sorted(cycle)
        assert found_mean == pytest.approx(mean, abs=1e-12)


def test_a_graph_without_a_cycle_has_none() -> None:
    w = np.full((3, 3), NO)
    w[0, 1] = w[1, 2] = 1.0
    assert opt.max_mean_cycle(w) == ([], NO)


def test_a_missing_leg_is_lifted_in_every_start_state() -> None:
    nodes = opt.start_states(L2_MISSING)
    assert len(nodes) == 3**5
    assert np.all(state_legs_table()[nodes, 1] == LegState.LIFTED)
    assert len(opt.start_states(None)) == 3**6
    # Known as the target last commanded, a missing leg is commanded like any.
    commanded = SimConfig(state="commanded")
    assert np.array_equal(opt.start_states(L2_MISSING, commanded), np.arange(3**6))


def test_searched_where_the_state_holds_the_pose_l1_missing_walks_at_its_five_legged_bound():
    """As sensed, the search's best straight cycle with L1 missing walks 0.387 of the
    tripod (docs/results.md): from rest, the sensed state does not say where the body
    sags. Known as the target last commanded, each transition is measured from the pose
    it walks in, and the search finds the 0.678 cycle, near the 2/3 a five-legged
    robot's stroke bounds it by."""
    robot = Scenario.build(["L1:missing"])
    frame = SimConfig(state="commanded", footholds="masked")
    graph = opt.transition_graph("reduced", "fuzzy", robot, frame)
    found = opt.refined_best(graph, opt.SearchQuery(scenario=robot), "straight", frame)
    tripod = opt.healthy_tripod()
    assert found is not None and found.walked.straight and found.walked.falls == 0
    assert found.walked.speed_m_s >= 0.6 * tripod.speed_m_s


@pytest.fixture(scope="module")
def five_legs() -> opt.TransitionGraph:
    return opt.transition_graph("reduced", "fuzzy", L2_MISSING, fault_aware=True)


def test_fault_aware_graph_never_commands_the_missing_leg_down(five_legs) -> None:
    legs = state_legs_table()
    assert np.all(legs[five_legs.action, 1] == LegState.LIFTED)
    assert np.all(legs[five_legs.target, 1] == LegState.LIFTED)


def test_five_legged_ceiling_walks_but_stays_far_below_the_tripod(five_legs) -> None:
    """The reduced space's best gait without L2, checked on the dynamic model."""
    cycle = best_cycle(five_legs, "reward")
    assert cycle is not None
    walked, _ = opt.walk_and_outcomes(cycle, "fuzzy", L2_MISSING, repeats=5)
    tripod = opt.healthy_tripod(repeats=5)
    assert walked.falls == 0
    assert abs(walked.heading_drift_deg) < 10.0
    assert 0.3 < walked.speed_m_s / tripod.speed_m_s < 0.6
    # The one-step outcomes from rest predict the walk closely for this gait.
    assert walked.speed_m_s == pytest.approx(cycle.speed_m_s, rel=0.05)


def test_the_fastest_cycle_is_at_least_as_fast_as_the_most_rewarded(five_legs) -> None:
    fastest = best_cycle(five_legs, "forward")
    rewarded = best_cycle(five_legs, "reward")
    assert fastest.speed_m_s >= rewarded.speed_m_s
    assert rewarded.mean_reward >= fastest.mean_reward


def test_a_tilt_limit_only_leaves_transitions_out(five_legs) -> None:
    free = best_cycle(five_legs, "forward")
    limited = best_cycle(five_legs, "forward", max_tilt_deg=2.0)
    assert max(limited.tilt_deg) <= 2.0
    assert limited.speed_m_s <= free.speed_m_s


def test_the_healthy_reduced_space_is_best_walked_by_the_tripod() -> None:
    """Under the reduced space's rules the tripod is the optimum (the learner's ceiling)."""
    graph = opt.transition_graph("reduced", "fuzzy")
    cycle = best_cycle(graph, "reward")
    assert analyse_cycle(cycle.states).gait_class == "tripod"
    assert len(cycle.states) == len(GAITS["tripod"])
    walked, _ = opt.walk_and_outcomes(cycle, "fuzzy", repeats=5)
    assert walked.speed_m_s / opt.healthy_tripod(repeats=5).speed_m_s == pytest.approx(
        1.0, abs=0.03
    )


def test_unknown_weight_is_one_sentence(five_legs) -> None:
    with pytest.raises(ValueError, match="unknown weight 'speed'"):
        best_cycle(five_legs, "speed")


def test_the_graph_is_the_same_bit_for_bit_in_any_batch_size(five_legs) -> None:
    again = opt.transition_graph("reduced", "fuzzy", L2_MISSING, fault_aware=True, batch_size=333)
    for field in ("source", "action", "target", "forward_m", "turn_deg", "reward", "safe"):
        assert np.array_equal(getattr(again, field), getattr(five_legs, field)), field


def test_a_walk_that_agrees_with_its_prediction_ends_the_search_at_once(five_legs) -> None:
    query = opt.SearchQuery(scenario=L2_MISSING, fault_aware=True, repeats=5)
    found = opt.refined_best(five_legs, query, "reward")
    assert found is not None and found.rounds == 1 and found.agrees
    agreement = query.search.agreement
    assert found.walked.speed_m_s == pytest.approx(found.cycle.speed_m_s, rel=agreement)


def test_one_walk_gives_the_cycles_walk_and_the_outcomes_the_simulator_meets(five_legs) -> None:
    """The walk's summary is walk_sequence's, and each position's outcome is the mean of what
    the simulator measures there, stepped directly, the cycle leaving rest left out."""
    from hexagait.sim.simulator import TransitionSimulator

    cycle = best_cycle(five_legs, "reward")
    walked, outcomes = opt.walk_and_outcomes(cycle, "fuzzy", L2_MISSING, repeats=3)
    assert walked == opt.walk_sequence(cycle.actions, cycle.states[0], L2_MISSING, repeats=3)
    simulator = TransitionSimulator(1, None, L2_MISSING)
    simulator.reset(np.array([0]), np.array([cycle.states[0]]))
    met = [[simulator.step(np.array([a])) for a in cycle.actions] for _ in range(3)]
    simulator.close()
    for i in range(len(cycle.states)):
        forward_m = [float(m[i].forward[0]) for m in met[1:]]
        assert outcomes["forward_m"][i] == np.mean(forward_m)  # bit for bit
        assert outcomes["target"][i] in [int(m[i].sensed_state[0]) for m in met[1:]]


def test_the_searches_of_every_weight_walk_a_cycle_once(five_legs) -> None:
    query = opt.SearchQuery(scenario=L2_MISSING, fault_aware=True, repeats=3)
    walks = opt.CycleWalks(query)
    cycle = best_cycle(five_legs, "reward")
    first = walks(cycle)
    assert walks.transitions == 3 * len(cycle.states)
    assert walks(cycle) is first and walks.transitions == 3 * len(cycle.states)
    with pytest.raises(ValueError, match="same query"):
        opt.refined_best(five_legs, opt.SearchQuery(repeats=3), "reward", walks=walks)


def test_re_measured_edges_take_the_outcomes_the_walk_meets(five_legs) -> None:
    cycle = best_cycle(five_legs, "reward")
    _, outcomes = opt.walk_and_outcomes(cycle, "fuzzy", L2_MISSING, repeats=3)
    assert set(outcomes) == set(opt._OUTCOMES)
    assert all(len(v) == len(cycle.states) for v in outcomes.values())
    graph = opt.remeasured(five_legs, cycle, outcomes)
    for i, (s, a) in enumerate(zip(cycle.states, cycle.actions, strict=True)):
        edge = np.flatnonzero((graph.source == s) & (graph.action == a))[0]
        assert graph.forward_m[edge] == pytest.approx(outcomes["forward_m"][i])
        assert graph.target[edge] == outcomes["target"][i]
    untouched = ~np.isin(
        np.arange(graph.edges),
        [
            np.flatnonzero((five_legs.source == s) & (five_legs.action == a))[0]
            for s, a in zip(cycle.states, cycle.actions, strict=True)
        ],
    )
    np.testing.assert_array_equal(graph.forward_m[untouched], five_legs.forward_m[untouched])


def test_agreement_is_a_tenth_of_the_speed() -> None:
    from hexagait.walk import WalkSummary

    cycle = opt.OptimalCycle("forward", (0,), (0,), (0.040,), (0.0,), (0.0,), (0.0,), 0.4)

    def walked(speed):
        return WalkSummary(
            1, 0, speed, 0, 0, 0, "forward", 0, 0, 0, 0, 0, (), 0, 0, 0, None, 0, None
        )

    assert opt.agrees(cycle, walked(0.095)) and opt.agrees(cycle, walked(0.105))
    assert not opt.agrees(cycle, walked(0.085)) and not opt.agrees(cycle, walked(0.12))


def _hand_graph(edges: list[tuple[int, int, float, float]]) -> opt.TransitionGraph:
    """Edges (state, next state, forward m, turn deg), each commanded as its next state."""
    source, target, forward, turn = (np.array(c) for c in zip(*edges, strict=True))
    zeros = np.zeros(len(edges))
    return opt.TransitionGraph(
        source,
        target,
        target,
        forward,
        turn,
        zeros,
        zeros,
        np.ones(len(edges), bool),
        np.unique(source),
    )


def test_the_straight_search_finds_the_fastest_cycle_that_does_not_turn() -> None:
    turning = [
        (1, 2, 0.040, +1.0), (2, 1, 0.040, +1.0),  # fastest, turns left
        (4, 5, 0.035, -0.8), (5, 4, 0.035, -0.8),  # turns right, less
    ]  # fmt: skip
    alternating = [(7, 8, 0.030, +0.5), (8, 7, 0.030, -0.5)]  # straight over the cycle
    steady = [(9, 9, 0.032, 0.0)]  # straight at every step, and faster
    graph = _hand_graph(turning + alternating + steady)
    assert best_cycle(graph, "forward").states == (1, 2)
    # Neither straight cycle lies on the hull of turn against progress (the left and
    # right turners' mix is faster at zero turn): the per-step price finds them.
    ranked = opt.ranked_cycles(graph, "straight")
    assert ranked[0].states == (9,)
    assert all(abs(c.mean_turn_deg) > facts.STRAIGHT_TURN_DEG for c in ranked[1:])
    assert best_cycle(_hand_graph(turning + alternating), "straight").states == (7, 8)
    # With no straight cycle, the least turning comes first.
    assert best_cycle(_hand_graph(turning), "straight").states == (4, 5)


def test_the_straight_search_finds_at_fewer_prices_the_cycles_of_every_price() -> None:
    """A cycle best at two prices of turn is best at every price between (the best mean is
    convex in the price), so the search solves only where a range's ends differ: the
    same cycles, price for price, as solving at each."""
    rng = np.random.default_rng(7)
    prices = opt.SearchSettings().turn_prices_m_per_deg
    signed = np.concatenate([-prices[::-1], [0.0], prices])
    solved_at_fewer = 0
    for _ in range(20):
        pairs = np.unique(rng.integers(0, 12, size=(60, 2)), axis=0)  # one outcome a pair
        edges = [
            (int(a), int(b), float(rng.uniform(-0.01, 0.04)), float(rng.normal(0.0, 3.0)))
            for a, b in pairs
        ]
        graph = _hand_graph(edges)
        for turn_deg, at in ((graph.turn_deg, signed), (np.abs(graph.turn_deg), prices)):
            solved = []

            def best_at(price, graph=graph, turn_deg=turn_deg, solved=solved):
                solved.append(price)
                values = graph.forward_m - price * turn_deg
                return opt._heaviest_cycle(graph, values, "straight", np.inf, 0.4)

            every = [best_at(price) for price in at]
            solved.clear()
            assert opt._along_prices(best_at, at) == every
            solved_at_fewer += len(solved) < len(at)
    assert solved_at_fewer >= 20  # mostly fewer Karps than prices


def test_the_straight_search_goes_on_past_an_agreeing_walk_slower_than_one_before(
    monkeypatch,
) -> None:
    """A straight walk that agrees with its prediction does not end the search where a
    walk before it was straight and faster; the fastest straight walk is kept."""
    from hexagait.walk import WalkSummary

    transition_s = opt.SimConfig().transition_s
    # Two straight self-loops: A predicted fastest, B next.
    graph = _hand_graph([(1, 1, 0.040 * transition_s, 0.0), (2, 2, 0.032 * transition_s, 0.0)])
    walks_m_s = {1: 0.031, 2: 0.029}  # A disagrees (walks 0.031), B agrees (0.029)
    walked = []

    def walk_and_outcomes(cycle, *args):
        walked.append(cycle.states)
        speed = walks_m_s[cycle.states[0]]
        summary = WalkSummary(
            100, speed * 100 * transition_s, speed, 0.0, 0.0, 0.0, "forward",
            0, 0, 0, 0, 0, cycle.states, 0, 0, 0, None, 0, None,
        )  # fmt: skip
        return summary, {
            "target": np.array(cycle.states),
            "forward_m": np.array([speed * transition_s]),
            **{k: np.zeros(1) for k in ("turn_deg", "tilt_deg", "reward")},
            "safe": np.ones(1, bool),
        }

    monkeypatch.setattr(opt, "walk_and_outcomes", walk_and_outcomes)
    query = opt.SearchQuery()
    b = best_cycle(_hand_graph([(2, 2, 0.032 * transition_s, 0.0)]), "straight")
    assert opt.agrees(b, walk_and_outcomes(b)[0])  # B's walk alone would end the search
    walked.clear()
    found = opt.refined_best(graph, query, "straight")
    assert walked == [(1,), (2,)]
    assert found.cycle.states == (1,) and found.walked.speed_m_s == 0.031
    assert not found.agrees and found.rounds == 2
    # The other weights end at the first walk that agrees, as before.
    walked.clear()
    walks_m_s[1] = 0.039
    assert opt.refined_best(graph, query, "forward").cycle.states == (1,) and walked == [(1,)]
    # Searches that share the robot's walks walk each cycle once between them.
    walked.clear()
    walks = opt.CycleWalks(query)
    for weight in ("forward", "reward", "straight"):
        assert opt.refined_best(graph, query, weight, walks=walks).cycle.states == (1,)
    assert walked == [(1,)] and walks.transitions == query.repeats * 1
