"""The tabular Q-learning agent of the paper, batched over robots, with optional planning.

Q is a 729 x 729 table. After each transition (s, a, R, s') — s' the *sensed*
next state, not the commanded one — the paper's Eq. 4:

    Q(s, a) <- alpha * [R + gamma * max_a' Q(s', a')] + (1 - alpha) * Q(s, a)

with no bootstrap when the transition ended the episode (a fall, diverged
physics). The max runs over the allowed actions of s' only (the space's mask).

Batches: the N robots of a vector-env step (and, with ``mirror``, their mirror
images after them) are applied synchronously, as in batched Q-learning: every
target bootstraps from the table as it was before the batch. Robots that
update the same pair apply Eq. 4 to it one after another in robot order, so
the result is well defined and deterministic.

Optional levers, all off in the ``paper`` preset:

- ``mirror``: the robot is left-right symmetric, so each transition also
  teaches its mirror image (legs L1-L3 swapped with R1-R3; the reward's
  inputs are mirror-invariant).
- ``planning_sweeps``: Dyna-Q. A model keeps, per visited pair, the mean
  reward and the last sensed next state; each step then applies Eq. 4 to every
  modelled pair at once, this many times (alpha 1: the model is the estimate).
- ``initial_q``: optimistic initial values make the greedy policy try every
  allowed action of the states it visits.
- ``neighbour_optimism``: exploration that follows what has been found. A pair
  is *good* once its mean reward exceeds ``(1 - gamma) * initial_q``, the
  reward a cycle needs to be worth more than an untried pair. Each untried
  pair next to a good one (a start or a target state one leg away) has its
  value raised to ``initial_q + neighbour_optimism``, so the greedy policy
  tries it before the untried pairs elsewhere and before the good pairs it
  knows. Good transitions cluster: in the full space 42% of the one-leg
  neighbours of a pair rewarded 0.23 or more are as good, against 0.8% of
  all pairs (docs/results.md). Never lowered again: a raised pair keeps
  its value until it is tried.
- ``kalman``: Kalman-filtered Q-learning (the paper's reference [5]; Kalman
  temporal differences with a diagonal covariance, which for a table is one
  scalar filter a pair). Each Q(s, a) carries a variance P: a step first
  adds the drift variance (values move as the policy learns), then takes the
  target as a measurement of Q(s, a) with the noise variance,
  ``K = P / (P + noise)``, ``Q += K (target - Q)``, ``P = (1 - K) P``. A
  pair's first outcomes are thus averaged (K about 1, 1/2, 1/3, ... from a
  large prior) instead of trusting the last one, and its gain settles where
  drift and noise balance (0.095 with the defaults, near the paper's alpha of
  0.1), in place of Eq. 4's fixed alpha.
"""

from __future__ import annotations

import functools
import json
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from hexagait.checkpoint import check_arrays
from hexagait.facts import IMPRINT_MARGIN
from hexagait.learning.spaces import action_mask
from hexagait.robot.legs import N_LEGS
from hexagait.states import DIGIT_WEIGHTS, N_STATES, state_legs_table

if TYPE_CHECKING:
    from hexagait.learning.config import TrainConfig


@functools.cache
def mirror_states() -> np.ndarray:
    """Index of each state's left-right mirror image, shape (729,)."""
    legs = state_legs_table()
    half = N_LEGS // 2
    mirrored = np.concatenate([legs[:, half:], legs[:, :half]], axis=1)
    out = (mirrored.astype(np.int64) @ DIGIT_WEIGHTS).astype(np.int64)
    out.setflags(write=False)
    return out


@functools.cache
def one_leg_neighbours() -> np.ndarray:
    """The 12 states one leg's state away from each state, shape (729, 12)."""
    legs = state_legs_table().astype(np.int64)
    out = np.empty((N_STATES, N_LEGS * 2), dtype=np.int64)
    for k, (leg, shift) in enumerate((leg, shift) for leg in range(N_LEGS) for shift in (1, 2)):
        changed = legs.copy()
        changed[:, leg] = (changed[:, leg] + shift) % 3
        out[:, k] = changed @ DIGIT_WEIGHTS
    out.setflags(write=False)
    return out


