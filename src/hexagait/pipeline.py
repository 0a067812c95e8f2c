"""One run, from a configuration to a finished run directory: learn, plan, evaluate.

Every way of starting a run (``hexagait train``, a sweep's task, the gait
library, the adaptation's from-scratch baseline, a user's Python) calls
:func:`run` or :func:`resume`, so that one configuration gives one run, byte
for byte, whoever starts it: what the planner does after learning
(``TrainConfig.planner``) and how a run already in the folder is treated are
decided here and nowhere else.
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Iterator
from contextlib import AbstractContextManager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from hexagait.analysis.evaluate import evaluate_run
from hexagait.analysis.planner import free_frame_trainers, plan_run
from hexagait.learning.config import TrainConfig
from hexagait.learning.records import Evaluation, PlanRecord
from hexagait.learning.rundir import RunDir
from hexagait.learning.trainer import Progress, Trainer, TrainResult

EXISTING = ("refuse", "replace", "continue")
"""What :func:`run` does with a run already in its folder: refuse to touch it, replace it
(it stays whole until the new run's first checkpoint), or continue it where it is this
very configuration's (a sweep's task run again), replacing it otherwise."""

ProgressHook = Callable[[Progress], None]
Watch = Callable[[Trainer], AbstractContextManager[ProgressHook | None]]
"""Given the trainer about to learn, a context that yields the progress callback (a bar)."""
Stage = Callable[[str], AbstractContextManager[Any]]
"""Given what the run does next (``planning``, ``evaluating``), a context around it."""


@dataclass(frozen=True)
class RunResult:
    """What a run did: where it is, its learning, its plan and its evaluation."""

    path: Path
    training: TrainResult | None
    """None where the run had learned (and been planned) before this call."""
    plan: PlanRecord | None
    """``plan.json``'s record where the configuration plans, else None."""
    evaluation: Evaluation | None
    """``evaluation.json``'s content where the call evaluated, else None."""


@contextlib.contextmanager
def _quietly(_: object) -> Iterator[None]:
    yield None


def run(
    config: TrainConfig,
    out: str | Path,
    *,
    existing: str = "refuse",
    start_q: tuple[np.ndarray, str] | None = None,
    watch: Watch = _quietly,
    stage: Stage = _quietly,
    evaluate: bool = False,
) -> RunResult:
    """Learn ``config`` in ``out``, plan where it asks, and (``evaluate``) evaluate it.

    ``existing`` (:data:`EXISTING`) says what happens to a run already there.
    ``start_q`` (a Q table and where it came from) replaces the preset's initial
    values, as the library reuses one gait's table for another.
    """
    if existing not in EXISTING:
        raise ValueError(f"existing must be one of {', '.join(EXISTING)}, got {existing!r}")
    folder = RunDir(out)
    if existing == "continue" and folder.agent_path.is_file() and folder.load_config() == config:
        # Stopped with a checkpoint: learn on; planned already: only what follows is left.
        trainer = None if folder.planned() else Trainer.resume(folder.path)
    else:
        trainer = Trainer.create(config, folder.path, replace=existing != "refuse")
        if start_q is not None:
            trainer.agent.start_from(*start_q)
    return _finish(trainer, folder.path, watch, stage, evaluate)


def resume(
    out: str | Path,
    iterations: int | None = None,
    *,
    watch: Watch = _quietly,
    stage: Stage = _quietly,
    evaluate: bool = False,
) -> RunResult:
    """Continue the run in ``out`` from its last checkpoint (to ``iterations``, where given)
    exactly as if it had not stopped, then plan and evaluate it as :func:`run` does."""
    return _finish(Trainer.resume(out, iterations), Path(out), watch, stage, evaluate)


def _train(trainer: Trainer, watch: Watch) -> TrainResult:
    """Run ``trainer`` under ``watch``, closing its simulators whatever happens."""
    try:
        with watch(trainer) as on_progress:
            return trainer.run(on_progress)
    finally:
        trainer.env.close()
        trainer.evaluator.close()


def _finish(
    trainer: Trainer | None, path: Path, watch: Watch, stage: Stage, evaluate: bool
) -> RunResult:
    training = None
    if trainer is not None:
        training = _train(trainer, watch)
        path = trainer.path
    for framed in free_frame_trainers(path):
        _train(framed, watch)
    with stage("planning: searching the space"):
        plan = plan_run(path)
    evaluation = None
    if evaluate:
        with stage("evaluating the gait on the dynamic model"):
            evaluation = evaluate_run(path)
    return RunResult(path, training, plan, evaluation)
