"""Simulated steps per second of the hexapod model, plain ``mj_step`` and ``mujoco.rollout``.

Prints absolute rates and their ratios to a reference in the same process (a
free-falling sphere, the cheapest MuJoCo model there is), because these
machines are shared and absolute times drift.

    python bench/physics.py [--steps 20000]
"""

from __future__ import annotations

import argparse
import os
import time

import mujoco
import numpy as np
from mujoco import rollout

from hexagait.facts import HOME_STATE
from hexagait.robot.mjcf import load_model
from hexagait.robot.tables import ik_table

SPHERE = "<mujoco><worldbody><body><freejoint/><geom size='.1'/></body></worldbody></mujoco>"


def mj_step_rate(model: mujoco.MjModel, steps: int, ctrl: np.ndarray | None = None) -> float:
    """Steps per second of a plain ``mj_step`` loop from the model's first keyframe (or qpos0)."""
    data = mujoco.MjData(model)
    if model.nkey:
        mujoco.mj_resetDataKeyframe(model, data, 0)
    if ctrl is not None:
        data.ctrl[:] = ctrl
    start = time.perf_counter()
    for _ in range(steps):
        mujoco.mj_step(model, data)
    return steps / (time.perf_counter() - start)


def rollout_rate(model: mujoco.MjModel, robots: int, steps: int, threads: int) -> float:
    """Robot-steps per second of one ``mujoco.rollout`` call over ``robots`` initial states."""
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    size = mujoco.mj_stateSize(model, mujoco.mjtState.mjSTATE_FULLPHYSICS)
    state = np.empty(size)
    mujoco.mj_getState(model, data, state, mujoco.mjtState.mjSTATE_FULLPHYSICS)
    initial = np.tile(state, (robots, 1))
    control = np.tile(data.ctrl, (robots, steps, 1))
    datas = [mujoco.MjData(model) for _ in range(threads)]
    with rollout.Rollout(nthread=threads) as runner:
        runner.rollout([model] * robots, datas, initial, control)  # warm-up
        start = time.perf_counter()
        runner.rollout([model] * robots, datas, initial, control)
        elapsed = time.perf_counter() - start
    return robots * steps / elapsed


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20000)
    args = parser.parse_args()
    threads = os.cpu_count() or 1
    hexapod = load_model()
    sphere_rate = mj_step_rate(mujoco.MjModel.from_xml_string(SPHERE), args.steps)
    hexapod_rate = mj_step_rate(hexapod, args.steps, ik_table()[HOME_STATE])
    batch_rate = rollout_rate(hexapod, robots=64, steps=max(args.steps // 64, 50), threads=threads)
    print(f"reference (free sphere, mj_step): {sphere_rate:12,.0f} steps/s")
    print(
        f"hexapod standing, mj_step:        {hexapod_rate:12,.0f} steps/s"
        f"  ratio to reference {hexapod_rate / sphere_rate:.3f}"
    )
    print(
        f"hexapod, rollout 64 x {threads} threads: {batch_rate:12,.0f} steps/s"
        f"  ratio to mj_step {batch_rate / hexapod_rate:.2f}"
        f"  (timestep {hexapod.opt.timestep * 1e3:g} ms:"
        f" {batch_rate * hexapod.opt.timestep:,.0f} x real time)"
    )


if __name__ == "__main__":
    main()
