import numpy as np
import pytest

from hexagait.learning.agent import EpsilonSchedule, QAgent, mirror_states, one_leg_neighbours
from hexagait.learning.spaces import action_mask
from hexagait.states import N_STATES, parse_state, state_legs_table

FULL = action_mask("full")


def agent(**kw):
    return QAgent(FULL, **{"alpha": 0.5, "gamma": 0.9, **kw})


def test_eq4_update_bootstraps_on_the_sensed_next_state():
    a = agent()
    a.q[7, :] = 0.0
    a.q[7, 3] = 2.0  # max over s' = 7
    change = a.update(
        np.array([1]), np.array([5]), np.array([1.0]), np.array([7]), np.array([False])
    )
    assert a.q[1, 5] == pytest.approx(0.5 * (1.0 + 0.9 * 2.0) + 0.5 * 0.0)
    assert change == pytest.approx(a.q[1, 5])
    assert a.visits[1, 5] == 1 and a.iteration == 1


def test_no_bootstrap_on_a_terminal_transition():
    a = agent()
    a.q[7, 3] = 10.0
    a.update(np.array([1]), np.array([5]), np.array([-1.0]), np.array([7]), np.array([True]))
    assert a.q[1, 5] == pytest.approx(-0.5)


def test_two_robots_on_the_same_pair_apply_in_robot_order():
    a = agent()
    a.update(
        np.array([1, 1]),
        np.array([5, 5]),
        np.array([1.0, 0.0]),
        np.array([0, 0]),
        np.array([True, True]),
    )
    assert a.q[1, 5] == pytest.approx(0.5 * 0.0 + 0.5 * (0.5 * 1.0))
    assert a.visits[1, 5] == 2


def test_max_runs_over_allowed_actions_only():
    mask = np.ones((N_STATES, N_STATES), dtype=bool)
    mask[7, 3] = False
    a = QAgent(mask, alpha=1.0, gamma=0.5)
    a.q[7, 4] = 1.0
    a.update(np.array([1]), np.array([5]), np.array([0.0]), np.array([7]), np.array([False]))
    assert a.q[1, 5] == pytest.approx(0.5)
    assert a.q[7, 3] == -np.inf


def test_selection_respects_the_mask_and_is_seeded():
    mask = action_mask("reduced")
    a = QAgent(mask, epsilon=EpsilonSchedule(1.0, 1.0), seed=3)
    states = np.arange(N_STATES)
    actions = a.select(states)
    assert mask[states, actions].all()
    b = QAgent(mask, epsilon=EpsilonSchedule(1.0, 1.0), seed=3)
    assert np.array_equal(b.select(states), actions)
    c = QAgent(mask, epsilon=EpsilonSchedule(1.0, 1.0), seed=4)
    assert not np.array_equal(c.select(states), actions)


def test_greedy_ties_are_broken_by_the_generator():
    picks = {int(agent(seed=s).greedy(np.array([0]))[0]) for s in range(20)}
    assert len(picks) > 10  # all 729 actions tie at 0


def test_epsilon_schedule():
    schedule = EpsilonSchedule(1.0, 0.0, 100)
    assert schedule.at(0) == 1.0 and schedule.at(50) == 0.5 and schedule.at(1000) == 0.0
    assert EpsilonSchedule().at(10**6) == 0.2
    with pytest.raises(ValueError, match=r"epsilon start must be in \[0, 1\]"):
        EpsilonSchedule(1.5)


def test_mirror_is_an_involution_that_maps_tripods_onto_each_other():
    mirror = mirror_states()
    assert np.array_equal(mirror[mirror], np.arange(N_STATES))
    assert mirror[parse_state("FBFBFB")] == parse_state("BFBFBF")
    assert mirror[0] == 0


def test_mirror_updates_teach_the_mirror_pair():
    a = agent(mirror=True)
    s, act, n = parse_state("FBFBFB"), parse_state("BLBLBL"), parse_state("BLBLBL")
    a.update(np.array([s]), np.array([act]), np.array([0.4]), np.array([n]), np.array([False]))
    mirror = mirror_states()
    assert a.q[mirror[s], mirror[act]] == a.q[s, act] != 0.0


def test_planning_propagates_a_learned_model():
    a = QAgent(FULL, alpha=1.0, gamma=0.5, planning_sweeps=0)
    # A two-state loop with reward 1 each step: the value converges to 1 / (1 - 0.5) = 2.
    a.q[:] = 0.0
    for _ in range(2):
        a.update(
            np.array([1, 2]),
            np.array([2, 1]),
            np.array([1.0, 1.0]),
            np.array([2, 1]),
            np.array([False, False]),
        )
    a.plan(60)
    assert a.q[1, 2] == pytest.approx(2.0, abs=1e-9)


def test_one_leg_neighbours_differ_in_exactly_one_leg_and_are_mutual():
    near = one_leg_neighbours()
    legs = state_legs_table()
    assert near.shape == (N_STATES, 12)
    for state in (0, 364, 728, parse_state("LFBBFB")):
        assert len(set(near[state])) == 12
        assert all(np.count_nonzero(legs[other] != legs[state]) == 1 for other in near[state])
        assert all(state in near[other] for other in near[state])


def step(a: QAgent, source: str, target: str, reward: float) -> None:
    s, t = parse_state(source), parse_state(target)
    a.update(np.array([s]), np.array([t]), np.array([reward]), np.array([t]), np.array([False]))


def test_a_good_pair_raises_its_untried_neighbours_only():
    a = agent(initial_q=2.0, neighbour_optimism=0.5)
    source, target = parse_state("LFBBFB"), parse_state("FBFLBF")
    tried_neighbour = one_leg_neighbours()[target][0]
    a.update(*(np.array([x]) for x in (source, tried_neighbour, -0.4, tried_neighbour, False)))
    before = a.q[source, tried_neighbour]
    step(a, "LFBBFB", "FBFLBF", 0.25)  # good: above (1 - 0.9) * 2.0 = 0.2
    near = one_leg_neighbours()
    for other in near[target][1:]:
        assert a.q[source, other] == (2.5 if FULL[source, other] else -np.inf)
    for other in near[source]:
        assert a.q[other, target] == (2.5 if FULL[other, target] else -np.inf)
    assert a.q[source, tried_neighbour] == before  # tried: its value is learned, not raised
    far = parse_state("BBBBBB")
    assert a.q[source, far] == 2.0 and a.q[far, far] == 2.0


def test_a_pair_below_the_optimism_threshold_raises_nothing():
    a = agent(initial_q=2.0, neighbour_optimism=0.5)
    step(a, "LFBBFB", "FBFLBF", 0.15)
    assert np.all(a.q[FULL & (a.visits == 0)] == 2.0)


def test_bad_parameters_are_refused():
    with pytest.raises(ValueError, match=r"alpha must be in \(0, 1\]"):
        agent(alpha=0.0)
    with pytest.raises(ValueError, match=r"gamma must be in \[0, 1\)"):
        agent(gamma=1.0)
    with pytest.raises(ValueError, match="neighbour optimism must be non-negative"):
        agent(neighbour_optimism=-0.1)
