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
import weakref
from collections.abc import Mapping

import mujoco
import numpy as np
from mujoco import rollout

from hexagait.checkpoint import check_arrays
from hexagait.facts import ARC_WAYPOINTS, FOOTHOLD_SHARES, HOME_STATE, REST_DROP_M
from hexagait.robot.codec import N_STATES, state_legs_table
from hexagait.robot.command import WalkCommand
from hexagait.robot.footholds import candidate_footholds_m, foot_targets_m, stance_feet_move_m
from hexagait.robot.geometry import HexapodGeometry
from hexagait.robot.kinematics import leg_fk
from hexagait.robot.legs import N_LEGS, LegState
from hexagait.robot.mjcf import load_model
from hexagait.robot.tables import ik_table, transition_table
from hexagait.scenario import Physics, Scenario
from hexagait.sim.config import SimConfig
from hexagait.sim.faults import apply_faults, stuck_columns
from hexagait.sim.ground import choose_footholds, held_off_holes, sense_ground, stance_plane
from hexagait.sim.reflex import Chunking, FootReflex
from hexagait.sim.sensing import (
    Measurements,
    SensingSettings,
    SensorLayout,
    StrokeFrame,
    measure,
    sense_states,
    stroke_frame,
)
from hexagait.sim.timing import interpolation_matrix, servo_timing
from hexagait.sim.variations import (
    delay,
    foot_friction,
    latency_steps,
    set_physics,
    varied_copy,
)
from hexagait.terrain import Terrain

_FULL = mujoco.mjtState.mjSTATE_FULLPHYSICS


