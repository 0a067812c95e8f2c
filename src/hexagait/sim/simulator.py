"""The hexapod dynamics simulator: N robots, one ``mujoco.rollout`` call a transition.

Each robot keeps its full physics state between transitions (learning is
continuous, as in the paper). A transition drives every leg along the
transition table's waypoints from the leg state its servos were last commanded
to, to the newly commanded one, then holds the pose so the robot is at rest,
and senses what it really reached.

The simulator reports; it decides nothing. A robot whose physics diverged is
flagged ``unstable`` and left as it is: whoever runs the task (the
environment) decides to reset it.
"""

from __future__ import annotations

import functools
from collections.abc import Mapping

import mujoco
import numpy as np
from mujoco import rollout

from hexagait.checkpoint import check_arrays
from hexagait.robot.codec import N_STATES, state_legs_table
from hexagait.robot.geometry import HexapodGeometry
from hexagait.robot.legs import N_LEGS
from hexagait.robot.mjcf import load_model
from hexagait.robot.tables import ik_table, transition_table
from hexagait.scenario import Scenario
from hexagait.sim.config import SimConfig
from hexagait.sim.faults import apply_faults, stuck_columns
from hexagait.sim.sensing import (
    Measurements,
    SensorLayout,
    measure,
    neutral_x_m,
    sense_states,
)

_FULL = mujoco.mjtState.mjSTATE_FULLPHYSICS
_REST_DROP_M = 0.0005  # a reset pose starts this far above the floor, then settles


def interpolation_matrix(n_waypoints: int, n_substeps: int) -> np.ndarray:
    """Weights (K, W) that spread W waypoints evenly over K substeps, ending on the last."""
    position = np.arange(1, n_substeps + 1) / n_substeps * (n_waypoints - 1)
    lower = np.minimum(np.floor(position).astype(int), n_waypoints - 2)
    upper_weight = position - lower
    weights = np.zeros((n_substeps, n_waypoints))
    weights[np.arange(n_substeps), lower] = 1.0 - upper_weight
    weights[np.arange(n_substeps), lower + 1] = upper_weight
    return weights


@functools.cache
def leg_control_table(
    geometry: HexapodGeometry, move_substeps: int, settle_substeps: int
) -> np.ndarray:
    """Servo targets of every leg move at every substep, shape (6, 3, 3, K, 3), read-only."""
    waypoints = transition_table(geometry).waypoints_rad
    weights = interpolation_matrix(waypoints.shape[3], move_substeps)
    move = np.einsum("kw,lstwj->lstkj", weights, waypoints)
    hold = np.repeat(move[..., -1:, :], settle_substeps, axis=3)
    table = np.ascontiguousarray(np.concatenate([move, hold], axis=3))
    table.setflags(write=False)
    return table


