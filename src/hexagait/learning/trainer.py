"""Training: N robots share one Q table; metrics stream to CSV; checkpoints resume exactly.

Every ``eval_every`` iterations the greedy policy walks ``eval_transitions``
transitions from s0 in an environment of its own; the convergence monitor
(``hexagait.learning.convergence``) judges whether its gait cycle has settled.
The checkpoint gathers the state of each part (agent, environment, monitor,
the trainer's observations), and each part restores and checks its own.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from hexagait.checkpoint import Checkpointed, check_arrays, gather
from hexagait.env import HexapodGaitEnv, HexapodGaitVectorEnv
from hexagait.learning.agent import QAgent, greedy_policy, make_agent
from hexagait.learning.config import TrainConfig
from hexagait.learning.convergence import ConvergenceMonitor
from hexagait.learning.rundir import RunDir
from hexagait.states import state_string
from hexagait.walk import gait_cycle, walk_policy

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

    def describe(self) -> str:
        """The run's outcome in one sentence."""
        converged = (
            "not converged" if self.converged_at is None else f"converged at {self.converged_at:,}"
        )
        return (
            f"{self.iterations:,} iterations in {self.wall_s:.1f} s ({converged}); greedy cycle "
            f"{cycle_text(self.greedy_cycle) or '-'}, {self.greedy_speed_m_s:.4f} m/s "
            "at the last evaluation"
        )


def cycle_text(cycle: tuple[int, ...]) -> str:
    """A cycle as leg-letter states: ``FBFBFB>BLBLBL>...``."""
    return ">".join(state_string(s) for s in cycle)


class Trainer:
    """One training run in a run directory (``hexagait.learning.rundir``)."""

    def __init__(self, config: TrainConfig, run_dir: str | Path) -> None:
        self.config = config
        self.run_dir = RunDir(run_dir)
        self.agent = make_agent(config)
        self.env = HexapodGaitVectorEnv(
            num_envs=config.robots,
            reward=config.reward,
            config=config.sim,
            scenario=config.scenario,
            reset_state=0,
            max_episode_steps=config.horizon or None,
        )
        self.evaluator = HexapodGaitEnv(config.reward, config.sim, config.scenario)
        self.monitor = ConvergenceMonitor(config.patience, config.convergence_tol)
        self.observations = self.env.reset(seed=config.seed)[0]
        self.wall_s = 0.0

    @classmethod
    def create(cls, config: TrainConfig, run_dir: str | Path, replace: bool = False) -> Trainer:
        """Start a new run in ``run_dir``.

        A run already there is refused, or with ``replace`` deleted, but only
        once everything the new run needs (its reward file included) has loaded.
        """
        trainer = cls(config, run_dir)
        if replace:
            trainer.run_dir.clear()
        trainer.run_dir.create(config, METRICS_FIELDS)
        return trainer

    @classmethod
    def resume(cls, run_dir: str | Path, iterations: int | None = None) -> Trainer:
        """Continue a run from its last checkpoint, exactly as if it had not stopped."""
        run = RunDir(run_dir)
        config = run.load_config()
        if iterations is not None:
            config = dataclasses.replace(config, iterations=iterations)
        trainer = cls(config, run.path)
        trainer.load_state(run.load_checkpoint(), str(run.agent_path))
        if iterations is not None:
            run.save_config(config)
        run.truncate_metrics(trainer.agent.iteration)
        return trainer

    # Checkpoints ----------------------------------------------------------------

    def _parts(self) -> list[Checkpointed]:
        return [self.agent, self.env, self.monitor]

    def state_arrays(self) -> dict[str, np.ndarray]:
        """The whole run's state: every part's arrays and the robots' last observations."""
        return gather(self._parts()) | {"observations": self.observations}

    def load_state(self, arrays: Mapping[str, np.ndarray], source: str = "checkpoint") -> None:
        """Restore every part from a checkpoint, each checking its own arrays."""
        for part in self._parts():
            part.load_state(arrays, source)
        check_arrays(arrays, {"observations": self.observations.shape}, source)
        self.observations = arrays["observations"].copy()

    def checkpoint(self) -> Path:
        """Write ``agent.npz`` atomically."""
        return self.run_dir.save_checkpoint(self.state_arrays())

    # Learning -----------------------------------------------------------------

    def evaluate_greedy(self) -> tuple[tuple[int, ...], float, np.ndarray]:
        """The greedy policy's gait cycle from s0, its speed over the second half of the walk,
        and the Q values of the cycle's (state, greedy action) pairs."""
        policy = greedy_policy(self.agent, self.config.seed)
        walk = walk_policy(self.evaluator, policy, self.config.eval_transitions)
        cycle = gait_cycle(walk.sensed)
        values = np.array([self.agent.q[s, policy(s)] for s in cycle])
        return cycle, walk.speed_m_s(skip=self.config.eval_transitions // 2), values

    def run(self, on_progress: Callable[[Progress], None] | None = None) -> TrainResult:
        """Train until the budget is spent (or convergence, if configured)."""
        config, agent, monitor = self.config, self.agent, self.monitor
        rewards: list[float] = []
        falls, largest_dq = 0, 0.0
        started = time.perf_counter() - self.wall_s
        with self.run_dir.metrics_log() as log:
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
                    cycle, speed, values = self.evaluate_greedy()
                    monitor.observe(agent.iteration, cycle, values, speed)
                    log(self._metrics_row(rewards, falls, largest_dq, started))
                    if on_progress is not None:
                        on_progress(
                            Progress(
                                agent.iteration,
                                agent.epsilon.at(agent.iteration),
                                float(np.mean(rewards)),
                                monitor.last_speed,
                                monitor.streak_cycle,
                                monitor.converged_at,
                            )
                        )
                    rewards, falls, largest_dq = [], 0, 0.0
                    if (
                        agent.iteration // config.checkpoint_every
                        > before // config.checkpoint_every
                    ):
                        self.checkpoint()
                    if monitor.converged_at is not None and config.stop_on_convergence:
                        break
        self.wall_s = time.perf_counter() - started
        self.checkpoint()
        return TrainResult(
            iterations=agent.iteration,
            converged_at=monitor.converged_at,
            greedy_cycle=monitor.streak_cycle,
            greedy_speed_m_s=monitor.last_speed,
            wall_s=self.wall_s,
            agent=agent,
        )

    def _metrics_row(
        self, rewards: list[float], falls: int, largest_dq: float, started: float
    ) -> Sequence[object]:
        agent, monitor = self.agent, self.monitor
        return [
            agent.iteration,
            f"{agent.epsilon.at(agent.iteration):.4f}",
            f"{np.mean(rewards):.6f}",
            falls,
            f"{largest_dq:.6g}",
            f"{monitor.last_speed:.6f}",
            cycle_text(monitor.streak_cycle),
            int((agent.visits > 0).sum()),
            f"{time.perf_counter() - started:.2f}",
        ]