@functools.lru_cache(maxsize=64)
def leg_control_table(
    geometry: HexapodGeometry,
    command: WalkCommand,
    move_substeps: int,
    settle_substeps: int,
    to_command: WalkCommand | None = None,
    playback: bool = False,
) -> np.ndarray:
    """Servo targets of every leg move at every substep, shape (6, 3, 3, K, 3), read-only;
    from ``command``'s footholds to ``to_command``'s where given; with ``playback``, on
    swing arcs at one joint speed (``SimConfig.playback``)."""
    if to_command == command:
        to_command = None
    path = {"n_waypoints": ARC_WAYPOINTS, "swing": "arc"} if playback else {}
    waypoints = transition_table(geometry, command, to_command=to_command, **path).waypoints_rad
    n_waypoints = waypoints.shape[3]
    if playback:
        reached = servo_timing(waypoints)
        move = np.empty((*waypoints.shape[:3], move_substeps, waypoints.shape[4]))
        for index in np.ndindex(*waypoints.shape[:3]):
            weights = interpolation_matrix(n_waypoints, move_substeps, reached[index])
            move[index] = weights @ waypoints[index]
    else:
        weights = interpolation_matrix(n_waypoints, move_substeps)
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
        The robot and its world (geometry, leg faults, physics), the same for
        every robot unless :meth:`set_physics` gives robots physics of their own.
    seed:
        Seeds the foot-sensor noise (drawn only where the physics has some).

    Each robot walks the scenario's command unless :meth:`set_command` gives
    it another: its next transition then moves from the footholds of the
    command it was in to those of the new one.
    """

    def __init__(
        self,
        n_robots: int = 1,
        config: SimConfig | None = None,
        scenario: Scenario | None = None,
        seed: int = 0,
    ) -> None:
        if n_robots < 1:
            raise ValueError(f"n_robots must be at least 1, got {n_robots}")
        config = config or SimConfig()
        scenario = scenario or Scenario()
        self.n_robots = n_robots
        self.config = config
        self.scenario = scenario
        self.seed = seed
        self.steps = 0
        self._init_models(n_robots)
        self._init_commands(n_robots)
        self._init_rollout(n_robots)
        self.commanded = np.zeros(n_robots, dtype=np.int64)
        """The state each robot's servos were last commanded to (stuck legs pinned, masked
        landings held up): where its next transition starts."""
        self.target = np.zeros(n_robots, dtype=np.int64)
        """The state each robot was last told to go to, its stuck legs pinned: what its
        policy commanded, before any landing was masked."""
        self.sensed = np.zeros(n_robots, dtype=np.int64)
        self.reflex: FootReflex | None = None
        if config.reflex_on(scenario.terrain.flat):
            self.reflex = FootReflex(
                scenario.geometry, n_robots, self._standing_press_m(), config.playback
            )
        self.reset(np.arange(n_robots), np.zeros(n_robots, dtype=np.int64))

    def _init_models(self, n_robots: int) -> None:
        """Build the scenario's model (options, faults and terrain, nominal physics), shared
        by every robot, and each robot's physics taken from the scenario's.

        Models are cached by terrain (:meth:`_built_for`, :meth:`_model_for`),
        so that robots given ground or physics of their own later compile each
        scene once.
        """
        scenario = self.scenario
        self._built_of: dict[Terrain, mujoco.MjModel] = {}
        self._shared_of: dict[Terrain, mujoco.MjModel] = {}
        self._built = self._built_for(scenario.terrain)
        self.model = self._model_for(scenario.terrain, scenario.physics)
        self.physics_of: list[Physics] = [scenario.physics] * n_robots
        self.terrain_of: list[Terrain] = [scenario.terrain] * n_robots
        self._models = [self.model] * n_robots
        self._private_of: list[Terrain | None] = [None] * n_robots
        """The terrain of each robot's own model (physics of its own), or None: shared."""
        self._latency = np.full(n_robots, latency_steps(scenario.physics, self.config.timestep_s))
        self._noise_n = np.full(n_robots, scenario.physics.sensor_noise_n)
        self._height_noise_m = np.full(n_robots, scenario.physics.height_noise_m)
        self._foot_friction = np.full(n_robots, foot_friction(self.model))
        self._stuck = stuck_columns(scenario)

    def _init_commands(self, n_robots: int) -> None:
        """Set every robot walking the scenario's command on its footholds, with the sensing
        and the servo targets of that command (the fast path while all robots share it)."""
        config, scenario = self.config, self.scenario
        self.substeps_per_transition = config.substeps_per_transition
        self._layout = SensorLayout.of(self.model)
        self._frame = stroke_frame(scenario.geometry, scenario.command)
        self._controls = leg_control_table(
            scenario.geometry,
            scenario.command,
            config.move_substeps,
            config.settle_substeps,
            playback=config.playback,
        )
        self.command_of: list[WalkCommand] = [scenario.command] * n_robots
        self._footing_of: list[WalkCommand] = [scenario.command] * n_robots
        self._uniform = True
        self._twists: np.ndarray | None = None

    def _init_rollout(self, n_robots: int) -> None:
        """Set up the rollout's threads and MuJoCo data, the rest-state cache, and each
        robot's physics state and last trajectory, all empty until the first reset."""
        self._nstate = mujoco.mj_stateSize(self.model, _FULL)
        self._threads = self.config.thread_count(n_robots)
        self._datas = [mujoco.MjData(self.model) for _ in range(self._threads)]
        self._runner: rollout.Rollout | None = None
        self._outputs: tuple[np.ndarray, np.ndarray] | None = None
        self._reading_outputs: weakref.ref[Measurements] | None = None
        """The last step's measurements, whose work and slip may be read from ``_outputs``."""
        self._rest: dict[tuple[int, Physics, WalkCommand, Terrain], tuple[np.ndarray, int]] = {}
        self.physics = np.zeros((n_robots, self._nstate))
        self.last_trajectory = np.zeros((n_robots, 0, self._nstate))
        self.last_sensordata = np.zeros((n_robots, 0, self.model.nsensordata))

    @property
    def layout(self) -> SensorLayout:
        """Where each sensor's readings lie in the sensor data."""
        return self._layout

    @property
    def geometry(self) -> HexapodGeometry:
        """The robot's dimensions (the scenario's)."""
        return self.scenario.geometry

    # Checkpoints: each robot's physics and its last commanded and sensed state.

    def state_arrays(self) -> dict[str, np.ndarray]:
        """The robots' state, for a checkpoint."""
        arrays = {
            "robot_physics": self.physics,
            "robot_commanded": self.commanded,
            "robot_sensed": self.sensed,
            "simulator_steps": np.array(self.steps, dtype=np.int64),
        }
        if self.reflex is not None:
            arrays |= self.reflex.state_arrays()
        if self.config.state == "commanded":  # what the robots know as their state
            arrays["robot_target"] = self.target
        return arrays

    def load_state(self, arrays: Mapping[str, np.ndarray], source: str = "checkpoint") -> None:
        """Take the robots' state saved by :meth:`state_arrays`, checking it first."""
        saved = arrays.get("robot_physics")
        if saved is not None and len(saved) != self.n_robots:
            raise ValueError(
                f"{source}: checkpoint has {len(saved)} robots, the run has {self.n_robots}"
            )
        shapes = {name: value.shape for name, value in self.state_arrays().items()}
        # absent from checkpoints made before sensor noise, footholds and commanded states
        for name in ("simulator_steps", "reflex_foothold", "robot_target"):
            if name not in arrays:
                shapes.pop(name, None)
        check_arrays(arrays, shapes, source)
        self.physics = arrays["robot_physics"].copy()
        self.commanded = arrays["robot_commanded"].copy()
        self.target = arrays.get("robot_target", self.commanded).copy()
        self.sensed = arrays["robot_sensed"].copy()
        self.steps = int(arrays.get("simulator_steps", 0))
        if self.reflex is not None:
            self.reflex.load_state(arrays)

    # Physics of each robot ------------------------------------------------------

    def set_physics(self, robots: np.ndarray, variations: list[Physics]) -> None:
        """Give ``robots`` physics of their own (from their next transition or reset on)."""
        for robot, physics in zip(np.asarray(robots).tolist(), variations, strict=True):
            self.physics_of[robot] = physics
            self._latency[robot] = latency_steps(physics, self.config.timestep_s)
            self._noise_n[robot] = physics.sensor_noise_n
            self._height_noise_m[robot] = physics.height_noise_m
            self._assign_model(robot)

    def set_terrain(self, robots: np.ndarray, terrains: list[Terrain]) -> None:
        """Give ``robots`` ground of their own, from their next reset on (a terrain
        curriculum's tiles). Every robot of one simulator walks a heightfield, or every
        one the plane: their models must share one layout."""
        for robot, terrain in zip(np.asarray(robots).tolist(), terrains, strict=True):
            if terrain.flat != self.scenario.terrain.flat:
                raise ValueError(
                    f"terrain {terrain} for a simulator built on {self.scenario.terrain}: "
                    "robots of one simulator all walk a heightfield or all the plane"
                )
            self.terrain_of[robot] = terrain
            self._assign_model(robot)

    def _built_for(self, terrain: Terrain) -> mujoco.MjModel:
        """The scene on ``terrain`` with the options and faults, nominal physics (cached)."""
        if terrain not in self._built_of:
            built = load_model(self.geometry, self.config.timestep_s, terrain)
            self.config.apply(built)
            apply_faults(built, self.scenario)
            self._built_of[terrain] = built
        return self._built_of[terrain]

    def _model_for(self, terrain: Terrain, physics: Physics) -> mujoco.MjModel:
        """A model on ``terrain`` in ``physics``: shared when the physics is the scenario's."""
        if physics != self.scenario.physics:
            return varied_copy(self._built_for(terrain), physics)
        if terrain not in self._shared_of:
            self._shared_of[terrain] = varied_copy(self._built_for(terrain), physics)
        return self._shared_of[terrain]

    def _assign_model(self, robot: int) -> None:
        """Point ``robot`` at the model of its terrain and physics; a robot with physics of
        its own keeps its own copy, changed in place while its terrain stays."""
        terrain, physics = self.terrain_of[robot], self.physics_of[robot]
        if physics == self.scenario.physics:
            self._models[robot] = self._model_for(terrain, physics)
            self._private_of[robot] = None
        elif self._private_of[robot] == terrain:
            set_physics(self._models[robot], self._built_for(terrain), physics)
        else:
            self._models[robot] = self._model_for(terrain, physics)
            self._private_of[robot] = terrain
        self._foot_friction[robot] = foot_friction(self._models[robot])

    # Walking command of each robot ------------------------------------------------

    def set_command(
        self, robots: np.ndarray, commands: list[WalkCommand], standing: bool = False
    ) -> None:
        """Give ``robots`` walking commands of their own, from their next transition or reset;
        with ``standing``, their legs are on the new footholds already (a restored checkpoint)."""
        for robot, command in zip(np.asarray(robots).tolist(), commands, strict=True):
            self.command_of[robot] = command
            if standing:
                self._footing_of[robot] = command
        self._update_uniform()
        self._twists = None  # computed again when asked for

    @property
    def command_twists(self) -> np.ndarray:
        """Each robot's walking command as ``(vx, vy, yaw)``, shape (N, 3), read-only."""
        if self._twists is None:
            twists = np.array([[c.vx, c.vy, c.yaw] for c in self.command_of])
            twists.setflags(write=False)
            self._twists = twists
        return self._twists

    def _update_uniform(self) -> None:
        """Whether every robot walks the scenario's command on its footholds (the fast path)."""
        own = self.scenario.command
        self._uniform = all(c == own for c in self.command_of) and all(
            f == own for f in self._footing_of
        )

    def _table(self, start: WalkCommand, end: WalkCommand) -> np.ndarray:
        if start == end == self.scenario.command:
            return self._controls
        config = self.config
        return leg_control_table(
            self.geometry,
            start,
            config.move_substeps,
            config.settle_substeps,
            end,
            config.playback,
        )

    def _frame_of(self, robots: np.ndarray) -> StrokeFrame:
        if self._uniform:
            return self._frame
        commands = [self.command_of[r] for r in robots.tolist()]
        return StrokeFrame.stack([stroke_frame(self.geometry, c) for c in commands])

    # Pickling: the rollout thread pool is rebuilt on first use.
    def __getstate__(self) -> dict[str, object]:
        state = self.__dict__.copy()
        state["_runner"] = None
        state["_outputs"] = None
        state["_reading_outputs"] = None  # a copy's outputs are its own
        return state

    def close(self) -> None:
        """Stop the rollout threads."""
        if self._runner is not None:
            self._runner.close()
            self._runner = None

    def _rollout(
        self,
        models: list[mujoco.MjModel],
        initial: np.ndarray,
        controls: np.ndarray,
        reuse: bool = False,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Roll out; with ``reuse``, into the same output arrays every call.

        A transition's trajectories are megabytes; allocating them anew every
        step let glibc's heap grow in a long run (docs/performance.md, the soak).
        The arrays are valid until the next reusing call, which first settles
        the deferred work and slip of the measurements read from them, where
        those are still held.
        """
        if self._runner is None:
            self._runner = rollout.Rollout(nthread=self._threads)
        initial = np.ascontiguousarray(initial, dtype=np.float64)
        controls = np.ascontiguousarray(controls, dtype=np.float64)
        shape = (len(initial), controls.shape[1])
        expected = (len(models), self._nstate, (*shape, self.model.nu))
        if (shape[0], initial.shape[1], controls.shape) != expected:
            raise ValueError(
                f"a rollout takes a model and a state a robot and controls (robots, steps, "
                f"{self.model.nu}); got {len(models)} models, states {initial.shape}, controls "
                f"{controls.shape}"
            )
        if reuse:
            held = None if self._reading_outputs is None else self._reading_outputs()
            if held is not None:  # its work and slip are still to be read from the arrays
                held.work.settle()
            if self._outputs is None or self._outputs[0].shape[:2] != shape:
                self._outputs = self._trajectory_arrays(shape)
            state, sensordata = self._outputs
        else:
            state, sensordata = self._trajectory_arrays(shape)
        # Shapes and types checked above: the wrapper's own checks copy every input again
        # (np.tile, even where nothing is tiled), a millisecond a 64-robot transition.
        self._runner.rollout(
            models, self._datas, initial, controls, skip_checks=True, nstep=shape[1],
            state=state, sensordata=sensordata,
        )  # fmt: skip
        return state, sensordata

    def _trajectory_arrays(self, shape: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
        """Empty trajectories of the full physics state and of the sensors, (N, K, ...)."""
        return np.empty((*shape, self._nstate)), np.empty((*shape, self.model.nsensordata))

    def _pose_state(self, state: int, command: WalkCommand) -> np.ndarray:
        """Full physics state in a state's pose, the body just above its nominal height
        (on its belly when no foot is down), at rest: the start of a reset's settle."""
        data = self._datas[0]
        mujoco.mj_resetData(self.model, data)
        data.qpos[7:] = ik_table(self.geometry, command)[state]
        legs = state_legs_table()[state]
        g = self.geometry
        height = g.body_height_m if np.any(legs) else g.body_thickness_m / 2
        data.qpos[2] = height + REST_DROP_M
        out = np.empty(self._nstate)
        mujoco.mj_getState(self.model, data, out, _FULL)
        return out

    def _standing_press_m(self) -> float:
        """How far below its foot a standing leg's target lies: the robot at rest with every
        foot down (the ``home`` state), its feet against their targets, in the mean."""
        rest, _ = self.rest_states(np.array([HOME_STATE]))
        angles = rest[0, 1 + 7 : 1 + self.model.nq]
        targets = ik_table(self.geometry, self.scenario.command)[HOME_STATE]
        feet = [leg_fk(self.geometry, leg, angles[3 * leg : 3 * leg + 3]) for leg in range(N_LEGS)]
        aimed = [
            leg_fk(self.geometry, leg, targets[3 * leg : 3 * leg + 3]) for leg in range(N_LEGS)
        ]
        return float(np.mean([f[2] - a[2] for f, a in zip(feet, aimed, strict=True)]))

    def rest_states(
        self,
        states: np.ndarray,
        physics: list[Physics] | None = None,
        commands: list[WalkCommand] | None = None,
        terrains: list[Terrain] | None = None,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Physics states (M, nstate) at rest at the origin in each state's pose, and their sensing.

        Each is the pose held for ``reset_settle_s`` from just above the floor,
        then moved to x = y = 0 and time 0, in the scenario's physics, command
        and terrain or the given ``physics``, ``commands`` and ``terrains`` (one
        per state); computed once per combination and cached.
        """
        states = np.asarray(states, dtype=np.int64)
        physics = physics or [self.scenario.physics] * len(states)
        commands = commands or [self.scenario.command] * len(states)
        terrains = terrains or [self.scenario.terrain] * len(states)
        keys = [
            (int(s), p, c, t)
            for s, p, c, t in zip(states, physics, commands, terrains, strict=True)
        ]
        missing = sorted(set(keys) - self._rest.keys(), key=lambda k: (k[0], *map(str, k[1:])))
        if missing:
            initial = np.stack([self._pose_state(s, c) for s, _, c, _ in missing])
            steps = round(self.config.reset_settle_s / self.config.timestep_s)
            poses = np.stack([ik_table(self.geometry, c)[s] for s, _, c, _ in missing])
            controls = np.repeat(poses[:, None, :], steps, axis=1)
            models = [self._model_for(t, p) for _, p, _, t in missing]
            trajectory, sensordata = self._rollout(models, initial, controls)
            final = trajectory[:, -1].copy()
            final[:, 0] = 0.0  # time
            final[:, 1:3] = 0.0  # x, y
            end = sensordata[:, -1]
            sensed = sense_states(
                end[:, self._layout.foot_touch],
                end[:, self._layout.foot_position[:, :2]],
                StrokeFrame.stack([stroke_frame(self.geometry, c) for _, _, c, _ in missing]),
                self.config.contact_force_threshold_n,
            )
            for key, rest, seen in zip(missing, final, sensed, strict=True):
                rest.setflags(write=False)
                self._rest[key] = (rest, int(seen))
        rests = np.stack([self._rest[key][0] for key in keys])
        sensed = np.array([self._rest[key][1] for key in keys], dtype=np.int64)
        return rests, sensed

    @property
    def observed(self) -> np.ndarray:
        """Each robot's state as it knows it (N,), read-only: the sensed state, or with
        ``SimConfig.state = "commanded"`` the target it was last told to go to
        (:attr:`target`: a landing the mask held up is the reflex's, as a foot that
        slipped is the sensors')."""
        states = self.target if self.config.state == "commanded" else self.sensed
        view = states.view()
        view.setflags(write=False)
        return view

    def reset(self, robots: np.ndarray, states: np.ndarray) -> np.ndarray:
        """Put ``robots`` at rest at the origin in ``states``; return their states as they
        know them (:attr:`observed`)."""
        robots = np.asarray(robots, dtype=np.int64)
        states = np.asarray(states, dtype=np.int64)
        if np.any((states < 0) | (states >= N_STATES)):
            raise ValueError(f"reset states must be in 0..{N_STATES - 1}")
        states = self.scenario.pin(states)  # a leg stuck in a state rests there
        commands = [self.command_of[r] for r in robots.tolist()]
        physics, sensed = self.rest_states(
            states,
            [self.physics_of[r] for r in robots.tolist()],
            commands,
            [self.terrain_of[r] for r in robots.tolist()],
        )
        for robot, command in zip(robots.tolist(), commands, strict=True):
            self._footing_of[robot] = command
        self._update_uniform()
        if self.reflex is not None:
            self.reflex.reset(robots, state_legs_table()[states], commands)
        self.physics[robots] = physics
        self.commanded[robots] = states
        self.target[robots] = states
        self.sensed[robots] = sensed
        return self.observed[robots]

    def _checked_actions(self, actions: np.ndarray) -> np.ndarray:
        """Actions (N,) as state indices, refused in one sentence where they are not."""
        actions = np.asarray(actions, dtype=np.int64)
        if actions.shape != (self.n_robots,):
            raise ValueError(f"expected {self.n_robots} actions, got shape {actions.shape}")
        if np.any((actions < 0) | (actions >= N_STATES)):
            raise ValueError(f"actions must be states in 0..{N_STATES - 1}")
        return actions

    def _checked_footholds(self, footholds: np.ndarray) -> np.ndarray:
        """Foothold choices (N, 6) as integers, refused where they cannot be carried out."""
        chosen = np.asarray(footholds)
        k = len(FOOTHOLD_SHARES)
        if chosen.shape != (self.n_robots, N_LEGS) or not np.issubdtype(chosen.dtype, np.integer):
            raise ValueError(f"footholds are integers of shape ({self.n_robots}, {N_LEGS})")
        if np.any((chosen < 0) | (chosen >= k)):
            raise ValueError(f"footholds are choices in 0..{k - 1} (FOOTHOLD_SHARES)")
        if self.reflex is None and chosen.any():
            raise ValueError("footholds other than the paper's need the landing reflex")
        return chosen

    def _add_sensor_noise(self, sensordata: np.ndarray) -> None:
        """Noise on the foot touch readings the state is sensed from (the last substep's).

        Drawn from a counter-based generator keyed by the seed and the step
        count, so that a resumed run draws what an uninterrupted one would.
        """
        noisy = np.flatnonzero(self._noise_n)
        if not len(noisy):
            return
        rng = np.random.Generator(np.random.Philox(key=self.seed, counter=[0, 0, 0, self.steps]))
        draws = rng.standard_normal((self.n_robots, len(self._layout.foot_touch)))[noisy]
        sensordata[noisy[:, None], -1, self._layout.foot_touch[None, :]] += (
            self._noise_n[noisy, None] * draws
        )

    def controls(
        self,
        from_states: np.ndarray,
        to_states: np.ndarray,
        footings: list[tuple[WalkCommand, WalkCommand]] | None = None,
    ) -> np.ndarray:
        """Servo targets of N transitions, shape (N, K, 18); each from the footholds of a
        command to those of another where ``footings`` gives them (the scenario's otherwise)."""
        legs = state_legs_table()
        src, dst = legs[from_states], legs[to_states]
        if footings is None or all(f == (self.scenario.command,) * 2 for f in footings):
            per_leg = self._controls[np.arange(N_LEGS), src, dst]
        else:
            per_leg = np.stack(
                [
                    self._table(*footing)[np.arange(N_LEGS), src[i], dst[i]]
                    for i, footing in enumerate(footings)
                ]
            )
        return per_leg.transpose(0, 2, 1, 3).reshape(len(from_states), -1, 3 * N_LEGS)

    def _as_carried_out(self, controls: np.ndarray) -> np.ndarray:
        """Controls (N, K, 18) as the servos carry them out: late where commands arrive late,
        and stuck joints holding where they are, whatever is commanded."""
        for robot in np.flatnonzero(self._latency):
            held = ik_table(self.geometry, self._footing_of[robot])[self.commanded[robot]]
            controls[robot] = delay(controls[robot], held, int(self._latency[robot]))
        if len(self._stuck):
            controls[:, :, self._stuck] = self.physics[:, None, 1 + 7 + self._stuck]
        return controls

    # Ground where the feet land ------------------------------------------------------

    def ground_ahead(self, actions: np.ndarray) -> np.ndarray:
        """What each robot senses under every candidate foothold of the states ``actions``
        commands (N, 6, K) int8 (``hexagait.sim.ground.Ground``), where they will be once
        the transition's stance moves are done.

        The body's move is foreseen from the stance feet (on the ground before and
        after): it goes against their mean move in its frame. The height noise is
        drawn from a counter-based generator keyed by the seed and the step count,
        apart from the touch noise, so that a resumed run senses what an
        uninterrupted one would.
        """
        actions = self._checked_actions(actions)
        legs = state_legs_table()
        src, dst = legs[self.commanded], legs[self.scenario.pin(actions)]
        commands = self.command_of
        unique = {
            c: (foot_targets_m(self.geometry, c), candidate_footholds_m(self.geometry, c))
            for c in set(commands)
        }
        targets = np.stack([unique[c][0] for c in commands])  # (N, 6, 3, 3)
        candidates = np.stack([unique[c][1] for c in commands])  # (N, 6, 3, K, 3)
        rows, columns = np.arange(self.n_robots)[:, None], np.arange(N_LEGS)[None, :]
        body_move = stance_feet_move_m(targets, targets, src, dst)
        footholds = candidates[rows, columns, dst] - body_move[:, None, None, :]
        if self.reflex is not None:
            feet_m, support = self.reflex.feet_m, self.reflex.support
        else:  # the plane: the commanded feet stand on it
            feet_m, support = targets[rows, columns, src], src != LegState.LIFTED
        qpos = self.physics[:, 1:8]
        plane = stance_plane(list(self.terrain_of), qpos, feet_m, support, self.geometry)
        # A stream of its own: word 0 is 0 in the touch noise's and the env's draws.
        rng = np.random.Generator(np.random.Philox(key=self.seed, counter=[1, 0, 0, self.steps]))
        return sense_ground(
            list(self.terrain_of),
            qpos,
            footholds,
            plane,
            self.geometry,
            list(commands),
            self._height_noise_m,
            rng,
        )

    def _reflex_step(
        self, driven: np.ndarray, footholds: np.ndarray | None
    ) -> tuple[np.ndarray, np.ndarray]:
        """One transition in chunks, the landing feet finding the floor between them."""
        assert self.reflex is not None
        legs = state_legs_table()
        state = self.physics
        carried: np.ndarray | None = None

        def run(controls: np.ndarray, part: slice, revised: bool) -> tuple[np.ndarray, np.ndarray]:
            nonlocal state, carried
            if carried is None or revised:  # late and stuck as the servos carry them out
                carried = self._as_carried_out(controls.copy())
            trajectory, sensordata = self._rollout(self._models, state, carried[:, part])
            state = trajectory[:, -1]
            return trajectory, sensordata

        return self.reflex.transition(
            legs[self.commanded],
            legs[driven],
            list(self.command_of),
            Chunking(
                self.config.move_substeps, self.config.settle_substeps, self.config.timestep_s
            ),
            run,
            self._layout.foot_touch,
            self._layout.foot_position,
            self.config.contact_force_threshold_n,
            footholds,
        )

    def step(self, actions: np.ndarray, footholds: np.ndarray | None = None) -> Measurements:
        """Carry out one transition per robot to the commanded ``actions`` (state indices).

        Each landing foot goes to the foothold ``footholds`` (N, 6) gives it, an
        index into ``hexagait.facts.FOOTHOLD_SHARES`` (needs the reflex); where
        not given, to the one ``SimConfig.footholds`` chooses. A robot whose
        physics diverged comes back ``unstable``, its state as MuJoCo left it:
        reset it before stepping it again.
        """
        actions = self._checked_actions(actions)
        start = self.physics
        target = self.scenario.pin(actions)  # a leg stuck in a state is driven to it
        driven, footholds = self._landings(target, footholds)
        if self.reflex is None:
            footings = (
                None if self._uniform else list(zip(self._footing_of, self.command_of, strict=True))
            )
            controls = self._as_carried_out(self.controls(self.commanded, driven, footings))
            trajectory, sensordata = self._rollout(self._models, start, controls, reuse=True)
        else:
            trajectory, sensordata = self._reflex_step(driven, footholds)
        self._add_sensor_noise(sensordata)
        self.steps += 1
        result = self._measure(start, trajectory, sensordata, actions)
        # Only the reflex-free rollout reuses its arrays: the reflex's chunks are new ones.
        self._reading_outputs = weakref.ref(result) if self.reflex is None else None
        self.last_trajectory = trajectory  # (N, K, nstate), for rendering; until the next step
        self.last_sensordata = sensordata  # (N, K, nsensordata); until the next step
        self.physics = trajectory[:, -1].copy()
        self.commanded = driven.copy()
        self.target = np.array(target, dtype=np.int64)
        if not self._uniform:  # the legs now stand on their commands' footholds
            self._footing_of = list(self.command_of)
            self._update_uniform()
        self.sensed = result.sensed_state.copy()
        return result

    def _landings(
        self, target: np.ndarray, footholds: np.ndarray | None
    ) -> tuple[np.ndarray, np.ndarray | None]:
        """The states the legs are driven to from the ``target`` states (N,), and the
        footholds the landing feet go to (N, 6), checked; None: the paper's.

        Where ``SimConfig.footholds`` chooses them and none are given, they are
        chosen from the ground ahead, and with ``masked`` a landing the ground
        cannot carry is held up (its leg stays lifted).
        """
        driven = target
        if footholds is None and self.config.footholds != "fixed" and self.reflex is not None:
            ground = self.ground_ahead(driven)
            if self.config.footholds == "masked":
                driven = held_off_holes(self.commanded, driven, ground)
            footholds = choose_footholds(ground)
        if footholds is not None:
            footholds = self._checked_footholds(footholds)
        return driven, footholds

    def _measure(
        self, start: np.ndarray, trajectory: np.ndarray, sensordata: np.ndarray, actions: np.ndarray
    ) -> Measurements:
        """Measurements of the transitions from the physics states ``start`` (N, nstate) to
        the end of ``trajectory``, the robots having been commanded ``actions``.

        A diverged rollout repeats its last state, so its time stops short of
        the transition's end: that is how a transition that did not complete is
        told apart.
        """
        config = self.config
        end_time = start[:, 0] + self.substeps_per_transition * config.timestep_s
        completed = trajectory[:, -1, 0] > end_time - 0.5 * config.timestep_s
        nq = self.model.nq
        settings = SensingSettings(
            self._layout,
            config.contact_force_threshold_n,
            config.body_contact_threshold_n,
            config.fall_tilt_deg,
            config.timestep_s,
            uneven=not self.scenario.terrain.flat,
            geometry=self.scenario.geometry,
            contact_substeps=1 if self.reflex is None else config.contact_substeps,
        )
        return measure(
            start[:, 1 : 1 + nq],
            trajectory[:, :, 1 : 1 + nq],
            sensordata,
            actions,
            completed,
            self._frame_of(np.arange(self.n_robots)),
            self._foot_friction,
            settings,
        )
