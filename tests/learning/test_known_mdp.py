"""Each learner option against a three-state MDP whose optimum is computed exactly.

States 0, 1 and 2 of the 729, actions the same three target states, the next
state the target: Q*(s, a) = r(s, a) + gamma max Q*(a, .), solved by value
iteration. Transitions are fed straight to the agent (no physics).
"""

import numpy as np
import pytest

from hexagait.learning.agent import KalmanSettings, QAgent
from hexagait.states import N_STATES

GAMMA = 0.9
REWARD = np.array([[0.0, 1.0, -1.0], [0.5, -0.5, 1.0], [1.0, 0.0, 0.2]])  # r(s, a)


def optimum() -> np.ndarray:
    q = np.zeros((3, 3))
    for _ in range(2000):
        q = REWARD + GAMMA * q.max(axis=1)[None, :]
    return q


def mask() -> np.ndarray:
    allowed = np.zeros((N_STATES, N_STATES), dtype=bool)
    allowed[:, :3] = True
    return allowed


def learn(agent: QAgent, steps: int, noise: float = 0.0, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    for _ in range(steps):
        s = rng.integers(0, 3, 8)
        a = rng.integers(0, 3, 8)  # every pair tried: the optimum is reachable
        r = REWARD[s, a] + noise * rng.standard_normal(8)
        agent.update(s, a, r, a, np.zeros(8, dtype=bool))
    return agent.q[:3, :3]


@pytest.mark.parametrize(
    "options",
    [
        {"alpha": 0.5},
        {"alpha": 0.5, "planning_sweeps": 1},
        {"alpha": 0.5, "initial_q": 2.0},
        {"alpha": 0.5, "initial_q": 2.0, "planning_sweeps": 1, "neighbour_optimism": 0.5},
        {"kalman": KalmanSettings()},
        {"kalman": KalmanSettings(), "planning_sweeps": 1},
    ],
    ids=["eq4", "dyna", "optimistic", "neighbours", "kalman", "kalman+dyna"],
)
def test_every_learner_reaches_the_exact_optimum(options):
    q = learn(QAgent(mask(), gamma=GAMMA, **options), 3000)
    np.testing.assert_allclose(q, optimum(), atol=0.05)
    assert np.array_equal(q.argmax(axis=1), optimum().argmax(axis=1))


def test_the_kalman_filter_averages_noisy_outcomes_better_than_a_fixed_alpha():
    noisy = 0.5
    plain = learn(QAgent(mask(), alpha=0.5, gamma=GAMMA), 3000, noisy)
    kalman = learn(QAgent(mask(), gamma=GAMMA, kalman=KalmanSettings()), 3000, noisy)
    plain_error = np.abs(plain - optimum()).mean()
    kalman_error = np.abs(kalman - optimum()).mean()
    assert kalman_error < 0.5 * plain_error
    assert np.array_equal(kalman.argmax(axis=1), optimum().argmax(axis=1))


def test_the_kalman_step_by_hand():
    settings = KalmanSettings(noise_var=1.0, drift_var=0.01, prior_var=10.0)
    # predicted 10.01, gain 10.01 / 11.01 = 0.909173..., Q 0 -> 0.909173, P -> 0.909173
    value, variance = settings.step(0.0, 10.0, 1.0)
    assert value == pytest.approx(10.01 / 11.01)
    assert variance == pytest.approx(10.01 / 11.01)  # (1 - K) * 10.01 = 10.01 / 11.01
    # Second outcome 0: predicted 0.909173 + 0.01 = 0.919173, gain 0.919173 / 1.919173
    # = 0.478942, Q 0.909173 * (1 - 0.478942) = 0.473732, P (1 - 0.478942) * 0.919173
    value, variance = settings.step(value, variance, 0.0)
    assert value == pytest.approx(0.473732, abs=1e-6)
    assert variance == pytest.approx(0.478942, abs=1e-6)
    # The gain settles where drift and noise balance: x^2 - q x - q = 0, K = x / (x + 1).
    for _ in range(500):
        value, variance = settings.step(value, variance, 0.0)
    x = (0.01 + np.sqrt(0.01**2 + 4 * 0.01)) / 2
    assert (variance + 0.01) / (variance + 1.01) == pytest.approx(x / (x + 1.0))
    assert x / (x + 1.0) == pytest.approx(0.0951, abs=1e-4)


def test_a_pair_twice_in_a_batch_is_filtered_twice_in_order():
    agent = QAgent(mask(), gamma=GAMMA, kalman=KalmanSettings())
    agent.update(
        np.array([0, 0]),
        np.array([1, 1]),
        np.array([1.0, 0.0]),
        np.array([1, 1]),
        np.zeros(2, bool),
    )
    settings = KalmanSettings()
    bootstrap = GAMMA * 0.0  # Q(1, .) before the batch
    value, variance = settings.step(0.0, settings.prior_var, 1.0 + bootstrap)
    value, variance = settings.step(value, variance, 0.0 + bootstrap)
    assert agent.q[0, 1] == pytest.approx(value)
    assert agent.variance[0, 1] == pytest.approx(variance)


def test_a_kalman_checkpoint_holds_the_variances_and_a_plain_one_does_not():
    plain = QAgent(mask())
    assert "q_variance" not in plain.state_arrays()
    agent = QAgent(mask(), kalman=KalmanSettings())
    learn(agent, 10)
    restored = QAgent(mask(), kalman=KalmanSettings())
    restored.load_state(agent.state_arrays())
    np.testing.assert_array_equal(restored.variance, agent.variance)
