"""Stable-Baselines3 on the batched simulator: one SB3 ``VecEnv`` over N robots in one rollout.

SB3 refuses Gymnasium's vector envs, and its own ``DummyVecEnv`` would step N
single environments one after another, each its own ``mujoco.rollout`` call.
:class:`HexapodSB3VecEnv` gives SB3 the batched :class:`HexapodGaitVectorEnv`
instead: one rollout call for all robots a step. Install with
``pip install 'hexagait[sb3]'``.

    from stable_baselines3 import DQN
    from hexagait.sb3 import HexapodSB3VecEnv

    model = DQN("MlpPolicy", HexapodSB3VecEnv(num_envs=64)).learn(100_000)
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from hexagait import DEFAULT_MAX_EPISODE_STEPS
from hexagait.env import HexapodGaitVectorEnv

try:
    from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvIndices
except ImportError as exc:  # an optional extra: say how to get it
    raise ImportError("hexagait.sb3 needs Stable-Baselines3: pip install 'hexagait[sb3]'") from exc


class HexapodSB3VecEnv(VecEnv):
    """SB3's vector-env interface over one :class:`HexapodGaitVectorEnv`.

    Parameters
    ----------
    num_envs:
        Robots simulated together.
    max_episode_steps:
        Transitions after which a robot's episode is truncated (SB3 logs an
        episode only when it ends; falls are rare).
    **env_kwargs:
        The vector env's other arguments (``reward``, ``config``, ``scenario``,
        ``reset_state``).

    Episodes end as SB3 expects: a robot that terminates or is truncated is
    reset in the same step, its last observation in
    ``info["terminal_observation"]`` and ``info["TimeLimit.truncated"]`` set
    for a truncation.
    """

    def __init__(
        self,
        num_envs: int = 64,
        max_episode_steps: int | None = DEFAULT_MAX_EPISODE_STEPS,
        **env_kwargs: Any,
    ) -> None:
        self.venv = HexapodGaitVectorEnv(
            num_envs=num_envs, max_episode_steps=max_episode_steps, **env_kwargs
        )
        super().__init__(
            num_envs, self.venv.single_observation_space, self.venv.single_action_space
        )
        self._actions = np.zeros(num_envs, dtype=np.int64)

    def reset(self) -> np.ndarray:
        """Every robot at rest in the reset state (s0 unless chosen otherwise)."""
        seed = self._seeds[0] if self._seeds and self._seeds[0] is not None else None
        observations, _ = self.venv.reset(seed=seed)
        self._reset_seeds()
        return observations.copy()

    def step_async(self, actions: np.ndarray) -> None:
        """Take the robots' actions (target states) for :meth:`step_wait`."""
        self._actions = np.asarray(actions, dtype=np.int64).reshape(self.num_envs)

    def step_wait(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[dict[str, Any]]]:
        """One batched transition: observations, rewards, dones and one info a robot."""
        observations, rewards, terminated, truncated, info = self.venv.step(self._actions)
        dones = terminated | truncated
        infos: list[dict[str, Any]] = [
            {"TimeLimit.truncated": bool(truncated[i] and not terminated[i])}
            for i in range(self.num_envs)
        ]
        for i in np.flatnonzero(dones):
            infos[i]["terminal_observation"] = info["final_obs"][i]
        return observations.copy(), rewards.astype(np.float32), dones, infos

    def close(self) -> None:
        """Stop the rollout threads."""
        self.venv.close()

    # SB3 asks its sub-environments for attributes; here all robots share one env.

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        """The vector env's attribute, once for each robot asked about."""
        return [getattr(self.venv, attr_name)] * len(self._get_indices(indices))

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        """Set an attribute of the one vector env."""
        setattr(self.venv, attr_name, value)

    def env_method(
        self, method_name: str, *method_args: Any, indices: VecEnvIndices = None, **kwargs: Any
    ) -> list[Any]:
        """Call a method of the one vector env, once."""
        result = getattr(self.venv, method_name)(*method_args, **kwargs)
        return [result] * len(self._get_indices(indices))

    def env_is_wrapped(self, wrapper_class: type, indices: VecEnvIndices = None) -> list[bool]:
        """No robot is wrapped."""
        return [False] * len(self._get_indices(indices))

    def get_images(self) -> Sequence[np.ndarray | None]:
        """No rendering through SB3 (use ``HexapodGaitEnv(render_mode="rgb_array")``)."""
        return [None] * self.num_envs
