"""Gymnasium environments over the transition simulator: one robot, and N robots batched."""

from __future__ import annotations

import os
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Annotated, Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv

from hexagait import DEFAULT_MAX_EPISODE_STEPS, ENV_ID
from hexagait.checkpoint import check_arrays
from hexagait.fields import Field, check_arguments
from hexagait.reward import RewardFunction, resolve_reward, total
from hexagait.robot.command import CommandRange, WalkCommand
from hexagait.scenario import FaultSpec, Physics, Scenario
from hexagait.sim.config import SimConfig
from hexagait.sim.render import FrameRenderer, set_physics
from hexagait.sim.sensing import MEASURES, Measurements, yaw_rad_from_quat
from hexagait.sim.simulator import TransitionSimulator
from hexagait.states import N_STATES, parse_state
from hexagait.terrain import TerrainCurriculum

__all__ = ["DEFAULT_MAX_EPISODE_STEPS", "ENV_ID", "HexapodGaitEnv", "HexapodGaitVectorEnv"]


def _reset_state(options: dict[str, Any] | None) -> int:
    state = (options or {}).get("state", 0)
    if isinstance(state, str):
        return parse_state(state)
    if isinstance(state, bool) or not isinstance(state, int | np.integer):
        raise ValueError(f"options['state'] must be a state index or leg letters, got {state!r}")
    if not 0 <= state < N_STATES:
        raise ValueError(f"options['state'] {state} is out of range 0..{N_STATES - 1}")
    return int(state)


def _commands(given: object, robots: int) -> list[WalkCommand]:
    """A reset's ``options["command"]``: one command (or its text) for every robot, or one each."""
    items = [given] * robots if isinstance(given, WalkCommand | str) else list(given)  # type: ignore[call-overload]
    if len(items) != robots:
        raise ValueError(f"options['command'] must be a command or {robots} of them")
    return [c if isinstance(c, WalkCommand) else WalkCommand.parse(str(c)) for c in items]


def _twist(command: WalkCommand) -> np.ndarray:
    return np.array([command.vx, command.vy, command.yaw])


def _report_diverged_as_s0(simulator: TransitionSimulator, m: Measurements) -> None:
    """A diverged transition has no outcome to sense: report s0 at rest, where it is put back.

    Its sensed state and pose become those of s0 at rest; the caller resets it.
    """
    diverged = np.flatnonzero(m.unstable)
    if len(diverged):
        own = [simulator.physics_of[r] for r in diverged.tolist()]
        commands = [simulator.command_of[r] for r in diverged.tolist()]
        grounds = [simulator.terrain_of[r] for r in diverged.tolist()]
        physics, sensed = simulator.rest_states(
            np.zeros(len(diverged), dtype=np.int64), own, commands, grounds
        )
        qpos = physics[:, 1:8]
        m.sensed_state[diverged] = sensed
        m.x[diverged], m.y[diverged] = qpos[:, 0], qpos[:, 1]
        m.yaw_deg[diverged] = np.degrees(yaw_rad_from_quat(qpos[:, 3:7]))


def _observed(simulator: TransitionSimulator, m: Measurements) -> np.ndarray:
    """The robots' states after a step as they know them (``SimConfig.state``); a diverged
    robot's is s0's, where it is put back."""
    if simulator.config.state == "sensed":
        return m.sensed_state.copy()
    return np.where(m.unstable, 0, simulator.observed)


def _with_masks(values: dict[str, np.ndarray], mask: np.ndarray) -> dict[str, Any]:
    """A vector env's ``info``: each key with its mask ``_key`` of the robots that have it."""
    return values | {f"_{key}": mask for key in values}


def _reward_parts(
    reward: RewardFunction, m: Measurements
) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    parts = reward(m)
    return total(parts), {f"reward_{name}": value for name, value in parts.items()}


