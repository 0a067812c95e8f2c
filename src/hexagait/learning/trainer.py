"""Training: N robots share one Q table; metrics stream to CSV; checkpoints resume exactly.

Convergence, as this trainer defines it: at every evaluation (``eval_every``
iterations) the greedy policy walks ``eval_transitions`` transitions from s0
in its own simulator; its gait cycle is the loop of sensed states it settles
into. The run has converged when, for ``patience`` evaluations in a row, that
cycle is the same and the Q values of its pairs (each cycle state with its
greedy action) moved by less than ``convergence_tol`` since the evaluation
before. The iteration reported is the first of that streak. (The largest
|dQ| over the whole table is reported too, but a constant exploration rate
keeps giving first updates to never-tried pairs of a 531,441-pair table, so it
does not settle; the values the learned gait stands on do.)
"""

from __future__ import annotations

import csv
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TextIO

import numpy as np

from hexagait.analysis.rollout import gait_cycle, run_policy
from hexagait.env import HexapodGaitVectorEnv
from hexagait.learning.agent import EpsilonSchedule, QAgent
from hexagait.learning.checkpoint import load_checkpoint, save_checkpoint
from hexagait.learning.config import TrainConfig
from hexagait.learning.spaces import action_mask
from hexagait.sim.faults import left_right_symmetric, parse_faults
from hexagait.sim.simulator import TransitionSimulator
from hexagait.states import state_string

METRICS_FIELDS = (
    "iteration",
    "epsilon",
    "mean_reward",
    "falls",
    "max_abs_dq",
    "greedy_speed_m_s",
    "greedy_cycle",
    "explored_pairs",
    "wall_s",
)
CONFIG_FILE, AGENT_FILE, METRICS_FILE = "config.toml", "agent.npz", "metrics.csv"


@dataclass
class Progress:
    """What the trainer reports after each evaluation."""

    iteration: int
    epsilon: float
    mean_reward: float
    greedy_speed_m_s: float
    greedy_cycle: tuple[int, ...]
    converged_at: int | None


@dataclass
class TrainResult:
    """The outcome of a run."""

    iterations: int
    converged_at: int | None
    greedy_cycle: tuple[int, ...]
    greedy_speed_m_s: float
    wall_s: float
    agent: QAgent = field(repr=False)


