import pickle
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import hexagait
from hexagait import states as st
from hexagait.env import HexapodGaitEnv, HexapodGaitVectorEnv
from hexagait.states import parse_state

INFO_KEYS = {
    "x",
    "y",
    "yaw_deg",
    "dx",
    "dy",
    "forward",
    "sideways",
    "turn_deg",
    "tilt_deg",
    "height",
    "body_contact",
    "sensed_state",
    "commanded_state",
    "fallen",
    "unstable",
}


def test_check_env_passes_with_warnings_as_errors():
    env = gym.make(hexagait.ENV_ID)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped, skip_render_check=True)


def _actions(n):
    rng = np.random.default_rng(7)
    # Stand up, then a mix of tripod states and random ones.
    tripod = [parse_state(s) for s in ("BLBLBL", "BFBFBF", "LBLBLB", "FBFBFB")]
    return [parse_state("FBFBFB")] + [
        int(rng.integers(0, 729)) if i % 5 == 4 else tripod[i % 4] for i in range(n - 1)
    ]


def test_same_seed_and_actions_give_equal_observations_and_info():
    runs = []
    for _ in range(2):
        env = gym.make(hexagait.ENV_ID).unwrapped
        obs, info = env.reset(seed=3)
        trace = [(obs, info)]
        for a in _actions(50):
            obs, reward, terminated, _truncated, info = env.step(a)
            trace.append((obs, reward, terminated, info))
            if terminated:
                trace.append(env.reset())
        runs.append(trace)
    np.testing.assert_equal(runs[0], runs[1])  # exactly, the per-leg arrays of info too


def test_info_has_the_measurements_and_the_reward_is_the_sum_of_its_parts():
    env = HexapodGaitEnv()
    env.reset(seed=0)
    obs, reward, _terminated, _truncated, info = env.step(parse_state("FBFBFB"))
    assert info.keys() >= INFO_KEYS
    parts = [v for k, v in info.items() if k.startswith("reward_")]
    assert len(parts) >= 1 and reward == pytest.approx(sum(parts))
    assert info["sensed_state"] == obs and info["commanded_state"] == parse_state("FBFBFB")
    assert isinstance(info["fallen"], bool) and isinstance(info["x"], float)
    assert env.substeps_per_transition == env.config.substeps_per_transition
    assert env.model.nu == 18


def test_env_pickles_and_the_copy_acts_identically():
    env = HexapodGaitEnv()
    env.reset(seed=0, options={"state": "FBFBFB"})
    env.step(parse_state("BLBLBL"))
    copy = pickle.loads(pickle.dumps(env))
    np.testing.assert_equal(copy.step(parse_state("BFBFBF")), env.step(parse_state("BFBFBF")))


def test_reset_to_a_state_and_bad_options():
    env = HexapodGaitEnv()
    obs, info = env.reset(options={"state": 455})
    assert obs == 455 and info["x"] == 0.0 and info["y"] == 0.0
    with pytest.raises(ValueError, match="out of range"):
        env.reset(options={"state": 800})
    with pytest.raises(ValueError):
        env.step(729)


def test_make_vec_returns_the_batched_env_that_matches_single_envs():
    vec = gym.make_vec(hexagait.ENV_ID, num_envs=3, vectorization_mode="vector_entry_point")
    assert isinstance(vec.unwrapped, HexapodGaitVectorEnv)
    obs, _ = vec.reset(seed=0)
    singles = [HexapodGaitEnv() for _ in range(3)]
    for env in singles:
        env.reset(seed=0)
    rng = np.random.default_rng(1)
    for a in _actions(12):
        actions = np.array([a, a, int(rng.integers(0, 729))])
        obs, reward, terminated, _truncated, info = vec.step(actions)
        for i, env in enumerate(singles):
            o, r, t, _, inf = env.step(int(actions[i]))
            if "_final_obs" in info and info["_final_obs"][i]:
                assert info["final_obs"][i] == o
                env.reset()
            else:
                assert obs[i] == o
            assert reward[i] == r and terminated[i] == t and info["x"][i] == inf["x"]


