"""Exploration levers on the full space's outcomes as a model: how soon the learner finds a
sliding gait, and why neighbour optimism helps.

The full space's transition graph (every one of its 531,441 pairs simulated
once from rest, as ``hexagait optimum --space full`` does; about 10 minutes on
two cores, cached in ``--graph``) stands in for the robot: each pair's outcome
is its sensed next state and reward from rest, a pair that fell ends the
episode. The real ``QAgent`` learns on it with the default preset's levers
(64 robots, reset to s0 every 40 transitions), so a run takes seconds, not
minutes, and levers can be compared over seeds. It prints

- how good transitions cluster: of the one-leg neighbours of a pair earning
  ``GOOD`` or more, the share that earn as much, against all pairs;
- for each lever, the first iteration at which the greedy gait from s0 earns
  ``GOOD`` a transition over a cycle, on each seed (``-``: not in 150,000).

    python bench/exploration.py [--graph full-graph.npz] [--seeds 6]

``--iterations``, and ``--space`` with ``--fault`` (the graph of another space, or of
a broken robot's fewer states, built into a ``--graph`` not there yet), make a
shorter run.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from hexagait.analysis.optimum import transition_graph
from hexagait.learning.agent import EpsilonSchedule, QAgent, one_leg_neighbours
from hexagait.learning.spaces import action_mask
from hexagait.scenario import Scenario
from hexagait.states import N_STATES

GOOD = 0.23
"""A transition's reward that a cycle at 0.9 of the full space's best (0.2555) needs."""
ITERATIONS = 150_000
ROBOTS, HORIZON = 64, 40


class RankedAgent(QAgent):
    """Neighbour optimism's ranking without its raise: among equally valued actions, those
    next to a good pair first (the bench's second lever, not hexagait's)."""

    def greedy(self, states: np.ndarray, rng: np.random.Generator | None = None) -> np.ndarray:
        rng = rng or self.rng
        rows = self.q[np.asarray(states)]
        mean = self.model_reward_sum / np.maximum(self.model_count, 1)
        good = (self.model_count > 0) & (mean > self.good_reward)
        near = good[np.asarray(states)][:, one_leg_neighbours()].any(axis=2)
        best = rows == rows.max(axis=1, keepdims=True)
        return np.where(best, near + rng.random(rows.shape), -1.0).argmax(axis=1)


def outcomes(
    path: Path, space: str = "full", faults: list[str] | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Reward, next state and episode end of every pair (729 x 729), simulated once."""
    if not path.is_file():
        graph = transition_graph(space, scenario=Scenario.build(faults or None))
        arrays = {k: getattr(graph, k) for k in ("source", "action", "target", "reward", "safe")}
        np.savez(path, **arrays)
    g = np.load(path)
    reward = np.full((N_STATES, N_STATES), np.nan)
    target = np.zeros((N_STATES, N_STATES), dtype=np.int64)
    ends = np.zeros((N_STATES, N_STATES), dtype=bool)
    reward[g["source"], g["action"]] = g["reward"]
    target[g["source"], g["action"]] = g["target"]
    ends[g["source"], g["action"]] = ~g["safe"] & (g["source"] != 0)  # s0 always touches
    return reward, target, ends


def clustering(reward: np.ndarray) -> str:
    """The share of a good pair's neighbours that are good, by target and by start."""
    good = reward >= GOOD
    near = one_leg_neighbours()
    starts, actions = np.nonzero(good)
    by_target = good[starts[:, None], near[actions]].mean()
    by_start = good[near[starts], actions[:, None]].mean()
    return (
        f"{good.sum():,} pairs earn {GOOD} or more from rest, on {good.any(axis=1).sum()} "
        f"start states; of their one-leg neighbours {by_target:.0%} (target) and "
        f"{by_start:.0%} (start) earn as much, of all pairs {good.mean():.1%}"
    )


def cycle_reward(agent: QAgent, reward: np.ndarray, target: np.ndarray) -> float:
    """Mean reward over the second half of the greedy walk of 60 transitions from s0."""
    policy: dict[int, int] = {}
    rng = np.random.Generator(np.random.PCG64(0))
    state, met = 0, []
    for step in range(60):
        if state not in policy:
            policy[state] = int(agent.greedy(np.array([state]), rng)[0])
        if step >= 30:
            met.append(reward[state, policy[state]])
        state = int(target[state, policy[state]])
    return float(np.mean(met))


def first_good(
    make: type[QAgent],
    seed: int,
    optimism: float,
    model: tuple[np.ndarray, ...],
    iterations: int = ITERATIONS,
    space: str = "full",
) -> int | None:
    """The first evaluation (every 2,048 iterations) whose greedy cycle earns ``GOOD``."""
    reward, target, ends = model
    agent = make(
        action_mask(space),
        alpha=0.5,
        gamma=0.9,
        epsilon=EpsilonSchedule(0.2, 0.0, 20_000),
        seed=seed,
        initial_q=2.0,
        mirror=True,
        planning_sweeps=1,
        neighbour_optimism=optimism,
    )
    states, steps = np.zeros(ROBOTS, dtype=np.int64), np.zeros(ROBOTS, dtype=np.int64)
    while agent.iteration < iterations:
        actions = agent.select(states)
        reached, done = target[states, actions], ends[states, actions]
        agent.update(states, actions, reward[states, actions], reached, done)
        steps += 1
        restart = done | (steps >= HORIZON)
        states = np.where(restart, 0, reached)
        steps[restart] = 0
        if agent.iteration % 2048 < ROBOTS and cycle_reward(agent, reward, target) >= GOOD:
            return agent.iteration
    return None


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--graph", type=Path, default=Path("full-graph.npz"))
    parser.add_argument("--seeds", type=int, default=6)
    parser.add_argument("--iterations", type=int, default=ITERATIONS, help="a seed's budget")
    parser.add_argument("--space", default="full", help="the space learned (and its graph)")
    parser.add_argument(
        "--fault", action="append", default=[], help="LEG:KIND of the graph's robot"
    )
    args = parser.parse_args()
    model = outcomes(args.graph, args.space, args.fault)
    print(clustering(model[0]))
    levers = {
        "default levers": (QAgent, 0.0),
        "untried neighbours of good pairs tried first": (RankedAgent, 0.0),
        "neighbour optimism 0.5 (raised to 2.5)": (QAgent, 0.5),
    }
    for name, (make, optimism) in levers.items():
        found = [
            first_good(make, seed, optimism, model, args.iterations, args.space)
            for seed in range(args.seeds)
        ]
        reached = [f"{f:,}" if f is not None else "-" for f in found]
        print(f"{name}: {sum(f is not None for f in found)} of {args.seeds}: {', '.join(reached)}")


if __name__ == "__main__":
    main()