def make_agent(config: TrainConfig) -> QAgent:
    """The agent a configuration describes.

    ``mirror`` applies only while the faults keep the robot left-right
    symmetric: with L2 missing, a transition's mirror image would teach one
    the robot cannot make (R2 missing instead).
    """
    return QAgent(
        action_mask(config.space),
        alpha=config.alpha,
        gamma=config.gamma,
        epsilon=EpsilonSchedule(
            config.epsilon_start, config.epsilon_end, config.epsilon_decay_iterations
        ),
        seed=config.seed,
        initial_q=config.initial_q,
        mirror=config.mirror and left_right_symmetric(parse_faults(list(config.faults))),
        planning_sweeps=config.planning_sweeps,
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


def cycle_text(cycle: tuple[int, ...]) -> str:
    """A cycle as leg-letter states: ``FBFBFB>BLBLBL>...``."""
    return ">".join(state_string(s) for s in cycle)


class Trainer:
    """One training run in a run directory (``config.toml``, ``agent.npz``, ``metrics.csv``)."""

    def __init__(self, config: TrainConfig, run_dir: str | Path) -> None:
        self.config = config
        self.run_dir = Path(run_dir)
        self.agent = make_agent(config)
        self.env = HexapodGaitVectorEnv(
            num_envs=config.robots,
            reward=config.reward,
            config=config.sim,
            reset_state=0,
            max_episode_steps=config.horizon or None,
            faults=list(config.faults),
        )
        self.evaluator = TransitionSimulator(1, config.sim, faults=list(config.faults))
        self.observations = self.env.reset(seed=config.seed)[0]
        self.streak_cycle: tuple[int, ...] = ()
        self.cycle_values = np.zeros(0)
        self.streak = 0
        self.streak_start = 0
        self.converged_at: int | None = None
        self.last_speed = 0.0
        self.wall_s = 0.0

    # Run directory ------------------------------------------------------------

    @classmethod
    def create(cls, config: TrainConfig, run_dir: str | Path) -> Trainer:
        """Start a new run in ``run_dir`` (created; an existing run there is refused)."""
        run = Path(run_dir)
        if (run / AGENT_FILE).exists() or (run / METRICS_FILE).exists():
            raise ValueError(f"{run} already holds a run; resume it or choose another --out")
        run.mkdir(parents=True, exist_ok=True)
        config.save(run / CONFIG_FILE)
        trainer = cls(config, run)
        with open(run / METRICS_FILE, "w", newline="", encoding="utf-8") as handle:
            csv.writer(handle).writerow(METRICS_FIELDS)
        return trainer

    @classmethod
    def resume(cls, run_dir: str | Path, iterations: int | None = None) -> Trainer:
        """Continue a run from its last checkpoint, exactly as if it had not stopped."""
        run = Path(run_dir)
        config = TrainConfig.load(run / CONFIG_FILE)
        if iterations is not None:
            config = TrainConfig(**{**config.__dict__, "iterations": iterations})
            config.save(run / CONFIG_FILE)
        trainer = cls(config, run)
        arrays = load_checkpoint(run / AGENT_FILE, robots=config.robots)
        if not np.array_equal(arrays["mask"], trainer.agent.mask):
            raise ValueError(f"{run / AGENT_FILE}: mask differs from the {config.space!r} space")
        trainer.agent.restore(arrays)
        sim = trainer.env.simulator
        sim.physics = arrays["robot_physics"].copy()
        sim.commanded = arrays["robot_commanded"].copy()
        sim.sensed = arrays["robot_sensed"].copy()
        trainer.env.episode_steps = arrays["episode_steps"].copy()
        trainer.observations = arrays["observations"].copy()
        trainer.streak_cycle = tuple(int(s) for s in arrays["streak_cycle"])
        trainer.streak, trainer.streak_start = int(arrays["streak"]), int(arrays["streak_start"])
        trainer.cycle_values = arrays["cycle_values"].copy()
        converged = int(arrays["converged_at"])
        trainer.converged_at = None if converged < 0 else converged
        trainer.last_speed = float(arrays["last_speed"])
        trainer._truncate_metrics(trainer.agent.iteration)
        return trainer

    def _truncate_metrics(self, iteration: int) -> None:
        """Drop metrics rows written after the checkpoint (they will be written again)."""
        path = self.run_dir / METRICS_FILE
        with open(path, newline="", encoding="utf-8") as handle:
            rows = list(csv.reader(handle))
        kept = [rows[0], *[r for r in rows[1:] if r and int(r[0]) <= iteration]]
        with open(path, "w", newline="", encoding="utf-8") as handle:
            csv.writer(handle).writerows(kept)

    def checkpoint(self) -> Path:
        """Write ``agent.npz`` atomically: agent, robots and convergence state."""
        sim = self.env.simulator
        arrays = self.agent.arrays()
        arrays.update(
            robot_physics=sim.physics,
            robot_commanded=sim.commanded,
            robot_sensed=sim.sensed,
            episode_steps=self.env.episode_steps,
            observations=self.observations,
            streak_cycle=np.array(self.streak_cycle, dtype=np.int64),
            streak=np.array(self.streak),
            cycle_values=self.cycle_values,
            streak_start=np.array(self.streak_start),
            converged_at=np.array(-1 if self.converged_at is None else self.converged_at),
            last_speed=np.array(self.last_speed),
        )
        return save_checkpoint(self.run_dir / AGENT_FILE, arrays)

    # Learning -----------------------------------------------------------------

    def evaluate_greedy(self) -> tuple[tuple[int, ...], float, np.ndarray]:
        """The greedy policy's gait cycle from s0, its speed over the second half of the walk,
        and the Q values of the cycle's (state, greedy action) pairs."""
        policy = greedy_policy(self.agent, self.config.seed)
        run = run_policy(self.evaluator, policy, self.config.eval_transitions)
        cycle = gait_cycle(run.sensed)
        values = np.array([self.agent.q[s, policy(s)] for s in cycle])
        return cycle, run.speed_m_s(skip=self.config.eval_transitions // 2), values

    def run(self, on_progress: Callable[[Progress], None] | None = None) -> TrainResult:
        """Train until the budget is spent (or convergence, if configured)."""
        config, agent = self.config, self.agent
        rewards: list[float] = []
        falls, largest_dq = 0, 0.0
        started = time.perf_counter() - self.wall_s
        with open(self.run_dir / METRICS_FILE, "a", newline="", encoding="utf-8") as handle:
            metrics = csv.writer(handle)
            while agent.iteration < config.iterations:
                states = self.observations
                actions = agent.select(states)
                observations, reward, terminated, _, info = self.env.step(actions)
                reached = info.get("final_obs", observations)  # s' before any autoreset
                largest_dq = max(
                    largest_dq, agent.update(states, actions, reward, reached, terminated)
                )
                self.observations = observations
                rewards.append(float(reward.mean()))
                falls += int(terminated.sum())
                before = agent.iteration - len(states)
                if agent.iteration // config.eval_every > before // config.eval_every:
                    self._evaluate(metrics, handle, rewards, falls, largest_dq, started)
                    if on_progress is not None:
                        on_progress(
                            Progress(
                                agent.iteration,
                                agent.epsilon.at(agent.iteration),
                                float(np.mean(rewards)),
                                self.last_speed,
                                self.streak_cycle,
                                self.converged_at,
                            )
                        )
                    rewards, falls, largest_dq = [], 0, 0.0
                    if (
                        agent.iteration // config.checkpoint_every
                        > before // config.checkpoint_every
                    ):
                        self.checkpoint()
                    if self.converged_at is not None and config.stop_on_convergence:
                        break
        self.wall_s = time.perf_counter() - started
        self.checkpoint()
        return TrainResult(
            iterations=agent.iteration,
            converged_at=self.converged_at,
            greedy_cycle=self.streak_cycle,
            greedy_speed_m_s=self.last_speed,
            wall_s=self.wall_s,
            agent=agent,
        )

    def _evaluate(
        self,
        metrics: Any,
        handle: TextIO,
        rewards: list[float],
        falls: int,
        largest_dq: float,
        started: float,
    ) -> None:
        cycle, speed, values = self.evaluate_greedy()
        self.last_speed = speed
        same = cycle == self.streak_cycle and len(values) == len(self.cycle_values)
        moved = float(np.abs(values - self.cycle_values).max()) if same and cycle else np.inf
        self.cycle_values = values
        steady = bool(cycle) and moved < self.config.convergence_tol
        if steady and self.streak > 0 and cycle == self.streak_cycle:
            self.streak += 1
        elif steady:
            self.streak, self.streak_start = 1, self.agent.iteration
        else:
            self.streak = 0
        self.streak_cycle = cycle
        if self.converged_at is None and self.streak >= self.config.patience:
            self.converged_at = self.streak_start
        metrics.writerow(
            [
                self.agent.iteration,
                f"{self.agent.epsilon.at(self.agent.iteration):.4f}",
                f"{np.mean(rewards):.6f}",
                falls,
                f"{largest_dq:.6g}",
                f"{speed:.6f}",
                cycle_text(cycle),
                int((self.agent.visits > 0).sum()),
                f"{time.perf_counter() - started:.2f}",
            ]
        )
        handle.flush()