class HexapodGaitEnv(gym.Env[np.int64, np.int64]):
    """An 18-DOF hexapod that walks by commanding discrete leg states (the SiWaReL model).

    ## Description
    Each leg is LIFTED (0), FRONT (1) or BACK (2); the robot's state is the
    paper's Eq. 1 index of the six (L1, L2, L3, R1, R2, R3). An action is a
    target state: the servos move every leg along precomputed waypoints from
    its last commanded state to the target, in MuJoCo rigid-body dynamics with
    contacts, then hold the pose until the robot is at rest. The observation is
    the state the foot sensors report, which can differ from the commanded one
    (a slipping, blocked or unloaded foot).

    ## Action Space
    ``Discrete(729)``: the commanded target state.

    ## Observation Space
    ``Discrete(729)``: the sensed state (a foot is on the ground when its touch
    force exceeds ``SimConfig.contact_force_threshold_n``; FRONT or BACK by its
    position relative to its neutral point along its stroke: the body's x axis
    for the forward command); with ``SimConfig.state = "commanded"``, the
    target the servos were last commanded to (``info["sensed_state"]`` still
    reports what the feet sensed).

    ## Walking Command
    The scenario's ``command`` (``hexagait.robot.command.WalkCommand``: a body
    twist direction, as ROS's ``cmd_vel``) shapes the footholds: FRONT and
    BACK lie along each leg's stroke vector. ``reset(options={"command": C})``
    walks ``C`` for that episode, and ``steer(C)`` changes it mid-episode
    (path following does); with ``command_range``
    (``hexagait.robot.command.CommandRange``) each reset without one draws
    the episode's command from ``np_random``. The reward's progress is
    measured along it; ``info["command"]`` names it and
    ``info["command_twist"]`` gives ``(vx, vy, yaw)``, for a learner that
    follows commands.

    ## Rewards
    A pluggable function of the transition's measurements (``reward=``),
    reported in ``info`` part by part as ``reward_<part>``; the reward is their
    sum. ``"fuzzy"`` (default): the Mamdani rules of
    ``hexagait.reward.DEFAULT_RULES`` on forward progress, sideways drift,
    turning and tilt, in [-1, 1]; a fall, an unstable step or the body on the
    floor (lying there, dropped or dragged; not standing up from it) gets -1
    (parts ``reward_fuzzy`` and ``reward_floor``).
    ``"straight"``: the same rules with a stricter turn penalty
    (``STRAIGHT_RULES``). ``"crisp"``: a weighted sum of the same inputs
    (``DEFAULT_CRISP``). A path to a rule file (.toml); ``"forward"``:
    progress in strokes, -1 on a fall.

    ## Starting State
    At rest at the origin, heading +x, in ``options["state"]`` (default 0, all
    legs lifted: the body on the floor, the paper's s0).

    ## Episode End
    Terminated when the robot falls (tilt beyond ``SimConfig.fall_tilt_deg``)
    or the physics diverges (``unstable``: the simulator reports it, the env
    puts the robot back at rest in s0 and reports that as the outcome).
    Truncated after ``DEFAULT_MAX_EPISODE_STEPS`` (120 transitions, 48 s of
    robot time: the evaluation's walk) when made by ``gymnasium.make``; pass
    ``max_episode_steps`` to change it. Falls are rare (none in 6,400 random
    steps), so without a limit an episode would practically never end.

    The dynamics are deterministic: the seed of ``reset`` seeds
    ``np_random`` as Gymnasium asks, and the foot-sensor noise of a scenario
    whose physics has some (``Physics.sensor_noise_n``); nothing else depends on it.

    ## Arguments
    - ``reward``: ``"fuzzy"``, ``"straight"``, ``"crisp"``, ``"forward"``, a
      rule file's path, or a callable ``Measurements -> {part: array}``.
    - ``config``: ``SimConfig`` (transition timing, physics options, thresholds).
    - ``render_mode``: ``"rgb_array"`` (``render()`` returns the tracking
      camera's frame, MuJoCo offscreen) or ``"human"`` (MuJoCo's viewer; needs
      a display).
    - ``scenario``: ``hexagait.scenario.Scenario``, the robot and its world:
      geometry, broken legs and physics, e.g. ``Scenario.build(["L2:missing"],
      physics="friction=0.7", command="left")`` (kinds ``stuck``, ``weak`` with
      ``weak:0.3`` the torque fraction, ``missing``; physics
      ``hexagait.scenario.Physics``).
    - ``faults``: broken legs (``["L2:missing"]`` or ``"L2:missing,R1:weak"``), a shorthand for
      ``scenario=Scenario.build(faults)``.

    ``info`` holds ``x``, ``y``, ``yaw_deg``, ``dx``, ``dy``, ``forward``,
    ``sideways``, ``turn_deg``, ``progress``, ``drift``, ``turn_error_deg``,
    ``command``, ``command_twist``, ``tilt_deg``, ``height``, ``min_height``,
    ``body_contact``, ``body_on_floor``, ``sensed_state``, ``commanded_state``, ``fallen``,
    ``unstable`` and the reward's parts.

    ## Version History
    - v0: first version.
    """

    metadata: dict[str, Any] = {  # noqa: RUF012 (Gymnasium's convention)
        # MuJoCo's viewer needs a display; offscreen frames need only EGL.
        "render_modes": ["rgb_array", *(["human"] if os.environ.get("DISPLAY") else [])],
        "render_fps": 25,
    }

    def __init__(
        self,
        reward: str | RewardFunction = "fuzzy",
        config: SimConfig | None = None,
        scenario: Scenario | None = None,
        render_mode: str | None = None,
        command_range: CommandRange | None = None,
        faults: FaultSpec = None,
    ) -> None:
        check_arguments(HexapodGaitEnv.__init__, _given(locals()))
        scenario = _with_faults(scenario, faults)
        if render_mode == "human" and not os.environ.get("DISPLAY"):
            raise ValueError("render_mode='human' needs a display (DISPLAY is not set)")
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise ValueError(
                f"render_mode must be one of {', '.join(self.metadata['render_modes'])} or None, "
                f"got {render_mode!r}"
            )
        self.render_mode = render_mode
        self._frames: FrameRenderer | None = None
        self._viewer: Any = None
        self.scenario = scenario or Scenario()
        self.config = config or SimConfig()
        self.command_range = command_range
        self.reward_function = resolve_reward(reward, self.scenario.geometry)
        self.simulator = TransitionSimulator(1, self.config, self.scenario)
        self.model = self.simulator.model
        self.substeps_per_transition = self.simulator.substeps_per_transition
        self.observation_space = spaces.Discrete(N_STATES)
        self.action_space = spaces.Discrete(N_STATES)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.int64, dict[str, Any]]:
        super().reset(seed=seed)
        if seed is not None:
            self.simulator.seed = seed
        state = _reset_state(options)
        given = (options or {}).get("command")
        if given is not None:
            command = _commands(given, 1)[0]
        elif self.command_range is not None:
            command = self.command_range.draw(self.np_random)
        else:
            command = self.scenario.command
        self.simulator.set_command(np.array([0]), [command])
        observed = self.simulator.reset(np.array([0]), np.array([state]))
        qpos = self.simulator.physics[0, 1:8]
        info = {
            "x": float(qpos[0]),
            "y": float(qpos[1]),
            "yaw_deg": float(np.degrees(yaw_rad_from_quat(qpos[3:7]))),
            "sensed_state": int(self.simulator.sensed[0]),
            "commanded_state": state,
            "command": str(command),
            "command_twist": _twist(command),
        }
        return np.int64(observed[0]), info

    @property
    def command(self) -> WalkCommand:
        """The walking command the robot follows now."""
        return self.simulator.command_of[0]

    def steer(self, command: WalkCommand) -> None:
        """Walk ``command`` from the next step on (until the next reset): the next
        transition moves from the old command's footholds to the new one's."""
        self.simulator.set_command(np.array([0]), [command])

    def step(self, action: int) -> tuple[np.int64, float, bool, bool, dict[str, Any]]:
        m, observation = self.carry_out(action)
        reward, parts = _reward_parts(self.reward_function, m)
        info: dict[str, Any] = m.robot(0)
        info.update({name: float(value[0]) for name, value in parts.items()})
        info["command"] = str(self.command)
        info["command_twist"] = _twist(self.command)
        terminated = bool(m.fallen[0] or m.unstable[0])
        return observation, float(reward[0]), terminated, False, info

    def carry_out(self, action: int) -> tuple[Measurements, np.int64]:
        """:meth:`step` less its reward: the transition's measurements and the next
        observation. A walk judges its transitions afterwards, all in one batch
        (``hexagait.walk.walk_policy``): a reward is a function of each transition's own
        measurements, and one batch of a walk costs what one transition's does."""
        if not self.action_space.contains(action):
            raise ValueError(f"action must be a state in 0..{N_STATES - 1}, got {action!r}")
        m = self.simulator.step(np.array([action]))
        if m.unstable[0]:
            _report_diverged_as_s0(self.simulator, m)
            self.simulator.reset(np.array([0]), np.array([0]))
        if self.render_mode == "human":
            self.render()
        return m, np.int64(_observed(self.simulator, m)[0])

    def rewards(self, measured: Measurements) -> np.ndarray:
        """The reward of each of a walk's transitions in one batch (:meth:`carry_out`'s
        measurements, ``Measurements.stacked``): what :meth:`step` gives each, to the bit."""
        return _reward_parts(self.reward_function, measured)[0]

    def render(self) -> np.ndarray | None:
        """The robot as it is now: a frame (``rgb_array``), or the viewer updated (``human``)."""
        if self.render_mode == "rgb_array":
            if self._frames is None:
                self._frames = FrameRenderer(self.model)
            return self._frames.render(self.simulator.physics[0])
        if self.render_mode == "human":
            import mujoco.viewer

            if self._viewer is None:
                self._viewer_data = mujoco.MjData(self.model)
                self._viewer = mujoco.viewer.launch_passive(self.model, self._viewer_data)
            with self._viewer.lock():
                set_physics(self.model, self._viewer_data, self.simulator.physics[0])
            self._viewer.sync()
        return None

    def close(self) -> None:
        self.simulator.close()
        if self._viewer is not None:
            self._viewer.close()
        if self._frames is not None:
            self._frames.close()


