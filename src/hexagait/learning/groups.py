"""The groups of a run's settings: how the table learns, what the robots train on, and when
the greedy gait is measured; ``config.toml``'s ``[learning]``, ``[curriculum]`` and
``[evaluation]`` tables.

Each setting's name is unique across the groups and the run's own settings
(``TrainConfig``), so that a flat name (``alpha``, ``--set horizon=40``, a file
written before the groups) says which group it belongs to (:data:`GROUP_OF`).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Annotated

from hexagait.fields import Field, check_fields
from hexagait.learning.agent import KalmanSettings
from hexagait.terrain import TerrainCurriculum

MAX_ITERATIONS = 10_000_000
"""The longest run: about 14 hours on two cores at the default's 200 iterations a second
(the paper's convergence takes 150,000)."""

MAX_EVAL_TRANSITIONS = 10_000
"""The longest greedy evaluation, in transitions (about a minute of simulation each time)."""


@dataclass(frozen=True)
class LearningConfig:
    """How the Q table learns: Eq. 4 and the levers on top of it.

    Attributes
    ----------
    epsilon_start, epsilon_end, epsilon_decay_iterations:
        Exploration: linear decay from start to end; decay 0 keeps it at start.
    alpha, gamma:
        Learning rate and discount of Eq. 4.
    initial_q:
        Initial value of every allowed pair (optimism explores).
    mirror:
        Learn each transition's left-right mirror image too (only while the
        faults leave the robot left-right symmetric).
    planning_sweeps:
        Dyna-Q sweeps over the learned model after each step (0: plain Q-learning).
    neighbour_optimism:
        How far above ``initial_q`` an untried pair next to a good one is raised,
        so that exploration follows what it found (0: off;
        ``hexagait.learning.agent``).
    kalman, kalman_noise_var, kalman_drift_var, kalman_prior_var:
        Kalman-filtered Q-learning in place of Eq. 4's fixed alpha, and its
        variances (``hexagait.learning.agent.KalmanSettings``).
    """

    epsilon_start: Annotated[float, Field(ge=0.0, le=1.0)] = 0.2
    epsilon_end: Annotated[float, Field(ge=0.0, le=1.0)] = 0.2
    epsilon_decay_iterations: Annotated[int, Field(ge=0, le=MAX_ITERATIONS)] = 0
    alpha: Annotated[float, Field(gt=0.0, le=1.0)] = 0.1
    gamma: Annotated[float, Field(ge=0.0, lt=1.0)] = 0.9
    initial_q: float = 0.0
    mirror: bool = False
    planning_sweeps: Annotated[int, Field(ge=0, le=100)] = 0
    neighbour_optimism: Annotated[float, Field(ge=0.0)] = 0.0
    kalman: bool = False
    kalman_noise_var: Annotated[float, Field(gt=0.0)] = KalmanSettings.noise_var
    kalman_drift_var: Annotated[float, Field(gt=0.0)] = KalmanSettings.drift_var
    kalman_prior_var: Annotated[float, Field(gt=0.0)] = KalmanSettings.prior_var

    def __post_init__(self) -> None:
        check_fields(self)


@dataclass(frozen=True)
class CurriculumConfig:
    """What the robots train on besides the scenario from s0: episodes, drawn physics,
    terrain tiles and a table to start from.

    Attributes
    ----------
    horizon:
        Transitions after which a robot is reset to s0 (0: only on a fall or divergence).
    randomize_physics:
        Domain randomisation: every robot's physics is drawn anew from the
        documented ranges (``hexagait.scenario.PHYSICS_RANGES``) at each
        episode start (see ``horizon``).
    terrain_curriculum:
        Kinds of ground (``rough,gaps``, or ``all``) each robot trains on, a
        tile of its own at a level of its own, moving up as it walks
        (``hexagait.terrain.TerrainCurriculum``; needs a ``horizon``); empty:
        the scenario's ground for every robot. The greedy evaluations walk
        the scenario's ground.
    warm_start:
        A run directory whose Q table this run starts from, read when the run
        starts (a curriculum step: flat ground first, then terrain); empty:
        the preset's initial values.
    """

    horizon: Annotated[int, Field(ge=0, le=MAX_ITERATIONS)] = 0
    randomize_physics: bool = False
    terrain_curriculum: str = ""
    warm_start: str = ""

    def __post_init__(self) -> None:
        check_fields(self)
        if self.terrain_curriculum and not self.horizon:
            raise ValueError(
                "a terrain curriculum moves robots between levels at episode ends: give the "
                "run a horizon (the default preset's is 40; --set horizon=40)"
            )
        if self.terrain_curriculum:
            TerrainCurriculum.parse(self.terrain_curriculum)

    @property
    def terrains(self) -> TerrainCurriculum | None:
        """The terrain curriculum the robots train on, if any."""
        return TerrainCurriculum.parse(self.terrain_curriculum) if self.terrain_curriculum else None


@dataclass(frozen=True)
class EvaluationConfig:
    """When the greedy gait is measured, checkpoints written and learning counted converged.

    Attributes
    ----------
    eval_every:
        Iterations between greedy-gait evaluations and metrics rows.
    checkpoint_every:
        Iterations between checkpoints (a multiple of ``eval_every``).
    eval_transitions:
        Transitions of each greedy-gait evaluation, from s0.
    patience:
        Convergence: evaluations in a row with the same greedy cycle...
    convergence_tol:
        ...whose pairs' Q values moved by less than this between evaluations.
    stop_on_convergence:
        End the run once converged.
    """

    eval_every: Annotated[int, Field(ge=1, le=MAX_ITERATIONS)] = 2048
    checkpoint_every: Annotated[int, Field(ge=1, le=MAX_ITERATIONS)] = 8192
    eval_transitions: Annotated[int, Field(ge=8, le=MAX_EVAL_TRANSITIONS)] = 24
    patience: Annotated[int, Field(ge=1, le=1000)] = 4
    convergence_tol: Annotated[float, Field(ge=0.0)] = 0.05
    stop_on_convergence: bool = True

    def __post_init__(self) -> None:
        check_fields(self)
        if self.checkpoint_every < self.eval_every or self.checkpoint_every % self.eval_every:
            raise ValueError("checkpoint_every must be a multiple of eval_every")


GROUPS: dict[str, type] = {
    "learning": LearningConfig,
    "curriculum": CurriculumConfig,
    "evaluation": EvaluationConfig,
}
"""Each group's table name in ``config.toml`` and its settings."""

GROUP_OF: dict[str, str] = {
    f.name: table for table, kind in GROUPS.items() for f in dataclasses.fields(kind)
}
"""The group each grouped setting belongs to, by its flat name."""