def test_vector_env_truncates_and_resets_in_the_same_step():
    vec = HexapodGaitVectorEnv(num_envs=2, max_episode_steps=2, reset_state=0)
    vec.reset(seed=0)
    stand = np.full(2, parse_state("FBFBFB"))
    vec.step(stand)
    obs, _, terminated, truncated, info = vec.step(stand)
    assert truncated.all() and not terminated.any()
    assert np.all(info["final_obs"] == parse_state("FBFBFB"))
    assert np.all(obs == 0)


def test_the_learners_step_is_the_envs_less_the_info_and_leaves_work_and_slip_unread():
    walked, learned = (HexapodGaitVectorEnv(num_envs=3, max_episode_steps=2) for _ in range(2))
    for vec in (walked, learned):
        vec.reset(seed=0)
    rng = np.random.default_rng(4)
    for _ in range(3):  # the second step truncates and resets every robot
        actions = rng.integers(0, 729, size=3)
        obs, reward, terminated, truncated, info = walked.step(actions)
        step = learned.transition(actions)
        assert not step.measured.work.settled  # the default reward reads neither
        np.testing.assert_array_equal(step.observations, obs)
        np.testing.assert_array_equal(step.reached, info.get("final_obs", obs))
        np.testing.assert_array_equal(step.reward, reward)
        np.testing.assert_array_equal(step.terminated | step.truncated, terminated | truncated)
        np.testing.assert_array_equal(step.measured.foot_slip_m, info["foot_slip_m"])


@pytest.mark.parametrize("poison", [np.nan, 1e12])
def test_the_vector_env_terminates_a_diverged_robot_and_resets_it_once(poison):
    stand = st.parse_state("FBFBFB")
    vec = HexapodGaitVectorEnv(num_envs=3, reset_state=stand)
    vec.reset(seed=0, options={"state": stand})
    sim = vec.simulator
    sim.physics[1, 1 + sim.model.nq :] = poison  # every velocity
    resets = []
    reset = sim.reset
    sim.reset = lambda robots, states: resets.append(list(robots)) or reset(robots, states)
    obs, _, terminated, _, info = vec.step(np.full(3, stand))
    assert terminated.tolist() == [False, True, False] and resets == [[1]]
    # The outcome is reported as s0 at rest, where a diverged robot is put back...
    _, s0_sensed = sim.rest_states(np.array([0]))
    assert info["final_obs"][1] == s0_sensed[0] and info["_final_obs"][1]
    # ...and it starts again at rest in the env's reset state.
    rest, sensed = sim.rest_states(np.array([stand]))
    np.testing.assert_array_equal(sim.physics[1], rest[0])
    assert obs[1] == sensed[0]


def test_the_single_env_puts_a_diverged_robot_back_in_s0():
    env = HexapodGaitEnv()
    env.reset(options={"state": "FBFBFB"})
    env.simulator.physics[0, 1 + env.model.nq :] = np.nan
    obs, _, terminated, _, info = env.step(st.parse_state("FBFBFB"))
    rest, sensed = env.simulator.rest_states(np.array([0]))
    assert terminated and info["unstable"] and obs == sensed[0]
    np.testing.assert_array_equal(env.simulator.physics[0], rest[0])


def test_made_envs_end_episodes_by_default_and_say_so_in_the_spec():
    env = gym.make(hexagait.ENV_ID)
    assert env.spec.max_episode_steps == hexagait.DEFAULT_MAX_EPISODE_STEPS == 120
    vec = gym.make_vec(hexagait.ENV_ID, num_envs=2, vectorization_mode="vector_entry_point")
    assert vec.unwrapped.max_episode_steps == 120
    longer = gym.make(hexagait.ENV_ID, max_episode_steps=200)
    assert longer.spec.max_episode_steps == 200


def test_the_vector_env_info_has_gymnasiums_masks_and_final_info():
    vec = HexapodGaitVectorEnv(num_envs=2, max_episode_steps=1)
    vec.reset(seed=0)
    _, _, _, truncated, info = vec.step(np.array([455, 455]))
    assert truncated.all() and info["_x"].all() and info["_reward_fuzzy"].all()
    assert info["_final_info"].all() and info["final_info"]["_x"].all()
    np.testing.assert_array_equal(info["final_info"]["x"], info["x"])