@dataclass(frozen=True)
class KalmanSettings:
    """Variances of the per-pair Kalman filter (``kalman``, module docstring)."""

    noise_var: float = 1.0
    """Of a target as a measurement of Q(s, a): rewards are in [-1, 1]."""
    drift_var: float = 0.01
    """Added a step: how far a pair's true value may move between its updates."""
    prior_var: float = 10.0
    """Of a pair never updated (values span about 1 / (1 - gamma))."""

    def __post_init__(self) -> None:
        for name in ("noise_var", "drift_var", "prior_var"):
            if not getattr(self, name) > 0:
                raise ValueError(f"kalman {name} must be positive, got {getattr(self, name)}")

    def step(self, value: float, variance: float, target: float) -> tuple[float, float]:
        """One filter step of a pair: its new value and variance."""
        predicted = variance + self.drift_var
        gain = predicted / (predicted + self.noise_var)
        return value + gain * (target - value), (1.0 - gain) * predicted


@dataclass
class EpsilonSchedule:
    """Exploration rate: ``start`` decaying linearly to ``end`` over ``decay_iterations``.

    With ``decay_iterations`` 0 it stays at ``start`` (the paper's constant 0.2).
    """

    start: float = 0.2
    end: float = 0.2
    decay_iterations: int = 0

    def __post_init__(self) -> None:
        for name in ("start", "end"):
            value = getattr(self, name)
            if not 0.0 <= value <= 1.0:
                raise ValueError(f"epsilon {name} must be in [0, 1], got {value}")
        if self.decay_iterations < 0:
            raise ValueError(f"epsilon decay must be non-negative, got {self.decay_iterations}")

    def at(self, iteration: int) -> float:
        """Epsilon after ``iteration`` iterations."""
        if self.decay_iterations == 0:
            return self.start
        fraction = min(1.0, iteration / self.decay_iterations)
        return self.start + fraction * (self.end - self.start)


