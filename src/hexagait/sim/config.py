"""Timing, physics options and sensing thresholds of one transition, in one place."""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Annotated

import mujoco

from hexagait.fields import Field, check_fields
from hexagait.robot.mjcf import DEFAULT_TIMESTEP_S

_INTEGRATORS = {
    "euler": mujoco.mjtIntegrator.mjINT_EULER,
    "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST,
    "implicit": mujoco.mjtIntegrator.mjINT_IMPLICIT,
    "rk4": mujoco.mjtIntegrator.mjINT_RK4,
}
REFLEXES = ("auto", "on", "off")
"""When feet find the floor (``hexagait.sim.reflex``): auto, on ground other than flat."""
STATES = ("sensed", "commanded")
"""What a robot knows as its state: the leg states its feet sense (the paper's), or the
target it was last told to go to (what an open-loop walker knows)."""
FOOTHOLDS = ("fixed", "chosen", "masked")
"""Where a landing foot goes: the paper's foothold; one chosen off sensed holes; and, masked,
nowhere where none is (the leg is held lifted)."""
MAX_TIME_S = 10.0
"""The longest phase of a transition, in simulated seconds (one transition's trajectory is
held in memory at the physics rate: a billion seconds would take 1.5 TiB)."""
_CONES = {"pyramidal": mujoco.mjtCone.mjCONE_PYRAMIDAL, "elliptic": mujoco.mjtCone.mjCONE_ELLIPTIC}


