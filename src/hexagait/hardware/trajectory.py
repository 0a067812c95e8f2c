"""A gait as one servo trajectory: joint targets sampled at a frame rate, as a robot plays them.

The simulator drives each transition's servo targets along the transition
table at every physics step. A real robot's controller sends goal positions
in frames (an ArbotiX at 30 to 50 Hz); :func:`gait_trajectory` samples the
same piecewise-linear targets at the frame times, so that a frame holds the
target the simulator commands at that instant.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from hexagait.robot.codec import state_legs_table
from hexagait.robot.tables import ik_table
from hexagait.scenario import Scenario
from hexagait.sim.config import SimConfig
from hexagait.sim.playback import Playback
from hexagait.sim.simulator import TransitionSimulator


@dataclass(frozen=True)
class ServoTrajectory:
    """Joint targets at evenly spaced frames.

    Attributes
    ----------
    angles_rad:
        Model joint angles (F, 18), columns in ``names.JOINTS`` order; frame
        ``j`` is the target at time ``j / rate_hz``.
    rate_hz:
        Frames per second.
    standup_frames:
        Frames before the gait's cycle begins (the stand-up from s0); the
        cycle's frames follow, ``cycle_frames`` each, repeated.
    cycle_frames:
        Frames of one cycle (0 when the trajectory is not a gait).
    """

    angles_rad: np.ndarray
    rate_hz: float
    standup_frames: int = 0
    cycle_frames: int = 0

    def __post_init__(self) -> None:
        if not self.rate_hz > 0:
            raise ValueError(f"rate must be positive, got {self.rate_hz}")
        if self.angles_rad.ndim != 2 or self.angles_rad.shape[1] != 18:
            raise ValueError(f"a trajectory has 18 joint columns, got {self.angles_rad.shape}")

    @property
    def frames(self) -> int:
        """Number of frames, F."""
        return len(self.angles_rad)

    @property
    def time_s(self) -> np.ndarray:
        """Frame times (F,)."""
        return np.arange(self.frames) / self.rate_hz

    @property
    def duration_s(self) -> float:
        """Time of the last frame."""
        return (self.frames - 1) / self.rate_hz

    def speeds_rad_s(self) -> np.ndarray:
        """Joint speed each frame asks for, (F, 18): the move from the previous frame in one
        frame period (0 for the first frame)."""
        steps = np.abs(np.diff(self.angles_rad, axis=0, prepend=self.angles_rad[:1]))
        return steps * self.rate_hz

    def velocities_rad_s(self) -> np.ndarray:
        """Joint velocities at the frames (F, 18), central differences (one-sided at the ends)."""
        if self.frames < 2:
            return np.zeros_like(self.angles_rad)
        return np.gradient(self.angles_rad, 1.0 / self.rate_hz, axis=0)


def sample_targets(
    start_rad: np.ndarray, controls: np.ndarray, timestep_s: float, rate_hz: float
) -> np.ndarray:
    """Targets (F, 18) at times ``j / rate_hz`` of a control sequence (K, 18).

    ``controls[k]`` is the target the simulator holds over physics step ``k``,
    the point its waypoints reach at the step's end, ``(k + 1) * timestep_s``;
    the target at time 0 is ``start_rad``. Between those points it is linear.
    """
    knots = np.vstack([start_rad[None, :], controls])
    steps_per_frame = 1.0 / (rate_hz * timestep_s)
    frames = int(np.floor(len(controls) / steps_per_frame + 1e-9)) + 1
    where = np.arange(frames) * steps_per_frame  # in physics steps
    lower = np.minimum(np.floor(where + 1e-9).astype(np.int64), len(controls))
    upper = np.minimum(lower + 1, len(controls))
    weight = np.clip(where - lower, 0.0, 1.0)[:, None]
    exact = weight[:, 0] < 1e-9  # frames on a physics step take its target exactly
    out = knots[lower] * (1.0 - weight) + knots[upper] * weight
    out[exact] = knots[lower[exact]]
    return out


def gait_trajectory(
    standup: Sequence[int],
    cycle: Sequence[int],
    cycles: int,
    rate_hz: float,
    scenario: Scenario | None = None,
    config: SimConfig | None = None,
    playback: Playback | None = None,
) -> ServoTrajectory:
    """The servo trajectory of commanded states: the stand-up from s0, then the cycle repeated.

    ``standup`` and ``cycle`` are the commanded states (actions) in order;
    the robot starts in s0's pose. Moves and settles take the simulator's
    ``move_s`` and ``settle_s``, so the trajectory is the one the simulator
    carries out. With ``playback`` the cycle runs at servo speed
    (``hexagait.sim.playback``): the stand-up goes on at the paper's pace
    until every foot is down, and the playback starts there, where the two
    executions' poses agree (their lifted feet do not).
    """
    if cycles < 1:
        raise ValueError(f"cycles must be at least 1, got {cycles}")
    if not cycle:
        raise ValueError("the gait has no cycle to export")
    config = config or SimConfig()
    scenario = scenario or Scenario()
    cycle = list(cycle)
    stages: list[tuple[list[int], Scenario, SimConfig]]
    if playback is None:
        stages = [([*standup, *cycle * cycles], scenario, config)]
        standup_s = len(standup) * config.transition_s
        cycle_s = len(cycle) * config.transition_s
    else:
        k = _first_standing(cycle)
        fast = playback.config(scenario, config)
        stages = [
            ([*standup, *cycle[:k]], scenario, config),
            ((cycle[k:] + cycle[:k]) * cycles, playback.scenario(scenario), fast),
        ]
        standup_s = (len(standup) + k) * config.transition_s
        cycle_s = len(cycle) * fast.transition_s
    controls, previous = [], 0
    for commanded, stage_scenario, stage_config in stages:
        if not commanded:
            continue
        simulator = TransitionSimulator(1, stage_config, stage_scenario)
        states = np.array(commanded, dtype=np.int64)
        before = np.concatenate([[previous], states[:-1]])
        controls.append(simulator.controls(before, states).reshape(-1, 18))
        simulator.close()
        previous = int(states[-1])
    angles = sample_targets(
        ik_table(scenario.geometry)[0], np.vstack(controls), config.timestep_s, rate_hz
    )
    return ServoTrajectory(
        angles,
        rate_hz,
        standup_frames=round(standup_s * rate_hz),
        cycle_frames=round(cycle_s * rate_hz),
    )


def _first_standing(cycle: list[int]) -> int:
    """The first commanded state of ``cycle`` whose start has every foot down."""
    legs = state_legs_table()
    for k in range(len(cycle)):
        if np.all(legs[cycle[k - 1]]):
            return k
    raise ValueError("the cycle has no state with every foot down, where a playback can start")