class QAgent:
    """Tabular Q-learning over a masked state-action space.

    Parameters
    ----------
    mask:
        Allowed pairs (729, 729).
    alpha, gamma:
        Learning rate in (0, 1] and discount in [0, 1).
    epsilon:
        Exploration schedule.
    seed:
        Seeds the generator that draws exploration and breaks greedy ties.
    initial_q, mirror, planning_sweeps, neighbour_optimism, kalman:
        Optional levers (module docstring); ``neighbour_optimism`` 0 is off;
        ``kalman`` (None: off) replaces ``alpha`` by each pair's Kalman gain.
    """

    def __init__(
        self,
        mask: np.ndarray,
        alpha: float = 0.1,
        gamma: float = 0.9,
        epsilon: EpsilonSchedule | None = None,
        seed: int = 0,
        initial_q: float = 0.0,
        mirror: bool = False,
        planning_sweeps: int = 0,
        kalman: KalmanSettings | None = None,
        neighbour_optimism: float = 0.0,
    ) -> None:
        if not 0.0 < alpha <= 1.0:
            raise ValueError(f"alpha must be in (0, 1], got {alpha}")
        if not 0.0 <= gamma < 1.0:
            raise ValueError(f"gamma must be in [0, 1), got {gamma}")
        if planning_sweeps < 0:
            raise ValueError(f"planning sweeps must be non-negative, got {planning_sweeps}")
        if not neighbour_optimism >= 0.0:
            raise ValueError(f"neighbour optimism must be non-negative, got {neighbour_optimism}")
        if mask.shape != (N_STATES, N_STATES) or not mask.any(axis=1).all():
            raise ValueError("the mask must be 729 x 729 with an allowed action in every state")
        self.mask = np.ascontiguousarray(mask, dtype=bool)
        self.alpha, self.gamma = alpha, gamma
        self.epsilon = epsilon or EpsilonSchedule()
        self.initial_q = initial_q
        self.mirror, self.planning_sweeps = mirror, planning_sweeps
        self.neighbour_optimism = neighbour_optimism
        self.q = np.where(self.mask, initial_q, -np.inf)
        self.kalman = kalman
        # Kalman: each pair's variance (only then: a plain run's checkpoint is unchanged).
        self.variance = None if kalman is None else np.full((N_STATES, N_STATES), kalman.prior_var)
        self.visits = np.zeros((N_STATES, N_STATES), dtype=np.int64)
        self.iteration = 0
        self.rng = np.random.Generator(np.random.PCG64(seed))
        # Dyna-Q model: reward sums and counts, last sensed next state, last terminal flag.
        self.model_reward_sum = np.zeros((N_STATES, N_STATES))
        self.model_count = np.zeros((N_STATES, N_STATES), dtype=np.int64)
        self.model_next = np.full((N_STATES, N_STATES), -1, dtype=np.int16)
        self.model_terminal = np.zeros((N_STATES, N_STATES), dtype=bool)
        # Modelled pairs in first-visit order (a sweep updates them all at once: order is moot).
        self._modelled = np.zeros((N_STATES * N_STATES, 2), dtype=np.int64)
        self._n_modelled = 0

    # Action selection ---------------------------------------------------------

    def greedy(self, states: np.ndarray, rng: np.random.Generator | None = None) -> np.ndarray:
        """Greedy actions of ``states`` (N,), ties among the best broken at random by ``rng``."""
        rng = rng or self.rng
        rows = self.q[np.asarray(states)]
        best = rows == rows.max(axis=1, keepdims=True)
        keys = np.where(best, rng.random(rows.shape), -1.0)
        return keys.argmax(axis=1)

    def select(self, states: np.ndarray) -> np.ndarray:
        """Epsilon-greedy actions of ``states`` (N,) over the allowed ones."""
        states = np.asarray(states)
        explore = self.rng.random(len(states)) < self.epsilon.at(self.iteration)
        keys = np.where(self.mask[states], self.rng.random((len(states), N_STATES)), -1.0)
        random_actions = keys.argmax(axis=1)
        return np.where(explore, random_actions, self.greedy(states))

    # Learning -----------------------------------------------------------------

    def state_values(self) -> np.ndarray:
        """max_a Q(s, a) over allowed actions, shape (729,)."""
        return self.q.max(axis=1)

    def update(
        self,
        states: np.ndarray,
        actions: np.ndarray,
        rewards: np.ndarray,
        next_states: np.ndarray,
        terminal: np.ndarray,
    ) -> float:
        """Apply Eq. 4 to a batch of transitions (module docstring); return the largest |change|."""
        s, a, n, r, done = self._batch(states, actions, rewards, next_states, terminal)
        # Every target bootstraps from the table as it was before the batch.
        targets = r + np.where(done, 0.0, self.gamma * self.q[n].max(axis=1))
        old = self.q[s, a]
        flat = s * N_STATES + a
        unique, first, counts = np.unique(flat, return_index=True, return_counts=True)
        before = None if self.variance is None else self.variance[s, a].copy()
        if before is None:
            self.q[s, a] = self.alpha * targets + (1.0 - self.alpha) * old  # Eq. 4
        else:
            self._kalman_update(s, a, old, before, targets)
        for pair in unique[counts > 1]:  # the same pair twice: one after another, in order
            first_seen = np.flatnonzero(flat == pair)[0]
            self._sequential(
                pair,
                old[first_seen],
                None if before is None else float(before[first_seen]),
                targets[flat == pair],
            )
        largest = float(np.abs(self.q[s, a] - old).max(initial=0.0))
        self._record(s, a, n, r, done, flat, first)
        if self.neighbour_optimism:
            self._raise_neighbours(s[first], a[first])
        self.iteration += len(states)
        if self.planning_sweeps:
            largest = max(largest, self.plan(self.planning_sweeps))
        return largest

    def _batch(
        self,
        states: np.ndarray,
        actions: np.ndarray,
        rewards: np.ndarray,
        next_states: np.ndarray,
        terminal: np.ndarray,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The batch's transitions as arrays ``(s, a, s', R, terminal)``, with ``mirror``
        their mirror images after them, less the pairs outside the space (a mirrored
        pair may fall outside it)."""
        s, a, n = np.asarray(states), np.asarray(actions), np.asarray(next_states)
        r, done = np.asarray(rewards, dtype=float), np.asarray(terminal, dtype=bool)
        if self.mirror:
            mirror = mirror_states()
            s, a, n = (
                np.concatenate([s, mirror[s]]),
                np.concatenate([a, mirror[a]]),
                np.concatenate([n, mirror[n]]),
            )
            r, done = np.concatenate([r, r]), np.concatenate([done, done])
        allowed = self.mask[s, a]
        return s[allowed], a[allowed], n[allowed], r[allowed], done[allowed]

    def _record(
        self,
        s: np.ndarray,
        a: np.ndarray,
        n: np.ndarray,
        r: np.ndarray,
        done: np.ndarray,
        flat: np.ndarray,
        first: np.ndarray,
    ) -> None:
        """Count the batch's visits and keep its outcomes in the Dyna-Q model: reward sums
        and counts, and each pair's last sensed next state and terminal flag.

        ``flat`` is each transition's pair as ``s * 729 + a``, ``first`` the
        index of each distinct pair's first transition: pairs modelled for the
        first time join the modelled pairs in that order.
        """
        fresh = first[self.model_count[s[first], a[first]] == 0]
        fresh.sort()
        count = len(fresh)
        self._modelled[self._n_modelled : self._n_modelled + count] = np.stack(
            [s[fresh], a[fresh]], axis=1
        )
        self._n_modelled += count
        np.add.at(self.visits, (s, a), 1)
        np.add.at(self.model_reward_sum, (s, a), r)
        np.add.at(self.model_count, (s, a), 1)
        last = len(flat) - 1 - np.unique(flat[::-1], return_index=True)[1]  # each pair's last
        self.model_next[s[last], a[last]] = n[last]
        self.model_terminal[s[last], a[last]] = done[last]

    @property
    def good_reward(self) -> float:
        """The mean reward above which a pair is good: what a cycle needs a transition to be
        worth more than an untried pair, ``(1 - gamma) * initial_q``."""
        return (1.0 - self.gamma) * self.initial_q

    def _raise_neighbours(self, s: np.ndarray, a: np.ndarray) -> None:
        """Raise the untried neighbours of the good pairs among (s, a) (``neighbour_optimism``)."""
        mean = self.model_reward_sum[s, a] / self.model_count[s, a]
        good = mean > self.good_reward
        if not good.any():
            return
        near = one_leg_neighbours()
        s, a = s[good], a[good]
        width = near.shape[1]
        rows = np.concatenate([np.repeat(s, width), near[s].ravel()])
        columns = np.concatenate([near[a].ravel(), np.repeat(a, width)])
        untried = self.mask[rows, columns] & (self.model_count[rows, columns] == 0)
        rows, columns = rows[untried], columns[untried]
        raised = self.initial_q + self.neighbour_optimism
        self.q[rows, columns] = np.maximum(self.q[rows, columns], raised)

    def _kalman_update(
        self, s: np.ndarray, a: np.ndarray, old: np.ndarray, before: np.ndarray, targets: np.ndarray
    ) -> None:
        """One Kalman step of each pair (a pair twice in a batch: see :meth:`_sequential`)."""
        assert self.kalman is not None and self.variance is not None
        predicted = before + self.kalman.drift_var
        gain = predicted / (predicted + self.kalman.noise_var)
        self.q[s, a] = old + gain * (targets - old)
        self.variance[s, a] = (1.0 - gain) * predicted

    def _sequential(
        self, pair: int, value: float, variance: float | None, targets: np.ndarray
    ) -> None:
        """A pair updated more than once in a batch: one update after another, in order,
        from its value (and variance) before the batch."""
        s, a = pair // N_STATES, pair % N_STATES
        if variance is None:
            for target in targets:
                value = self.alpha * target + (1.0 - self.alpha) * value
        else:
            assert self.kalman is not None and self.variance is not None
            for target in targets:
                value, variance = self.kalman.step(value, variance, float(target))
            self.variance[s, a] = variance
        self.q[s, a] = value

    def plan(self, sweeps: int) -> float:
        """Dyna-Q sweeps of Eq. 4 (alpha 1) over every modelled pair; return the largest change."""
        if not self._n_modelled:
            return 0.0
        s, a = self._modelled[: self._n_modelled].T
        reward = self.model_reward_sum[s, a] / self.model_count[s, a]
        nxt = self.model_next[s, a].astype(np.int64)
        live = ~self.model_terminal[s, a]
        largest = 0.0
        for _ in range(sweeps):
            target = reward + np.where(live, self.gamma * self.state_values()[nxt], 0.0)
            largest = max(largest, float(np.abs(target - self.q[s, a]).max()))
            self.q[s, a] = target
        return largest

    def imprint(self, policy: Mapping[int, int]) -> None:
        """Make ``policy`` (state -> action) the greedy choice in its states.

        Each chosen pair's value is raised above its state's best by
        ``IMPRINT_MARGIN``: a plan the learner adopts in place of what its
        values chose (``hexagait.analysis.planner``). Its values there stop
        being estimates of return; elsewhere they are unchanged.
        """
        for state, action in policy.items():
            if not self.mask[state, action]:
                raise ValueError(f"state {state} -> {action} is not in this agent's space")
            self.q[state, action] = self.q[state].max() + IMPRINT_MARGIN

    def start_from(self, q: np.ndarray, source: str = "the given table") -> None:
        """Take another agent's values as this one's starting values: each pair of this
        agent's space gets the other's (0 where the other's space left it out), pairs
        outside this space stay at minus infinity. A curriculum step (``warm_start``)
        and the gait library's symmetries start a run this way."""
        if q.shape != self.q.shape:
            raise ValueError(f"{source}: a Q table of shape {q.shape}, not {self.q.shape}")
        self.q[:] = np.where(self.mask, np.where(np.isfinite(q), q, 0.0), -np.inf)

    # Checkpoints --------------------------------------------------------------

    def state_arrays(self) -> dict[str, np.ndarray]:
        """Everything that defines the agent's state, for a checkpoint."""
        return {
            "q": self.q,
            "visits": self.visits,
            "mask": self.mask,
            "iteration": np.array(self.iteration),
            "generator_state": np.array(json.dumps(self.rng.bit_generator.state)),
            "model_reward_sum": self.model_reward_sum,
            "model_count": self.model_count,
            "model_next": self.model_next,
            "model_terminal": self.model_terminal,
        } | ({} if self.variance is None else {"q_variance": self.variance})

    def load_state(self, arrays: Mapping[str, np.ndarray], source: str = "checkpoint") -> None:
        """Take the state saved by :meth:`state_arrays`, checking it first.

        A ValueError names what is missing or differs: a shape, an unreadable
        generator state, or a mask that is not this agent's space.
        """
        shapes = {name: value.shape for name, value in self.state_arrays().items()}
        check_arrays(arrays, shapes, source)
        if not np.array_equal(arrays["mask"], self.mask):
            raise ValueError(f"{source}: mask differs from this agent's state-action space")
        q = arrays["q"]
        if not (np.isfinite(q[self.mask]).all() and np.isneginf(q[~self.mask]).all()):
            raise ValueError(
                f"{source}: the Q table holds NaN or infinite values where its space allows a "
                "move (or a value where it allows none): the file is damaged; train it again"
            )
        try:
            generator_state = json.loads(str(arrays["generator_state"]))
        except json.JSONDecodeError:
            raise ValueError(f"{source}: generator_state is not readable") from None
        self.q = arrays["q"].copy()
        self.visits = arrays["visits"].copy()
        self.iteration = int(arrays["iteration"])
        self.rng.bit_generator.state = generator_state
        for name in ("model_reward_sum", "model_count", "model_next", "model_terminal"):
            setattr(self, name, arrays[name].copy())
        if self.variance is not None:
            self.variance = arrays["q_variance"].copy()
        pairs = np.argwhere(self.model_count > 0)
        self._modelled[: len(pairs)] = pairs
        self._n_modelled = len(pairs)


def make_agent(config: TrainConfig) -> QAgent:
    """The agent a training configuration describes.

    ``mirror`` applies only while the scenario's faults keep the robot
    left-right symmetric: with L2 missing, a transition's mirror image would
    teach one the robot cannot make (R2 missing instead).
    """
    return QAgent(
        action_mask(config.space, config.scenario.geometry, config.scenario.command),
        alpha=config.learning.alpha,
        gamma=config.learning.gamma,
        epsilon=EpsilonSchedule(
            config.learning.epsilon_start,
            config.learning.epsilon_end,
            config.learning.epsilon_decay_iterations,
        ),
        seed=config.seed,
        initial_q=config.learning.initial_q,
        mirror=config.learning.mirror and config.scenario.left_right_symmetric,
        planning_sweeps=config.learning.planning_sweeps,
        neighbour_optimism=config.learning.neighbour_optimism,
        kalman=(
            KalmanSettings(
                config.learning.kalman_noise_var,
                config.learning.kalman_drift_var,
                config.learning.kalman_prior_var,
            )
            if config.learning.kalman
            else None
        ),
    )


def greedy_policy(agent: QAgent, seed: int) -> Callable[[int], int]:
    """A deterministic greedy policy: ties broken once per state by a generator of ``seed``."""
    rng = np.random.Generator(np.random.PCG64(seed))
    chosen: dict[int, int] = {}

    def policy(state: int) -> int:
        if state not in chosen:
            chosen[state] = int(agent.greedy(np.array([state]), rng)[0])
        return chosen[state]

    return policy
