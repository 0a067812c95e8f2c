"""Stable-Baselines3 on the batched simulator; run by tests/test_sb3.py in a fresh interpreter.

Not collected by the suite itself (no ``test_`` prefix): torch's triton,
imported after Mesa's EGL driver (which the rendering tests load) is in the
process, crashes it, as both bring their own LLVM.
"""

import numpy as np
import pytest

sb3 = pytest.importorskip("stable_baselines3", reason="the sb3 extra is not installed")

from stable_baselines3.common.env_checker import check_env  # noqa: E402
from stable_baselines3.common.logger import Logger  # noqa: E402

from hexagait.env import HexapodGaitEnv  # noqa: E402
from hexagait.sb3 import HexapodSB3VecEnv  # noqa: E402


def test_sb3s_own_checker_accepts_the_single_env():
    check_env(HexapodGaitEnv(), warn=True)


def test_episodes_end_as_sb3_expects():
    env = HexapodSB3VecEnv(num_envs=4, max_episode_steps=2)
    first = env.reset()
    assert first.shape == (4,)
    env.step(np.full(4, 455))
    observations, rewards, dones, infos = env.step(np.full(4, 455))
    assert dones.all() and rewards.dtype == np.float32
    assert all(info["TimeLimit.truncated"] for info in infos)
    assert all("terminal_observation" in info for info in infos)
    np.testing.assert_array_equal(observations, first)  # reset in the same step, to s0
    assert env.get_attr("num_envs") == [4] * 4 and env.env_is_wrapped(object) == [False] * 4


def test_dqn_learns_on_64_robots_in_one_rollout_a_step():
    env = HexapodSB3VecEnv(num_envs=64, max_episode_steps=40)
    model = sb3.DQN(
        "MlpPolicy",
        env,
        learning_starts=256,
        train_freq=1,
        gradient_steps=4,
        seed=0,
        policy_kwargs={"net_arch": [64]},
        buffer_size=20_000,
    )
    # SB3's default logger makes an empty SB3-<date> folder in the system's
    # temporary directory at every learn(); a logger with no outputs makes none.
    model.set_logger(Logger(folder=None, output_formats=[]))
    states = np.arange(729)
    obs = model.policy.obs_to_tensor(states)[0]
    before = model.q_net(obs).detach().numpy()
    model.learn(total_timesteps=4096)
    after = model.q_net(obs).detach().numpy()
    assert model.num_timesteps >= 4096
    assert np.abs(after - before).max() > 1e-2  # learning moved the values...
    assert (after.argmax(axis=1) != before.argmax(axis=1)).any()  # ...and the greedy policy
