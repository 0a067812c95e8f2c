"""Time to a tripod-quality gait: hexagait's default against the paper's loop as a user writes it.

The paper's loop, written the plain way on hexagait's own robot (its MJCF, its
state / inverse-kinematics table, its fuzzy rule file):

- MuJoCo stepped from Python, ``mujoco.mj_step`` once a substep, the servo
  targets interpolated in Python (0.3 s of move, 0.1 s of settle at 5 ms);
- the state sensed from the foot touch sensors and the feet's positions;
- the reward from scikit-fuzzy's ``ControlSystemSimulation`` of the rule file,
  one ``compute()`` a transition;
- epsilon-greedy Q-learning over the full 729 x 729 table, Eq. 4 in Python.

It runs ``--iterations`` of that loop, and the time a transition takes is
extrapolated to the paper's 150,000 iterations. In the same process hexagait's
default preset learns (``hexagait.pipeline``, seed 0) and its ``metrics.csv``
gives the training time to the first greedy evaluation whose gait walks at
least 0.95 of the scripted tripod's speed. Prints both and their ratio.

    python bench/paper_loop.py [--iterations 300] [--train-iterations 50000]
"""

from __future__ import annotations

import argparse
import csv
import sys
import tempfile
import time
from pathlib import Path

import mujoco
import numpy as np

from hexagait import pipeline
from hexagait.learning.config import preset_config
from hexagait.reward import DEFAULT_RULES
from hexagait.robot import names
from hexagait.robot.geometry import DEFAULT_GEOMETRY
from hexagait.robot.legs import LEGS
from hexagait.robot.mjcf import load_model
from hexagait.robot.tables import ik_table
from hexagait.sim.config import SimConfig

# skfuzzy's own control system, built from a rule file: the tests' oracle, not package code.
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "reward"))
from skfuzzy_oracle import skfuzzy_simulation

PAPER_ITERATIONS = 150_000
TRIPOD_M_S = 0.0745
"""The scripted tripod's speed, 120 transitions from s0 (docs/results.md)."""


class PaperLoop:
    """The paper's Q-learning loop on one robot, written as a user would."""

    def __init__(self, seed: int = 0) -> None:
        sim = SimConfig()
        self.model = load_model(DEFAULT_GEOMETRY, sim.timestep_s)
        self.data = mujoco.MjData(self.model)
        self.move, self.settle = sim.move_substeps, sim.settle_substeps
        self.angles = np.asarray(ik_table())
        self.fuzzy = skfuzzy_simulation(DEFAULT_RULES)
        self.q = np.zeros((729, 729))
        self.rng = np.random.default_rng(seed)
        touch = [self.model.sensor(names.foot_touch(leg)).adr[0] for leg in LEGS]
        self.touch = np.array(touch)
        self.feet = [self.model.site(names.foot_site(leg)).id for leg in LEGS]
        home = self.model.key(names.HOME_KEYFRAME).id
        mujoco.mj_resetDataKeyframe(self.model, self.data, home)
        mujoco.mj_forward(self.model, self.data)
        self.neutral_x = self._feet_x()
        self.state, self.target = 0, self.angles[0].copy()

    def _feet_x(self) -> np.ndarray:
        """The feet's positions along the body's x axis, in the body frame."""
        torso = self.data.body(names.TORSO)
        rotation = torso.xmat.reshape(3, 3)
        return np.array([(self.data.site_xpos[f] - torso.xpos) @ rotation[:, 0] for f in self.feet])

    def _sensed(self) -> int:
        """Eq. 1 of the touches and the feet ahead of or behind their neutral points."""
        down = self.data.sensordata[self.touch] > 0.5
        front = self._feet_x() > self.neutral_x
        legs = np.where(down, np.where(front, 1, 2), 0)
        return int(sum(int(v) * 3 ** (5 - i) for i, v in enumerate(legs)))

    def iteration(self, epsilon: float = 0.2, alpha: float = 0.1, gamma: float = 0.9) -> None:
        """One transition: choose, move the servos substep by substep, sense, reward, learn."""
        s = self.state
        explore = self.rng.random() < epsilon
        a = int(self.rng.integers(729)) if explore else int(np.argmax(self.q[s]))
        start = self.data.qpos[:7].copy()
        goal = self.angles[a]
        tilt = 0.0
        for k in range(self.move + self.settle):
            share = min(1.0, (k + 1) / self.move)
            self.data.ctrl[:] = self.target + share * (goal - self.target)
            mujoco.mj_step(self.model, self.data)
            w, x, y, z = self.data.qpos[3:7]
            roll = np.degrees(np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y)))
            pitch = np.degrees(np.arcsin(np.clip(2 * (w * y - z * x), -1.0, 1.0)))
            tilt = max(tilt, abs(roll), abs(pitch))
        self.target = goal.copy()
        heading = 2 * np.arctan2(start[6], start[3])  # about z: the body stays near level
        dx, dy = self.data.qpos[0] - start[0], self.data.qpos[1] - start[1]
        turned = 2 * np.arctan2(self.data.qpos[6], self.data.qpos[3]) - heading
        turn = np.degrees(turned)
        self.fuzzy.input["forward"] = float(np.cos(heading) * dx + np.sin(heading) * dy)
        self.fuzzy.input["lateral"] = float(abs(np.cos(heading) * dy - np.sin(heading) * dx))
        self.fuzzy.input["turn"] = float(min(abs((turn + 180) % 360 - 180), 15.0))
        self.fuzzy.input["tilt"] = float(min(tilt, 30.0))
        self.fuzzy.compute()
        reward = float(self.fuzzy.output["reward"])
        sensed = self._sensed()
        self.q[s, a] = alpha * (reward + gamma * self.q[sensed].max()) + (1 - alpha) * self.q[s, a]
        self.state = sensed


def hexagait_time_to_tripod_s(iterations: int) -> tuple[float, int] | None:
    """The default preset's training time (its ``wall_s``) to the first greedy gait at 0.95
    of the tripod's speed, and that evaluation's iteration; None where none got there."""
    with tempfile.TemporaryDirectory() as folder:
        config = preset_config("default", iterations=iterations)
        pipeline.run(config, Path(folder) / "run")
        with open(Path(folder) / "run" / "metrics.csv", newline="") as handle:
            for row in csv.DictReader(handle):
                if float(row["greedy_speed_m_s"]) >= 0.95 * TRIPOD_M_S:
                    return float(row["wall_s"]), int(row["iteration"])
    return None


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--iterations", type=int, default=300, help="of the paper's loop")
    parser.add_argument("--train-iterations", type=int, default=50_000)
    args = parser.parse_args()
    loop = PaperLoop()
    loop.iteration()  # the first call builds skfuzzy's graph
    began = time.perf_counter()
    for _ in range(args.iterations):
        loop.iteration()
    per_iteration_s = (time.perf_counter() - began) / args.iterations
    paper_s = per_iteration_s * PAPER_ITERATIONS
    print(f"paper's loop: {1e3 * per_iteration_s:.2f} ms an iteration ({args.iterations} timed)")
    print(f"  x {PAPER_ITERATIONS:,} iterations = {paper_s:,.0f} s")
    reached = hexagait_time_to_tripod_s(args.train_iterations)
    if reached is None:
        print(f"hexagait default preset: no tripod-quality gait in {args.train_iterations:,}")
        return
    ours_s, at = reached
    print(f"hexagait default preset: a tripod-quality gait at {at:,} iterations, {ours_s:.1f} s")
    print(f"ratio: {paper_s / ours_s:.1f}")


if __name__ == "__main__":
    main()
