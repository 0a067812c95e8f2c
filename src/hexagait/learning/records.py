"""The JSON shapes of a run's records, typed: ``evaluation.json`` and ``plan.json``.

``hexagait.learning.rundir`` reads and writes them, the evaluation and the
planner (``hexagait.analysis``) make them, the report, the library and the
sweep read them; these types are what they agree on. A walk's own record
(``hexagait.analysis.evaluate.describe_walk``: its summary, gait and
trajectory) stays a plain mapping, its keys those of ``WalkSummary``.
"""

from __future__ import annotations

from typing import Any, NotRequired, TypedDict


class PlaybackEvaluation(TypedDict):
    """The learned cycle and the healthy tripod played back at servo speed, open loop."""

    servo_margin: float
    joint_speed_deg_s: float
    lift_m: float
    transition_s: float
    learned: dict[str, Any]
    tripod: dict[str, Any]
    speed_ratio: float


class Evaluation(TypedDict):
    """``evaluation.json``: the greedy policy and the scripted tripod walked from s0."""

    run: NotRequired[str]
    faults: list[str]
    terrain: str
    iterations: int
    transition_s: float
    learned: dict[str, Any]
    tripod: dict[str, Any]
    speed_ratio: float
    from_random_stable_states: list[dict[str, Any]]
    learned_cycle_text: str
    playback: PlaybackEvaluation | None
    versions: NotRequired[dict[str, str]]
    version_differences: NotRequired[list[str]]


class CandidateRecord(TypedDict):
    """One gait the planner weighed, walked from s0."""

    name: str
    straight: bool
    trim: float
    steady_reward: float
    speed_m_s: float
    heading_drift_deg: float
    turning_radius_m: float | None
    """None where the walk never turned (JSON has no infinity)."""
    falls: int
    cycle: list[str]
    states_imprinted: int
    expected_speed_m_s: NotRequired[float]
    """A domain-randomised run's straight candidates: the mean speed under drawn physics."""
    sim: NotRequired[dict[str, str]]
    """The simulator's settings it walked with where not the run's: the free gait's frame."""


class PlanRecord(TypedDict):
    """``plan.json``: what the planner weighed and kept."""

    planner: str
    chosen: str
    trim: float
    learned_iterations: int
    planning_transitions: int
    candidates: list[CandidateRecord]
    sim: NotRequired[dict[str, str]]
    """The kept gait's simulator settings where not the run's (``RunDir.load_agent``
    walks it with them): the free gait's frame."""
