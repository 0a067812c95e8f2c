"""What the servo force and velocity sensors (for the energy figures) cost a rollout.

The same scene with and without its 36 ``actuatorfrc`` / ``actuatorvel``
sensors, 64 robots rolling out one transition's substeps from the same
standing state under the same servo targets, timed in alternation so that
both see the same machine load. Prints the median ratio.

    python bench/servo_sensors.py [--rounds 30]
"""

from __future__ import annotations

import argparse
import re
import statistics
import time

import mujoco
import numpy as np
from mujoco import rollout

from hexagait.robot.mjcf import ROBOT_FILE, load_model, robot_xml, scene_xml
from hexagait.sim.config import SimConfig
from hexagait.sim.simulator import TransitionSimulator
from hexagait.states import parse_state

ROBOTS = 64


def without_servo_sensors() -> mujoco.MjModel:
    """The scene with the servo sensors taken out of its XML."""
    robot = re.sub(r"\s*<actuator(frc|vel) [^>]*/>", "", robot_xml())
    model = load_model()
    stripped = mujoco.MjModel.from_xml_string(scene_xml(), {ROBOT_FILE: robot.encode()})
    assert stripped.nsensor == model.nsensor - 36
    return stripped


def main(rounds: int) -> None:
    sim = TransitionSimulator(ROBOTS)
    sim.reset(np.arange(ROBOTS), np.full(ROBOTS, parse_state("FBFBFB")))
    controls = sim.controls(sim.commanded, np.full(ROBOTS, parse_state("BFBFBF")))
    threads = SimConfig().thread_count(ROBOTS)
    models = {"with": sim.model, "without": without_servo_sensors()}
    for model in models.values():
        SimConfig().apply(model)
    runner = rollout.Rollout(nthread=threads)
    times: dict[str, list[float]] = {name: [] for name in models}
    for _ in range(rounds):
        for name, model in models.items():
            datas = [mujoco.MjData(model) for _ in range(threads)]
            began = time.perf_counter()
            runner.rollout([model] * ROBOTS, datas, sim.physics, controls)
            times[name].append(time.perf_counter() - began)
    ratio = statistics.median(times["without"]) / statistics.median(times["with"])
    print(f"rollout speed with the servo sensors / without: {ratio:.3f}")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=30)
    main(parser.parse_args().rounds)
