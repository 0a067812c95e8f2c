"""Training: N robots share one Q table; metrics stream to CSV; checkpoints resume exactly.

Every ``eval_every`` iterations the greedy policy walks ``eval_transitions``
transitions from s0 in an environment of its own; the convergence monitor
(``hexagait.learning.convergence``) judges whether its gait cycle has settled.
The checkpoint gathers the state of each part (agent, environment, monitor,
the trainer's observations and its metrics window), and each part restores
and checks its own.

A run holds its folder's lock from ``create`` or ``resume`` to the end of
``run``. SIGINT and SIGTERM stop it between two steps with a checkpoint, so
``resume`` continues exactly; a reward or Q value that is not finite stops it
with no checkpoint, so the last good one stays.
"""

from __future__ import annotations

import dataclasses
import math
import os
import shutil
import signal
import threading
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from hexagait.checkpoint import Checkpointed, check_arrays, gather
from hexagait.env import HexapodGaitEnv, HexapodGaitVectorEnv, VectorStep
from hexagait.learning.agent import QAgent, greedy_policy, make_agent, mirror_states
from hexagait.learning.config import TrainConfig
from hexagait.learning.convergence import ConvergenceMonitor
from hexagait.learning.rundir import LOCK_FILE, PLAN_KEY, RunDir, RunLock
from hexagait.memory import fix_mmap_threshold
from hexagait.outputs import carry_over, remove, swap_in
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


class TrainingStoppedError(BaseException):
    """SIGINT or SIGTERM stopped the run; a checkpoint was written first, or (``kept``)
    the run it was replacing was kept as it was, since the new one had none yet.

    A BaseException, as KeyboardInterrupt is: a request to stop, which code
    that retries failures (``except Exception``, sweeps) must not swallow.
    """

    def __init__(self, signum: int, iteration: int, kept: Path | None = None) -> None:
        super().__init__(f"stopped by {signal.Signals(signum).name} at iteration {iteration:,}")
        self.signum, self.iteration, self.kept = signum, iteration, kept

    def __reduce__(self) -> tuple[type, tuple[int, int, Path | None]]:
        """Pickled with its own arguments, so a sweep's worker can send it back."""
        return type(self), (self.signum, self.iteration, self.kept)


class NotFiniteError(ValueError):
    """A reward or Q value that is NaN or infinite: the run stops before it spreads."""


@dataclass
class MetricsWindow:
    """What the next metrics row sums up: the steps since the last evaluation.

    It is saved only when a run stops between two evaluations (it is empty
    right after one), so that the resumed run writes the same row.
    """

    rewards: list[float] = field(default_factory=list)
    falls: int = 0
    largest_dq: float = 0.0

    def state_arrays(self) -> dict[str, np.ndarray]:
        """The window, for a checkpoint (nothing while it is empty)."""
        if not self.rewards:
            return {}
        return {
            "window_rewards": np.array(self.rewards),
            "window_falls": np.array(self.falls),
            "window_largest_dq": np.array(self.largest_dq),
        }

    def load_state(self, arrays: Mapping[str, np.ndarray], source: str = "checkpoint") -> None:
        """Take a saved window; a checkpoint written at an evaluation has none."""
        if "window_rewards" not in arrays:
            self.rewards, self.falls, self.largest_dq = [], 0, 0.0
            return
        check_arrays(
            arrays, {"window_rewards": None, "window_falls": (), "window_largest_dq": ()}, source
        )
        self.rewards = [float(r) for r in arrays["window_rewards"]]
        self.falls = int(arrays["window_falls"])
        self.largest_dq = float(arrays["window_largest_dq"])


@contextmanager
def _stop_signals() -> Iterator[list[int]]:
    """Catch SIGINT and SIGTERM into a list while the block runs (main thread only)."""
    caught: list[int] = []
    if threading.current_thread() is not threading.main_thread():
        yield caught
        return
    previous = {
        signum: signal.signal(signum, lambda number, _: caught.append(number))
        for signum in (signal.SIGINT, signal.SIGTERM)
    }
    try:
        yield caught
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)


def _learned(step: VectorStep) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """What a learner takes of a step: the states after it and those it reached (before any
    same-step reset), the rewards and which transitions ended an episode."""
    return step.observations, step.reached, step.reward, step.terminated


def cycle_text(cycle: tuple[int, ...]) -> str:
    """A cycle as leg-letter states: ``FBFBFB>BLBLBL>...``."""
    return ">".join(state_string(s) for s in cycle)