@dataclass(frozen=True)
class SimConfig:
    """How the simulator carries out one transition; docs/performance.md measures the defaults.

    Attributes
    ----------
    move_s:
        Time the servo targets take to run along the waypoints. The largest
        joint move is about 57 degrees, 0.16 s at the AX-12A's no-load speed.
    settle_s:
        Time the final pose is held after the move, so that the robot is at
        rest when its state is sensed.
    timestep_s:
        Physics timestep.
    integrator, cone, solver_iterations, ls_iterations:
        MuJoCo options (``mjOption``) applied to the model.
    contact_force_threshold_n:
        A foot is on the ground when its touch sensor reads more than this; a
        foot resting on the floor without carrying load counts as lifted.
    contact_window_s:
        Where feet find the floor (``reflex``), the state is sensed with a foot
        on the ground when its touch read more than
        ``contact_force_threshold_n`` at any physics step of the transition's
        last ``contact_window_s``, as a debounced contact switch is read: a
        foot that found a hollow's floor late in the settle, and the body it
        jolts, still ring from the impact when the state is sensed, and a
        reading of one step would be a sample of that ringing. The reflex
        itself acts on the last step's touch, as a servo loop would. Without
        the reflex (flat ground), the state is sensed from the last step, as
        the paper's robot is.
    body_contact_threshold_n:
        The belly touches the floor when its touch sensor reads more than this.
    fall_tilt_deg:
        A robot whose tilt exceeds this during a transition has fallen.
    reset_settle_s:
        Simulated time a reset pose is held so the robot starts at rest.
    threads:
        Rollout threads; ``None`` means one a core (never more than robots).
    playback:
        Carry the moves out as a playback at servo speed does
        (``hexagait.sim.playback``, which also sets ``move_s`` and no settle):
        feet swing on arcs, and each leg's move is timed so that its largest
        joint keeps one speed all the way. False: the paper's straight foot
        paths, the waypoints evenly in time.
    reflex:
        When landing feet find the floor (``hexagait.sim.reflex``): ``auto``
        (on ground other than flat), ``on`` or ``off``.
    state:
        The robot's state as its learner and policies see it: ``sensed``, the
        leg states its feet report (the paper's), or ``commanded``, the target
        it was last told to go to (stuck legs pinned; a landing the mask held
        up is the reflex's own, as a slipped foot is the sensors'), which
        holds the pose the robot walks in where the sensed state loses it (a
        body sagging on five legs, a foot over a hollow).
    footholds:
        ``fixed``: a landing foot goes to its state's foothold (the paper's).
        ``chosen``: it goes to the first of its candidate footholds along the
        stroke (``hexagait.facts.FOOTHOLD_SHARES``) that it senses as support
        (``hexagait.sim.ground``; else the first that is not a hole), the
        paper's where none is. ``masked``: as chosen, but a leg whose every
        foothold is a sensed hole is not landed at all; it is held lifted, as
        SafeSteps masks an infeasible foothold. Both act through the reflex,
        which places the feet: where it is off (flat ground, unless ``reflex``
        is on), feet land on the paper's footholds and nothing is masked.
    """

    move_s: Annotated[float, Field(gt=0.0, le=MAX_TIME_S)] = 0.3
    settle_s: Annotated[float, Field(ge=0.0, le=MAX_TIME_S)] = 0.1
    timestep_s: Annotated[float, Field(ge=1e-5, le=0.05)] = DEFAULT_TIMESTEP_S
    integrator: str = "implicitfast"
    cone: str = "pyramidal"
    solver_iterations: Annotated[int, Field(ge=1, le=1000)] = 20
    ls_iterations: Annotated[int, Field(ge=0, le=1000)] = 10
    contact_force_threshold_n: Annotated[float, Field(ge=0.0)] = 0.5
    contact_window_s: Annotated[float, Field(ge=0.0, le=MAX_TIME_S)] = 0.02
    body_contact_threshold_n: Annotated[float, Field(ge=0.0)] = 0.5
    fall_tilt_deg: Annotated[float, Field(gt=0.0, le=180.0)] = 60.0
    reset_settle_s: Annotated[float, Field(gt=0.0, le=MAX_TIME_S)] = 0.6
    threads: Annotated[int, Field(ge=1, le=1024)] | None = None
    playback: bool = False
    reflex: str = "auto"
    footholds: str = "fixed"
    state: str = "sensed"

    def __post_init__(self) -> None:
        check_fields(self)
        if self.integrator not in _INTEGRATORS:
            raise ValueError(
                f"unknown integrator {self.integrator!r}; one of {sorted(_INTEGRATORS)}"
            )
        if self.cone not in _CONES:
            raise ValueError(f"unknown cone {self.cone!r}; one of {sorted(_CONES)}")
        if self.reflex not in REFLEXES:
            raise ValueError(f"unknown reflex {self.reflex!r}; one of {', '.join(REFLEXES)}")
        if self.state not in STATES:
            raise ValueError(f"unknown state {self.state!r}; one of {', '.join(STATES)}")
        if self.footholds not in FOOTHOLDS:
            raise ValueError(f"unknown footholds {self.footholds!r}; one of {', '.join(FOOTHOLDS)}")
        if self.footholds != "fixed" and self.reflex == "off":
            raise ValueError(
                f"footholds = {self.footholds!r} needs the landing reflex; set reflex on or auto"
            )

    @property
    def move_substeps(self) -> int:
        """Physics steps of the move."""
        return max(1, round(self.move_s / self.timestep_s))

    @property
    def settle_substeps(self) -> int:
        """Physics steps of the settle."""
        return round(self.settle_s / self.timestep_s)

    @property
    def contact_substeps(self) -> int:
        """Physics steps whose touch readings the reflex's sensing takes (at least one)."""
        return max(1, round(self.contact_window_s / self.timestep_s))

    @property
    def substeps_per_transition(self) -> int:
        """Physics steps of one transition, K."""
        return self.move_substeps + self.settle_substeps

    @property
    def transition_s(self) -> float:
        """Simulated duration of one transition."""
        return self.substeps_per_transition * self.timestep_s

    def reflex_on(self, flat_ground: bool) -> bool:
        """Whether landing feet find the floor, on flat ground or not."""
        return self.reflex == "on" or (self.reflex == "auto" and not flat_ground)

    def thread_count(self, robots: int) -> int:
        """Threads to use for ``robots`` robots."""
        return max(1, min(self.threads or os.cpu_count() or 1, robots))

    def apply(self, model: mujoco.MjModel) -> None:
        """Set the physics options on a model."""
        model.opt.timestep = self.timestep_s
        model.opt.integrator = _INTEGRATORS[self.integrator]
        model.opt.cone = _CONES[self.cone]
        model.opt.iterations = self.solver_iterations
        model.opt.ls_iterations = self.ls_iterations