@dataclass(frozen=True)
class VectorStep:
    """One step of the vector env as a learner takes it (:meth:`HexapodGaitVectorEnv.transition`).

    ``observations`` are the states after any same-step reset, ``reached``
    the states the transitions reached (``info["final_obs"]``'s where a robot
    was reset; the same array where none was).
    """

    measured: Measurements
    reward_parts: dict[str, np.ndarray]
    """``info``'s ``reward_<part>`` arrays."""
    command_twists: np.ndarray
    """The commands walked, (N, 3): ``info["command_twist"]``."""
    observations: np.ndarray
    reached: np.ndarray
    reward: np.ndarray
    terminated: np.ndarray
    truncated: np.ndarray


class HexapodGaitVectorEnv(VectorEnv):
    """N hexapods in one batched simulator: one ``mujoco.rollout`` call a step.

    Same dynamics, observations, rewards and ``info`` keys as
    :class:`HexapodGaitEnv`, batched: ``info`` maps each key to an array (N,).
    Robots that terminate (fall, diverge) or reach ``max_episode_steps`` are
    reset in the same step (``AutoresetMode.SAME_STEP``) to ``reset_state``;
    their last sensed state is in ``info["final_obs"]`` and their last
    ``info`` in ``info["final_info"]``, where ``info["_final_obs"]`` and
    ``info["_final_info"]`` are true. Every key ``k`` has its mask ``_k``, as
    Gymnasium's vector envs write them. Actions are integer states, checked
    as the single env checks them.

    Physics: every robot has the scenario's, unless ``reset`` is given
    ``options["physics"]`` (a ``Physics`` a robot), or ``randomize_physics``
    draws each robot's anew at every episode start from the documented
    ranges (``hexagait.scenario.PHYSICS_RANGES``: domain randomisation). A
    draw depends only on the seed, the robot and its episode count.

    Walking command: the scenario's, unless ``reset`` is given
    ``options["command"]`` (a ``WalkCommand`` or its text, or one a robot),
    for that reset's episodes, or ``command_range`` draws each robot's anew
    at every episode start (from the seed, the robot and its episode count,
    so a restored checkpoint draws the same). ``info["command_twist"]`` (N, 3)
    holds each robot's ``(vx, vy, yaw)``.

    Ground: the scenario's, unless ``terrain_curriculum`` gives each robot
    tiles of its own, level by level (``hexagait.terrain.TerrainCurriculum``:
    a robot's tile and level depend only on the seed, the robot, its episode
    count and how far it walked); the episodes need ``max_episode_steps``.
    """

    metadata: dict[str, Any] = {  # noqa: RUF012 (Gymnasium's convention)
        "render_modes": [],
        "autoreset_mode": AutoresetMode.SAME_STEP,
    }

    def __init__(
        self,
        num_envs: Annotated[int, Field(ge=1)] = 1,
        reward: str | RewardFunction = "fuzzy",
        config: SimConfig | None = None,
        scenario: Scenario | None = None,
        reset_state: Annotated[int, Field(ge=0, lt=N_STATES)] = 0,
        max_episode_steps: Annotated[int, Field(ge=1)] | None = None,
        randomize_physics: bool = False,
        command_range: CommandRange | None = None,
        terrain_curriculum: TerrainCurriculum | None = None,
        faults: FaultSpec = None,
    ) -> None:
        check_arguments(HexapodGaitVectorEnv.__init__, _given(locals()))
        scenario = _with_faults(scenario, faults)
        if terrain_curriculum is not None and not max_episode_steps:
            raise ValueError(
                "a terrain curriculum moves robots between levels at episode ends: "
                "give the episodes a length (max_episode_steps, a horizon)"
            )
        self.num_envs = num_envs
        self.randomize_physics = randomize_physics
        self.command_range = command_range
        self.terrain_curriculum = terrain_curriculum
        self.terrain_levels = np.zeros(num_envs, dtype=np.int64)
        self.episodes = np.zeros(num_envs, dtype=np.int64)
        self._physics_seed = 0
        self.scenario = scenario or Scenario()
        self.config = config or SimConfig()
        self.reward_function = resolve_reward(reward, self.scenario.geometry)
        self.reset_state = _reset_state({"state": reset_state})
        self.max_episode_steps = max_episode_steps
        built_on = self.scenario
        if terrain_curriculum is not None:  # heightfields all: the first kind's level 0
            built_on = built_on.with_terrain(terrain_curriculum.tile(0, 0, 0, 0))
        self.simulator = TransitionSimulator(num_envs, self.config, built_on)
        self.model = self.simulator.model
        self.substeps_per_transition = self.simulator.substeps_per_transition
        self.single_observation_space = spaces.Discrete(N_STATES)
        self.single_action_space = spaces.Discrete(N_STATES)
        self.observation_space = spaces.MultiDiscrete(np.full(num_envs, N_STATES))
        self.action_space = spaces.MultiDiscrete(np.full(num_envs, N_STATES))
        self.episode_steps = np.zeros(num_envs, dtype=np.int64)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        if seed is not None:
            self.simulator.seed = self._physics_seed = seed
        state = _reset_state({"state": (options or {}).get("state", self.reset_state)})
        robots = np.arange(self.num_envs)
        if self._draws:
            self.episodes[:] = 0
        given = (options or {}).get("physics")
        if given is not None:
            given = [given] * self.num_envs if isinstance(given, Physics) else list(given)
            if len(given) != self.num_envs or not all(isinstance(p, Physics) for p in given):
                raise ValueError(f"options['physics'] must be a Physics or {self.num_envs} of them")
            self.simulator.set_physics(robots, given)
        elif self.randomize_physics:
            self._draw_physics(robots)
        else:  # a physics option holds for the reset it was given to
            self.simulator.set_physics(robots, [self.scenario.physics] * self.num_envs)
        command = (options or {}).get("command")  # like physics: for this reset only
        if command is not None:
            self.simulator.set_command(robots, _commands(command, self.num_envs))
        elif self.command_range is not None:
            self._draw_commands(robots)
        else:
            self.simulator.set_command(robots, [self.scenario.command] * self.num_envs)
        if self.terrain_curriculum is not None:
            self.terrain_levels[:] = 0
            self._draw_terrain(robots)
        observed = self.simulator.reset(robots, np.full(self.num_envs, state))
        self.episode_steps[:] = 0
        return observed.copy(), {"sensed_state": self.simulator.sensed.copy()}

    def step(
        self, actions: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        step = self.transition(actions)
        values = {name: getattr(step.measured, name) for name in MEASURES} | step.reward_parts
        values["command_twist"] = step.command_twists
        info = _with_masks(values, np.ones(self.num_envs, dtype=bool))
        done = step.terminated | step.truncated
        if np.any(done):
            info["final_obs"] = step.reached
            info["_final_obs"] = done
            info["final_info"] = _with_masks({k: v.copy() for k, v in values.items()}, done)
            info["_final_info"] = done
        return step.observations, step.reward, step.terminated, step.truncated, info

    def transition(self, actions: np.ndarray) -> VectorStep:
        """:meth:`step` less its ``info``: what a learner needs of a step, without reading
        every measure (the servos' work and the feet's slip are computed where read)."""
        actions = np.asarray(actions)
        if actions.dtype.kind not in "iu" or not self.action_space.contains(actions):
            raise ValueError(
                f"actions must be {self.num_envs} integer states in 0..{N_STATES - 1}, "
                f"got {actions!r}"
            )
        m = self.simulator.step(actions)
        _report_diverged_as_s0(self.simulator, m)  # diverged robots terminate: reset below
        reward, parts = _reward_parts(self.reward_function, m)
        self.episode_steps += 1
        terminated = m.fallen | m.unstable
        truncated = (
            np.zeros(self.num_envs, dtype=bool)
            if self.max_episode_steps is None
            else (self.episode_steps >= self.max_episode_steps) & ~terminated
        )
        twists = self.simulator.command_twists  # those walked: new episodes may draw others
        observations = _observed(self.simulator, m)
        reached = observations
        done = terminated | truncated
        if np.any(done):
            reached = observations.copy()
            robots = np.flatnonzero(done)
            self._start_episodes(robots, m)
            observations[robots] = self.simulator.reset(
                robots, np.full(len(robots), self.reset_state)
            )
            self.episode_steps[robots] = 0
        return VectorStep(m, parts, twists, observations, reached, reward, terminated, truncated)

    def _start_episodes(self, robots: np.ndarray, m: Measurements) -> None:
        """Draw what the new episodes of ``robots`` walk on, ahead of their reset."""
        if self.terrain_curriculum is not None:
            self._move_levels(robots, m.x[robots])
        if self._draws:
            self.episodes[robots] += 1
        if self.terrain_curriculum is not None:
            self._draw_terrain(robots)
        if self.randomize_physics:
            self._draw_physics(robots)
        if self.command_range is not None:
            self._draw_commands(robots)

    @property
    def _draws(self) -> bool:
        """Whether robots draw something anew every episode (counted in ``episodes``)."""
        return (
            self.randomize_physics
            or self.command_range is not None
            or self.terrain_curriculum is not None
        )

    def _generator(self, draw: int, robot: int) -> np.random.Generator:
        """The generator of one draw (``draw`` names what is drawn) of a robot's episode."""
        counter = [0, draw, self.episodes[robot], robot]
        return np.random.Generator(np.random.Philox(key=self._physics_seed, counter=counter))

    def _move_levels(self, robots: np.ndarray, walked_m: np.ndarray) -> None:
        """Each finished robot's next curriculum level, from how far its episode got."""
        assert self.terrain_curriculum is not None
        for r, walked in zip(robots.tolist(), walked_m.tolist(), strict=True):
            self.terrain_levels[r] = self.terrain_curriculum.next_level(
                int(self.terrain_levels[r]),
                walked,
                int(self.episode_steps[r]),
                self._generator(3, r),
            )

    def _draw_terrain(self, robots: np.ndarray) -> None:
        """Each robot's tile for its current episode, at its curriculum level."""
        curriculum = self.terrain_curriculum
        assert curriculum is not None
        tiles = [
            curriculum.tile(
                r,
                int(self.terrain_levels[r]),
                int(self._generator(2, r).integers(curriculum.draws)),
                self._physics_seed,
            )
            for r in robots.tolist()
        ]
        self.simulator.set_terrain(robots, tiles)

    def _draw_commands(self, robots: np.ndarray, standing: bool = False) -> None:
        """Each robot's walking command for its current episode, from ``command_range``."""
        assert self.command_range is not None
        draws = [self.command_range.draw(self._generator(1, r)) for r in robots.tolist()]
        self.simulator.set_command(robots, draws, standing)

    def _draw_physics(self, robots: np.ndarray) -> None:
        """Each robot's physics for its current episode, from the documented ranges."""
        own = self.scenario.physics
        draws = [Physics.draw(self._generator(0, r), own) for r in robots.tolist()]
        self.simulator.set_physics(robots, draws)

    def state_arrays(self) -> dict[str, np.ndarray]:
        """The robots' physics and the episode counters, for a checkpoint."""
        return {
            **self.simulator.state_arrays(),
            "episode_steps": self.episode_steps,
            "episode_count": self.episodes,
            **({"terrain_level": self.terrain_levels} if self.terrain_curriculum else {}),
        }

    def load_state(self, arrays: Mapping[str, np.ndarray], source: str = "checkpoint") -> None:
        """Take the state saved by :meth:`state_arrays`, checking it first."""
        self.simulator.load_state(arrays, source)
        shapes = {"episode_steps": self.episode_steps.shape, "episode_count": self.episodes.shape}
        if "episode_count" not in arrays:  # checkpoints written before domain randomisation
            shapes.pop("episode_count")
        check_arrays(arrays, shapes, source)
        self.episode_steps = arrays["episode_steps"].copy()
        self.episodes = arrays.get("episode_count", np.zeros_like(self.episodes)).copy()
        if self.terrain_curriculum is not None:
            check_arrays(arrays, {"terrain_level": self.terrain_levels.shape}, source)
            self.terrain_levels = arrays["terrain_level"].copy()
            self._draw_terrain(np.arange(self.num_envs))
        if self.randomize_physics:
            self._draw_physics(np.arange(self.num_envs))
        if self.command_range is not None:  # drawn again, as the episode counts say
            self._draw_commands(np.arange(self.num_envs), standing=True)

    def close_extras(self, **kwargs: Any) -> None:
        self.simulator.close()


def _given(arguments: dict[str, Any]) -> dict[str, Any]:
    """An ``__init__``'s arguments, without ``self`` (for ``check_arguments``)."""
    return {name: value for name, value in arguments.items() if name != "self"}


def _with_faults(scenario: Scenario | None, faults: FaultSpec) -> Scenario | None:
    """The scenario an environment is given, or the one its ``faults`` shorthand builds."""
    if faults is None:
        return scenario
    if scenario is not None:
        raise ValueError(
            "give the broken legs as scenario=Scenario.build(faults) or as faults=, not both"
        )
    return Scenario.build(faults)  # a list, or "L2:missing,R1:weak"
