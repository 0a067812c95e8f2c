import numpy as np

from hexagait import states as st
from hexagait.env import HexapodGaitEnv
from hexagait.gaits import GAITS, cycle_states, scripted_policy
from hexagait.walk import summarize, walk_gait, walk_policy

TRIPOD = cycle_states(GAITS["tripod"])


def test_a_walk_records_every_transition_and_starts_from_rest():
    env = HexapodGaitEnv()
    seen = []
    walk = walk_policy(
        env, scripted_policy(TRIPOD), 8, TRIPOD[-1], on_step=lambda *s: seen.append(s)
    )
    assert walk.transitions == 8 and list(walk.commanded) == TRIPOD * 2
    assert [a for _, a in seen] == TRIPOD * 2
    assert walk.start_x == 0.0 and walk.start_y == 0.0
    summary = summarize(walk)
    assert summary.distance_m == walk.x[-1] and summary.sensed_mismatches == 0
    assert summary.heading_drift_deg == walk.yaw_deg[-1] - walk.start_yaw_deg
    assert sorted(summary.cycle) == sorted(TRIPOD)
    record = summary.as_dict()
    assert set(record["cycle"]) == {st.state_string(s) for s in TRIPOD}


def test_one_summary_serves_the_scripted_gaits_too():
    env = HexapodGaitEnv()
    walked = walk_gait(env, "tripod", cycles=2)
    again = summarize(walk_policy(env, scripted_policy(TRIPOD), 8, TRIPOD[-1]))
    assert walked.summary == again
    record = walked.as_dict()
    assert record["gait"] == "tripod" and record["distance_m"] == again.distance_m
    assert np.isclose(
        walked.stride_efficiency, again.distance_m / (4 * env.scenario.geometry.stroke_m)
    )


def test_cost_of_transport_is_the_positive_work_per_weight_and_distance():
    from hexagait.facts import GRAVITY_M_S2
    from hexagait.scenario import Physics, Scenario
    from hexagait.walk import cost_of_transport

    env = HexapodGaitEnv()
    walk = walk_policy(env, scripted_policy(TRIPOD), 8, TRIPOD[-1])
    summary = summarize(walk)
    assert summary.positive_work_j == walk.positive_work_j.sum() > 0.0
    assert summary.positive_work_j >= summary.actuator_work_j > 0.0
    assert summary.friction_work_j == walk.friction_work_j.sum() > 0.0
    weight_n = env.scenario.geometry.total_mass_kg * GRAVITY_M_S2
    assert np.isclose(summary.cost_of_transport, summary.positive_work_j / weight_n / walk.x[-1])
    held = summarize(walk_policy(env, scripted_policy([TRIPOD[-1]]), 2, TRIPOD[-1]))
    assert held.cost_of_transport is None  # it went nowhere
    assert cost_of_transport(10.0, 2.0, 0.005) is None
    payload = Scenario().with_physics(Physics(mass=1.5))
    geometry = env.scenario.geometry
    assert payload.total_mass_kg == geometry.total_mass_kg + 0.5 * geometry.body_mass_kg


def test_a_walk_judged_in_one_batch_is_what_stepping_gives_to_the_bit():
    # walk_policy rewards its transitions at the end, in one batch; env.step rewards
    # each as it ends. A broken robot's wave meets falls of the floor and the turn rules.
    from hexagait.scenario import Scenario

    def stepped(env: HexapodGaitEnv, actions: list[int]) -> tuple[list[float], list[float]]:
        env.reset(options={"state": actions[-1]})
        rewards, xs = [], []
        for action in actions:
            _, reward, _, _, info = env.step(action)
            rewards.append(reward)
            xs.append(info["x"])
        return rewards, xs

    wave = cycle_states(GAITS["wave"]) * 2
    for reward in ("fuzzy", "straight", "forward"):
        env = HexapodGaitEnv(reward, scenario=Scenario.build(faults=["L3:missing"]))
        walk = walk_policy(env, scripted_policy(wave), len(wave), wave[-1])
        rewards, xs = stepped(env, wave)
        assert walk.reward.tolist() == rewards and walk.x.tolist() == xs
        assert len(set(rewards)) > 1
