"""Watch a learned gait live in MuJoCo's interactive viewer (``mujoco.viewer``, passive)."""

from __future__ import annotations

import contextlib
import os
import time
from pathlib import Path

from hexagait.env import HexapodGaitEnv
from hexagait.learning.agent import greedy_policy
from hexagait.learning.rundir import RunDir
from hexagait.sim.render import set_physics
from hexagait.states import state_string
from hexagait.walk import walk_policy

NO_DISPLAY = (
    "hexagait view needs a display and DISPLAY is not set: run it on a desktop, "
    "or render a video instead (hexagait render RUN)"
)
_FRAME_S = 1 / 60  # the viewer's refresh, in simulated (and wall-clock) seconds


class _ViewerClosedError(Exception):
    """The user closed the window: the walk stops there."""


def view_run(run_dir: str | Path, transitions: int | None = None) -> int:
    """Play the run's greedy gait from s0, then cycling, in real time; return the transitions.

    The leg states (from, to) are shown at the top left. It runs until the
    window closes, or for ``transitions`` transitions.
    """
    if not os.environ.get("DISPLAY"):
        raise ValueError(NO_DISPLAY)
    if transitions is not None and transitions < 1:
        raise ValueError(f"transitions must be at least 1, got {transitions}")
    import mujoco
    import mujoco.viewer  # only with a display: it loads GLFW

    agent, config = RunDir(run_dir).load_agent()
    env = HexapodGaitEnv(config.reward, config.sim, config.scenario)
    model, sim = env.model, env.simulator
    data = mujoco.MjData(model)
    every = max(1, round(_FRAME_S / config.sim.timestep_s))
    walked = 0

    with mujoco.viewer.launch_passive(model, data) as viewer:

        def show(sensed: int, action: int) -> None:
            nonlocal walked
            walked += 1
            viewer.set_texts(
                (
                    None,
                    mujoco.mjtGridPos.mjGRID_TOPLEFT,
                    "legs L1..R3",
                    f"{state_string(sensed)} -> {state_string(action)}",
                )
            )
            for k in range(every - 1, sim.substeps_per_transition, every):
                if not viewer.is_running():
                    raise _ViewerClosedError
                started = time.perf_counter()
                with viewer.lock():
                    set_physics(model, data, sim.last_trajectory[0, k])
                viewer.sync()
                time.sleep(
                    max(0.0, every * config.sim.timestep_s - (time.perf_counter() - started))
                )

        with contextlib.suppress(_ViewerClosedError):
            walk_policy(env, greedy_policy(agent, config.seed), transitions or 10**9, on_step=show)
    env.close()
    return walked