class Trainer:
    """One training run in a run directory (``hexagait.learning.rundir``)."""

    def __init__(self, config: TrainConfig, run_dir: str | Path) -> None:
        fix_mmap_threshold()  # a long run's memory stays flat (hexagait.memory)
        self.config = config
        self.run_dir = RunDir(run_dir)
        self.agent = make_agent(config)
        if config.curriculum.warm_start:  # a resumed run's checkpoint replaces these values
            source = RunDir(config.curriculum.warm_start)
            self.agent.start_from(source.load_agent()[0].q, str(source.agent_path))
        self.env = HexapodGaitVectorEnv(
            num_envs=config.robots,
            reward=config.reward,
            config=config.sim,
            scenario=config.scenario,
            reset_state=0,
            max_episode_steps=config.curriculum.horizon or None,
            randomize_physics=config.curriculum.randomize_physics,
            terrain_curriculum=config.curriculum.terrains,
        )
        self.evaluator = HexapodGaitEnv(config.reward, config.sim, config.scenario)
        self.monitor = ConvergenceMonitor(
            config.evaluation.patience,
            config.evaluation.convergence_tol,
            mirror_states() if self.agent.mirror else None,
        )
        self.window = MetricsWindow()
        self.observations = self.env.reset(seed=config.seed)[0]
        self.wall_s = 0.0
        self.lock: RunLock | None = None
        self._replacing: tuple[RunDir, RunLock] | None = None
        """The run this one replaces, and its lock, until the first checkpoint swaps them."""

    @classmethod
    def create(cls, config: TrainConfig, run_dir: str | Path, replace: bool = False) -> Trainer:
        """Start a new run in ``run_dir``, holding its lock.

        A run already there is refused, or with ``replace`` replaced: the new run
        starts in a hidden sibling, and its first checkpoint swaps the two folders
        in one rename, so that a run killed before then leaves the old one whole.
        Entries of the old folder that no run writes (a user's notes, an export
        whose calibration was edited) are kept.
        """
        trainer = cls(config, run_dir)
        target = trainer.run_dir
        if replace and target.holds_run():  # kept whole until the new run's first checkpoint
            target = RunDir(target.path.resolve())  # a link, or ".": swapped where it is
            trainer._replacing = (target, target.lock())
            trainer.run_dir = target.replacement()
        trainer.lock = trainer.run_dir.lock()
        try:
            trainer.run_dir.create(config, METRICS_FIELDS)
        except BaseException:
            trainer.release(undo=True)
            raise
        return trainer

    @classmethod
    def resume(cls, run_dir: str | Path, iterations: int | None = None) -> Trainer:
        """Continue a run from its last checkpoint, exactly as if it had not stopped.

        A run stopped before its first checkpoint had saved nothing it
        learned: it starts again from its beginning, with its configuration.
        """
        run = RunDir(run_dir)
        config = run.load_config()
        lock = run.lock()
        try:
            if iterations is not None:
                config = dataclasses.replace(config, iterations=iterations)
            trainer = cls(config, run.path)
            if run.agent_path.exists():
                arrays = run.load_checkpoint()
                if PLAN_KEY in arrays:
                    raise ValueError(
                        f"{run.path} was planned (plan.json): its table holds the search's "
                        "gait, which more learning would overwrite; train a new run instead"
                    )
                trainer.load_state(arrays, str(run.agent_path))
            if iterations is not None:
                run.save_config(config)
            last = run.truncate_metrics(trainer.agent.iteration, METRICS_FIELDS)
            trainer.wall_s = float(last["wall_s"]) if last else 0.0
        except BaseException:
            lock.release()
            raise
        trainer.lock = lock
        return trainer

    @property
    def path(self) -> Path:
        """The run's folder, where a user finds it (a run replacing another trains in a
        hidden sibling until its first checkpoint)."""
        return (self._replacing[0] if self._replacing is not None else self.run_dir).path

    def release(self, undo: bool = False) -> None:
        """Let go of the run folder's lock (``undo``: a run refused before it wrote anything
        takes back the lock file and folders it made)."""
        if self.lock is not None:
            self.lock.release(undo)
            self.lock = None
        if self._replacing is not None:  # never swapped in: the old run stays as it was
            old, lock = self._replacing
            lock.release()
            shutil.rmtree(self.run_dir.path, ignore_errors=True)
            self.run_dir, self._replacing = old, None

    # Checkpoints ----------------------------------------------------------------

    def _parts(self) -> list[Checkpointed]:
        return [self.agent, self.env, self.monitor, self.window]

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
        """Write ``agent.npz`` atomically (the first of a run replacing another swaps it in)."""
        path = self.run_dir.save_checkpoint(self.state_arrays())
        if self._replacing is not None:
            self._swap_in()
            path = self.run_dir.agent_path
        return path

    def _swap_in(self) -> None:
        """Put the new run in the old one's place (its first checkpoint is written), keeping
        the old folder's entries no run writes. A folder that cannot be swapped (a mount
        point) has its run's files replaced in place instead."""
        assert self._replacing is not None and self.lock is not None
        old, old_lock = self._replacing
        staging = self.run_dir.path
        try:
            carry_over(old.path, staging, leave=old.wrote)
            remove(swap_in(staging, old.path))
            old_lock.release()  # its lock file went with the old folder; this run's came in
        except OSError:
            old.clear()
            for entry in staging.iterdir():
                if entry.name != LOCK_FILE and old.wrote(Path(entry.name)):
                    os.replace(entry, old.path / entry.name)
            self.lock.release()
            self.lock = old_lock  # the old folder's lock, held all along
            remove(staging)
        self.run_dir, self._replacing = old, None

    # Learning -----------------------------------------------------------------

    def evaluate_greedy(self) -> tuple[tuple[int, ...], float, np.ndarray, bool]:
        """The greedy policy's gait cycle from s0, its speed over the second half of the walk,
        the Q values of the cycle's (state, greedy action) pairs, and whether each of
        those pairs has been tried."""
        policy = greedy_policy(self.agent, self.config.seed)
        walk = walk_policy(self.evaluator, policy, self.config.evaluation.eval_transitions)
        cycle = gait_cycle(walk.sensed)
        values = np.array([self.agent.q[s, policy(s)] for s in cycle])
        tried = all(self.agent.visits[s, policy(s)] > 0 for s in cycle)
        return (
            cycle,
            walk.speed_m_s(skip=self.config.evaluation.eval_transitions // 2),
            values,
            tried,
        )

    def run(self, on_progress: Callable[[Progress], None] | None = None) -> TrainResult:
        """Train until the budget is spent (or convergence, if configured).

        Raises TrainingStoppedError after a checkpoint on SIGINT or SIGTERM, and
        NotFiniteError (no checkpoint) when a reward or Q value is NaN or infinite.
        """
        try:
            with _stop_signals() as stop, self.run_dir.metrics_log() as log:
                self._train(on_progress, log, stop)
        finally:
            self.release()
        return TrainResult(
            iterations=self.agent.iteration,
            converged_at=self.monitor.converged_at,
            greedy_cycle=self.monitor.streak_cycle,
            greedy_speed_m_s=self.monitor.last_speed,
            wall_s=self.wall_s,
            agent=self.agent,
        )

    def finished(self) -> bool:
        """Whether the run has nothing left to train: its budget spent, or converged where
        it stops at convergence. Checked before every step, so a run resumed after it
        converged (a sweep's worker killed before the evaluation) trains no further, as
        the uninterrupted run did not."""
        converged = (
            self.monitor.converged_at is not None and self.config.evaluation.stop_on_convergence
        )
        return converged or self.agent.iteration >= self.config.iterations

    def _train(
        self,
        on_progress: Callable[[Progress], None] | None,
        log: Callable[[Sequence[object]], None],
        stop: list[int],
    ) -> None:
        config, agent, monitor, window = self.config, self.agent, self.monitor, self.window
        started = time.perf_counter() - self.wall_s
        while not self.finished():
            if stop:
                if self._replacing is not None:  # a stop before the new run's first checkpoint
                    raise TrainingStoppedError(stop[0], agent.iteration, self._replacing[0].path)
                self.wall_s = time.perf_counter() - started
                self.checkpoint()
                raise TrainingStoppedError(stop[0], agent.iteration)
            states = self.observations
            actions = agent.select(states)
            # env.step less the info it does not read; the step itself is let go at once, so
            # that the work and slip of its measurements are never computed
            observations, reached, reward, terminated = _learned(self.env.transition(actions))
            self._check_finite("reward", reward)
            dq = agent.update(states, actions, reward, reached, terminated)
            if not math.isfinite(dq):
                self._check_finite("Q value", agent.q[states, actions])
            window.largest_dq = max(window.largest_dq, dq)
            self.observations = observations
            window.rewards.append(float(reward.mean()))
            window.falls += int(terminated.sum())
            before = agent.iteration - len(states)
            if (
                agent.iteration // config.evaluation.eval_every
                > before // config.evaluation.eval_every
            ):
                cycle, speed, values, tried = self.evaluate_greedy()
                monitor.observe(agent.iteration, cycle, values, speed, tried)
                log(self._metrics_row(started))
                if on_progress is not None:
                    on_progress(
                        Progress(
                            agent.iteration,
                            agent.epsilon.at(agent.iteration),
                            float(np.mean(window.rewards)),
                            monitor.last_speed,
                            monitor.streak_cycle,
                            monitor.converged_at,
                        )
                    )
                self.window = window = MetricsWindow()
                if (
                    agent.iteration // config.evaluation.checkpoint_every
                    > before // config.evaluation.checkpoint_every
                ):
                    self.checkpoint()
        self.wall_s = time.perf_counter() - started
        self.checkpoint()

    def _check_finite(self, what: str, values: np.ndarray) -> None:
        bad = np.flatnonzero(~np.isfinite(values))
        if len(bad):
            raise NotFiniteError(
                f"the {what} of robot {bad[0]} is {values[bad[0]]} at iteration "
                f"{self.agent.iteration:,} (reward {self.config.reward}); the run stops and "
                "its last checkpoint stays"
            )

    def _metrics_row(self, started: float) -> Sequence[object]:
        agent, monitor, window = self.agent, self.monitor, self.window
        return [
            agent.iteration,
            f"{agent.epsilon.at(agent.iteration):.4f}",
            f"{np.mean(window.rewards):.6f}",
            window.falls,
            f"{window.largest_dq:.6g}",
            f"{monitor.last_speed:.6f}",
            cycle_text(monitor.streak_cycle),
            int((agent.visits > 0).sum()),
            f"{time.perf_counter() - started:.2f}",
        ]
