import os

import imageio.v3 as iio
import numpy as np
import pytest

from hexagait.env import HexapodGaitEnv
from hexagait.learning.agent import QAgent, greedy_policy
from hexagait.learning.spaces import action_mask
from hexagait.viz.video import render_policy


def rendering_available():
    import mujoco

    from hexagait.robot.mjcf import load_model

    try:
        mujoco.Renderer(load_model(), 32, 32).close()
    except Exception:
        return False
    return True


@pytest.mark.skipif(
    not rendering_available() and not os.environ.get("CI"), reason="no offscreen GL"
)
def test_video_has_the_expected_frames(tmp_path):
    agent = QAgent(action_mask("reduced"))
    path = render_policy(
        HexapodGaitEnv(),
        greedy_policy(agent, 0),
        tmp_path / "walk.gif",
        seconds=1.0,
        fps=10,
        size=(120, 160),
    )
    assert path == 10
    frames = iio.imread(tmp_path / "walk.gif", index=None)
    assert frames.shape[0] == 10 and frames.shape[1:3] == (120, 160)
    assert np.std(frames) > 5  # a scene, not an empty frame


def test_bad_video_name_is_refused(tmp_path):
    agent = QAgent(action_mask("reduced"))
    with pytest.raises(ValueError, match=r"must end in \.mp4 or \.gif"):
        render_policy(HexapodGaitEnv(), greedy_policy(agent, 0), tmp_path / "walk.avi")


@pytest.mark.skipif(
    not rendering_available() and not os.environ.get("CI"), reason="no offscreen GL"
)
def test_a_played_back_video_runs_at_simulated_time(tmp_path):
    from hexagait.gaits import GAITS, cycle_states, scripted_policy
    from hexagait.scenario import Scenario
    from hexagait.sim.playback import Playback

    playback = Playback()
    env = HexapodGaitEnv(config=playback.config(Scenario()), scenario=playback.scenario(Scenario()))
    cycle = cycle_states(GAITS["tripod"])
    frames = render_policy(
        env, scripted_policy(cycle), tmp_path / "p.gif", 1.0, 10, (60, 80), cycle[-1]
    )
    # 10 frames a simulated second, though a transition lasts 0.18 s, not 0.4 s.
    assert frames == 10
    assert env.config.transition_s < 0.25