class TransitionSimulator:
    """Batched transitions of N hexapods in MuJoCo.

    Parameters
    ----------
    n_robots:
        Robots simulated together.
    config:
        Timing, physics options and sensing thresholds.
    scenario:
        The robot and its world (geometry, leg faults), the same for every robot.
    """

    def __init__(
        self,
        n_robots: int = 1,
        config: SimConfig | None = None,
        scenario: Scenario | None = None,
    ) -> None:
        if n_robots < 1:
            raise ValueError(f"n_robots must be at least 1, got {n_robots}")
        config = config or SimConfig()
        scenario = scenario or Scenario()
        geometry = scenario.geometry
        self.n_robots = n_robots
        self.config = config
        self.scenario = scenario
        self.model = load_model(geometry, config.timestep_s)
        config.apply(self.model)
        apply_faults(self.model, scenario)
        self._stuck = stuck_columns(scenario)
        self.substeps_per_transition = config.substeps_per_transition
        self._layout = SensorLayout.of(self.model)
        self._neutral_x = neutral_x_m(geometry)
        self._controls = leg_control_table(geometry, config.move_substeps, config.settle_substeps)
        self._nstate = mujoco.mj_stateSize(self.model, _FULL)
        self._threads = config.thread_count(n_robots)
        self._datas = [mujoco.MjData(self.model) for _ in range(self._threads)]
        self._runner: rollout.Rollout | None = None
        self._rest: dict[int, tuple[np.ndarray, int]] = {}
        self.physics = np.zeros((n_robots, self._nstate))
        self.last_trajectory = np.zeros((n_robots, 0, self._nstate))
        self.commanded = np.zeros(n_robots, dtype=np.int64)
        self.sensed = np.zeros(n_robots, dtype=np.int64)
        self.reset(np.arange(n_robots), np.zeros(n_robots, dtype=np.int64))

    @property
    def geometry(self) -> HexapodGeometry:
        """The robot's dimensions (the scenario's)."""
        return self.scenario.geometry

    # Checkpoints: each robot's physics and its last commanded and sensed state.

    def state_arrays(self) -> dict[str, np.ndarray]:
        """The robots' state, for a checkpoint."""
        return {
            "robot_physics": self.physics,
            "robot_commanded": self.commanded,
            "robot_sensed": self.sensed,
        }

    def load_state(self, arrays: Mapping[str, np.ndarray], source: str = "checkpoint") -> None:
        """Take the robots' state saved by :meth:`state_arrays`, checking it first."""
        saved = arrays.get("robot_physics")
        if saved is not None and len(saved) != self.n_robots:
            raise ValueError(
                f"{source}: checkpoint has {len(saved)} robots, the run has {self.n_robots}"
            )
        shapes = {name: value.shape for name, value in self.state_arrays().items()}
        check_arrays(arrays, shapes, source)
        self.physics = arrays["robot_physics"].copy()
        self.commanded = arrays["robot_commanded"].copy()
        self.sensed = arrays["robot_sensed"].copy()

    # Pickling: the rollout thread pool is rebuilt on first use.
    def __getstate__(self) -> dict[str, object]:
        state = self.__dict__.copy()
        state["_runner"] = None
        return state

    def close(self) -> None:
        """Stop the rollout threads."""
        if self._runner is not None:
            self._runner.close()
            self._runner = None

    def _rollout(self, initial: np.ndarray, controls: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        if self._runner is None:
            self._runner = rollout.Rollout(nthread=self._threads)
        models = [self.model] * len(initial)
        return self._runner.rollout(models, self._datas, initial, controls)

    def _pose_state(self, state: int) -> np.ndarray:
        """Full physics state in a state's pose, the body just above its nominal height
        (on its belly when no foot is down), at rest: the start of a reset's settle."""
        data = self._datas[0]
        mujoco.mj_resetData(self.model, data)
        data.qpos[7:] = ik_table(self.geometry)[state]
        legs = state_legs_table()[state]
        g = self.geometry
        height = g.body_height_m if np.any(legs) else g.body_thickness_m / 2
        data.qpos[2] = height + _REST_DROP_M
        out = np.empty(self._nstate)
        mujoco.mj_getState(self.model, data, out, _FULL)
        return out

    def rest_states(self, states: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Physics states (M, nstate) at rest at the origin in each state's pose, and their sensing.

        Each is the pose held for ``reset_settle_s`` from just above the floor,
        then moved to x = y = 0 and time 0; computed once per state and cached.
        """
        states = np.asarray(states, dtype=np.int64)
        missing = sorted({int(s) for s in states} - self._rest.keys())
        if missing:
            initial = np.stack([self._pose_state(s) for s in missing])
            steps = round(self.config.reset_settle_s / self.config.timestep_s)
            controls = np.repeat(ik_table(self.geometry)[missing][:, None, :], steps, axis=1)
            trajectory, sensordata = self._rollout(initial, controls)
            final = trajectory[:, -1].copy()
            final[:, 0] = 0.0  # time
            final[:, 1:3] = 0.0  # x, y
            end = sensordata[:, -1]
            sensed = sense_states(
                end[:, self._layout.foot_touch],
                end[:, self._layout.foot_position[:, 0]],
                self._neutral_x,
                self.config.contact_force_threshold_n,
            )
            for s, physics, seen in zip(missing, final, sensed, strict=True):
                physics.setflags(write=False)
                self._rest[s] = (physics, int(seen))
        physics = np.stack([self._rest[int(s)][0] for s in states])
        sensed = np.array([self._rest[int(s)][1] for s in states], dtype=np.int64)
        return physics, sensed

    def reset(self, robots: np.ndarray, states: np.ndarray) -> np.ndarray:
        """Put ``robots`` at rest at the origin in ``states``; return their sensed states."""
        robots = np.asarray(robots, dtype=np.int64)
        states = np.asarray(states, dtype=np.int64)
        if np.any((states < 0) | (states >= N_STATES)):
            raise ValueError(f"reset states must be in 0..{N_STATES - 1}")
        physics, sensed = self.rest_states(states)
        self.physics[robots] = physics
        self.commanded[robots] = states
        self.sensed[robots] = sensed
        return sensed

    def controls(self, from_states: np.ndarray, to_states: np.ndarray) -> np.ndarray:
        """Servo targets of N transitions, shape (N, K, 18)."""
        legs = state_legs_table()
        per_leg = self._controls[np.arange(N_LEGS), legs[from_states], legs[to_states]]
        return per_leg.transpose(0, 2, 1, 3).reshape(len(from_states), -1, 3 * N_LEGS)

    def step(self, actions: np.ndarray) -> Measurements:
        """Carry out one transition per robot to the commanded ``actions`` (state indices).

        A robot whose physics diverged comes back ``unstable``, its state as
        MuJoCo left it: reset it before stepping it again.
        """
        actions = np.asarray(actions, dtype=np.int64)
        if actions.shape != (self.n_robots,):
            raise ValueError(f"expected {self.n_robots} actions, got shape {actions.shape}")
        if np.any((actions < 0) | (actions >= N_STATES)):
            raise ValueError(f"actions must be states in 0..{N_STATES - 1}")
        start = self.physics
        controls = self.controls(self.commanded, actions)
        if len(self._stuck):  # stuck joints hold where they are, whatever is commanded
            controls[:, :, self._stuck] = start[:, None, 1 + 7 + self._stuck]
        trajectory, sensordata = self._rollout(start, controls)
        end_time = start[:, 0] + self.substeps_per_transition * self.config.timestep_s
        # A diverged rollout repeats its last state: time stops short of the end.
        completed = trajectory[:, -1, 0] > end_time - 0.5 * self.config.timestep_s
        nq = self.model.nq
        result = measure(
            start[:, 1 : 1 + nq],
            trajectory[:, :, 1 : 1 + nq],
            sensordata,
            actions,
            completed,
            self._layout,
            self._neutral_x,
            self.config.contact_force_threshold_n,
            self.config.body_contact_threshold_n,
            self.config.fall_tilt_deg,
        )
        self.last_trajectory = trajectory  # (N, K, nstate), for rendering
        self.physics = trajectory[:, -1].copy()
        self.commanded = actions.copy()
        self.sensed = result.sensed_state.copy()
        return result