@pytest.mark.parametrize(
    ("batch", "one"),
    [(np.array([1.5, 2.0]), 1.5), (np.array([3, 900]), 900), (np.array([1]), -1)],
)
def test_both_envs_refuse_actions_that_are_no_states(batch, one):
    vec = HexapodGaitVectorEnv(num_envs=2)
    vec.reset(seed=0)
    with pytest.raises(ValueError, match=r"actions must be 2 integer states in 0\.\.728"):
        vec.step(batch)
    env = HexapodGaitEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"action must be a state in 0\.\.728"):
        env.step(one)


def test_render_mode_rgb_array_gives_the_tracking_cameras_frame():
    from hexagait.sim.render import NO_GL

    env = gym.make(hexagait.ENV_ID, render_mode="rgb_array")
    env.reset(seed=0)
    try:
        frame = env.render()
    except RuntimeError as exc:
        assert str(exc) == NO_GL
        pytest.skip("no offscreen GL here")
    assert frame.shape == (480, 640, 3) and frame.std() > 5
    with pytest.raises(ValueError, match="render_mode must be one of rgb_array"):
        HexapodGaitEnv(render_mode="ascii")


def test_check_env_passes_with_a_walking_command():
    from hexagait.scenario import Scenario

    env = HexapodGaitEnv(scenario=Scenario.build(command="forward-left"))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env, skip_render_check=True)
    _, info = env.reset(options={"command": "turn-left"})
    assert info["command"] == "turn-left" and env.command.name == "turn-left"
    _, _, _, _, info = env.step(parse_state("FBFBFB"))
    assert info["command"] == "turn-left"
    assert {"progress", "drift", "turn_error_deg"} <= info.keys()
    _, info = env.reset()
    assert info["command"] == str(env.scenario.command)  # an option holds for its reset only


def test_a_crab_command_walks_sideways_and_its_progress_is_along_it():
    from hexagait.gaits import tripod_from_s0
    from hexagait.scenario import Scenario
    from hexagait.walk import summarize, walk_policy

    env = HexapodGaitEnv()
    policy = tripod_from_s0()
    observation, _ = env.reset(options={"command": "left"})
    progress = []
    for _ in range(9):
        observation, _, _, _, info = env.step(policy(int(observation)))
        progress.append(info["progress"])
    assert info["y"] > 0.2 and abs(info["x"]) < 0.01
    assert sum(progress) == pytest.approx(info["y"], abs=0.01)
    env.close()
    crab = HexapodGaitEnv(scenario=Scenario.build(command="left"))
    summary = summarize(walk_policy(crab, tripod_from_s0(), 9))
    assert summary.command == "left" and summary.distance_m > 0.2
    assert abs(summary.sideways_drift_m) < 0.01


def test_the_vector_env_takes_a_command_a_robot():
    venv = HexapodGaitVectorEnv(num_envs=2)
    venv.reset(options={"command": ["forward", "left"]})
    assert [str(c) for c in venv.simulator.command_of] == ["forward", "left"]
    with pytest.raises(ValueError, match="2 of them"):
        venv.reset(options={"command": ["forward"]})
    venv.close()


def test_the_single_env_draws_a_command_each_episode_from_its_range():
    from gymnasium.utils.env_checker import check_env

    from hexagait.robot.command import CommandRange

    env = HexapodGaitEnv(command_range=CommandRange(heading_deg=(-90.0, 90.0)))
    check_env(env, skip_render_check=True)
    seen = set()
    for seed in range(6):
        _, info = env.reset(seed=seed)
        seen.add(info["command"])
        heading = np.degrees(np.arctan2(info["command_twist"][1], info["command_twist"][0]))
        assert -90.0 <= heading <= 90.0 and round(heading) % 15 == 0
        _, _, _, _, step_info = env.step(0)
        assert step_info["command"] == info["command"]
    assert len(seen) > 2
    _, again = env.reset(seed=3)
    env.reset(seed=3)
    assert env.reset(seed=3)[1]["command"] == again["command"]  # seeded
    env.close()


