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
