"""How fast the fault table can be at best: its learners' physics at the rollout's limit.

Every run of the fault table (29 robots x 5 seeds, ``hexagait train --fault
X``) learns: the default's learner on the sensed state, and, for the
planner's free frame, a learner of the robot and of its mirror image (a
mirror image's run copies the one its process learned). No cache can skip
that: each seed's learners are its own. This script reads the learners of
the planned sweeps given (their ``metrics.csv``: the iterations each ran;
a learner copied from another run, the same ``agent.npz`` bytes, counts
once), times the bare rollout of the default's 64-robot batch on this
machine (the C++ rollout alone, as ``bench/throughput.py``'s limit), and
prints the least wall time the table's 145 runs can take at the sweeps'
mean iterations a run: the physics of learning alone, with no sensing,
reward, update, search or walk, on every core.

    python bench/fault_table_bound.py SWEEP_DIR [SWEEP_DIR ...] [--rounds 20]
"""

from __future__ import annotations

import argparse
import csv
import hashlib
import statistics
import time
from pathlib import Path

import numpy as np

from hexagait.learning.config import preset_config
from hexagait.learning.spaces import action_mask
from hexagait.sim.simulator import TransitionSimulator

TABLE_RUNS = 29 * 5
"""The fault table: 29 robots, 5 seeds each."""

LEARNERS = ("", "free-frame", "free-frame-mirrored")
"""Where a planned run keeps its learners: its own folder and its free frame's."""


def _iterations(run: Path) -> int:
    """The iterations a learner ran: its ``metrics.csv``'s last row."""
    with open(run / "metrics.csv", newline="") as handle:
        rows = list(csv.reader(handle))
    return int(rows[-1][0]) if len(rows) > 1 else 0


def learned_iterations(sweeps: list[Path]) -> tuple[int, int, int]:
    """Runs finished in ``sweeps``, and the iterations of their sensed learners and of their
    free frames' learners (each distinct learner once)."""
    runs = sensed = framed = 0
    seen: set[str] = set()
    for sweep in sweeps:
        for run in sorted(p for p in sweep.iterdir() if (p / "sweep-row.json").is_file()):
            runs += 1
            sensed += _iterations(run)
            for sub in LEARNERS[1:]:
                learner = run / sub
                if not (learner / "agent.npz").is_file():
                    continue
                digest = hashlib.sha256((learner / "agent.npz").read_bytes()).hexdigest()
                if digest not in seen:
                    seen.add(digest)
                    framed += _iterations(learner)
    return runs, sensed, framed


def limit_iterations_s(rounds: int) -> float:
    """Iterations a second of the bare rollout of the default's batch of robots, random
    reduced-space actions from rest: the median of ``rounds`` rollouts."""
    config = preset_config("default")
    robots = config.robots
    sim = TransitionSimulator(robots, config.sim)
    sim.reset(np.arange(robots), np.zeros(robots, dtype=np.int64))
    mask = action_mask("reduced")
    rng = np.random.default_rng(0)
    times = []
    for _ in range(rounds + 2):
        allowed = [np.flatnonzero(mask[s]) for s in sim.commanded]
        actions = np.array([rng.choice(a) for a in allowed])
        controls = sim.controls(sim.commanded, actions)
        start = time.perf_counter()
        sim._rollout(sim._models, sim.physics, controls, reuse=True)  # the physics alone
        times.append(time.perf_counter() - start)
        sim.step(actions)  # on to the next batch's states
    sim.close()
    return robots / statistics.median(times[2:])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("sweeps", nargs="+", type=Path)
    parser.add_argument("--rounds", type=int, default=20)
    args = parser.parse_args()
    runs, sensed, framed = learned_iterations(args.sweeps)
    if not runs:
        raise SystemExit(f"no finished sweep runs in {', '.join(map(str, args.sweeps))}")
    rate = limit_iterations_s(args.rounds)
    per_run = (sensed + framed) / runs
    least_s = TABLE_RUNS * per_run / rate
    print(f"runs read: {runs}")
    print(f"sensed learners: {sensed:,} iterations ({sensed / runs:,.0f} a run)")
    print(f"free frame's learners: {framed:,} iterations ({framed / runs:,.0f} a run)")
    print(f"bare rollout of the default's batch: {rate:,.0f} iterations/s")
    print(
        f"the fault table's {TABLE_RUNS} runs: {TABLE_RUNS * per_run:,.0f} iterations, "
        f"at least {least_s / 60:.1f} min of physics ({least_s / 3600:.2f} h) against 60 min"
    )
    print(f"  of which the sensed learners: {TABLE_RUNS * sensed / runs / rate / 60:.1f} min")


if __name__ == "__main__":
    main()