def test_the_vector_env_draws_commands_per_robot_and_episode_and_resumes_them():
    from hexagait.robot.command import CommandRange

    spread = CommandRange(heading_deg=(-180.0, 180.0), turn=(-0.2, 0.2))

    def make():
        return HexapodGaitVectorEnv(4, max_episode_steps=2, command_range=spread)

    env = make()
    env.reset(seed=5)
    first = env.simulator.command_of.copy()
    assert len(set(first)) > 1
    _, _, _, truncated, info = env.step(np.zeros(4, dtype=np.int64))
    np.testing.assert_array_equal(
        info["command_twist"][0], [first[0].vx, first[0].vy, first[0].yaw]
    )
    _, _, _, truncated, info = env.step(np.zeros(4, dtype=np.int64))
    assert truncated.all() and (env.episodes == 1).all()
    second = env.simulator.command_of.copy()
    assert second != first  # a new episode, new draws
    assert [tuple(t) for t in info["final_info"]["command_twist"]] == [
        (c.vx, c.vy, c.yaw) for c in first
    ]
    saved = {k: v.copy() for k, v in env.state_arrays().items()}
    resumed = make()
    resumed.reset(seed=5)
    resumed.load_state(saved)
    assert resumed.simulator.command_of == second
    actions = np.full(4, 455, dtype=np.int64)
    a = env.step(actions)
    b = resumed.step(actions)
    np.testing.assert_array_equal(a[0], b[0])
    np.testing.assert_array_equal(a[1], b[1])
    env.close()
    resumed.close()


def test_a_terrain_curriculum_gives_each_robot_a_tile_of_its_own_and_resumes_them():
    from hexagait.terrain import TerrainCurriculum

    curriculum = TerrainCurriculum(("rough", "gaps"))

    def make():
        return HexapodGaitVectorEnv(4, max_episode_steps=1, terrain_curriculum=curriculum)

    env = make()
    env.reset(seed=3)
    first = list(env.simulator.terrain_of)
    assert [t.kind for t in first] == ["rough", "gaps", "rough", "gaps"]
    assert {t.difficulty for t in first} == {0.0}  # everyone starts at the bottom level
    env.step(np.zeros(4, dtype=np.int64))  # lying still: every robot stays at level 0
    second, arrays = list(env.simulator.terrain_of), env.state_arrays()
    assert list(arrays["terrain_level"]) == [0, 0, 0, 0]
    assert second != first  # a new episode, a new tile
    env.close()
    restored = make()
    restored.reset(seed=3)
    restored.load_state(arrays)
    assert restored.simulator.terrain_of == second
    restored.close()
    with pytest.raises(ValueError, match="give the episodes a length"):
        HexapodGaitVectorEnv(2, terrain_curriculum=curriculum)


def test_a_robot_that_walks_at_the_success_pace_moves_up_a_level():
    from hexagait.gaits import gait_from_s0
    from hexagait.terrain import TerrainCurriculum

    env = HexapodGaitVectorEnv(
        2, max_episode_steps=4, terrain_curriculum=TerrainCurriculum(("rough",))
    )
    env.reset(seed=0)
    tripod = gait_from_s0("tripod")
    for _ in range(4):  # robot 0 stands up and walks 3 transitions, robot 1 lies still
        env.step(np.array([tripod(0), 0]))
    assert list(env.terrain_levels) == [1, 0]
    assert [t.difficulty for t in env.simulator.terrain_of] == [0.2, 0.0]
    env.close()


def test_the_commanded_state_is_observed_where_the_config_asks_and_check_env_passes():
    from hexagait.sim.config import SimConfig

    commanded = SimConfig(state="commanded")
    env = HexapodGaitEnv(config=commanded, faults=["L2:missing"])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env, skip_render_check=True)
    stand, step = parse_state("FBFBFB"), parse_state("BFBFBF")
    observed, info = env.reset(options={"state": stand})
    # the missing leg never touches: its feet sense it LIFTED, the state is the one commanded
    assert observed == stand and st.state_string(info["sensed_state"]) == "FLFBFB"
    observed, _, _, _, info = env.step(step)
    assert observed == step and st.state_string(info["sensed_state"])[1] == "L"
    vector = HexapodGaitVectorEnv(2, config=commanded)
    vector.reset(seed=0)
    targets = np.array([stand, step])
    observed, *_ = vector.step(targets)
    np.testing.assert_array_equal(observed, targets)
