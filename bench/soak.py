"""Soak: train the paper preset for many transitions; memory growth and NaN.

Resident memory (VmRSS) is sampled at every evaluation (every 2,048
iterations). Growth is measured from the first sample after ``--settle-s``
seconds, when the tables, the simulators and NumPy's buffers have all been
allocated, to the last. The Q table is checked for NaN at the end.

With ``--trace``, Python's tracemalloc also follows every live Python and
NumPy allocation, so that growth of what the program holds can be told from
growth of what the C allocator keeps (glibc's heap, MuJoCo's threads).

    python bench/soak.py [--iterations 1000000] [--settle-s 60] [--trace]
"""

from __future__ import annotations

import argparse
import tempfile
import time
import tracemalloc
from pathlib import Path

import numpy as np

from hexagait.learning.config import preset_config
from hexagait.learning.trainer import Progress, Trainer, TrainingStoppedError


def rss_mb() -> float:
    """Resident set size of this process (Linux ``/proc/self/status``)."""
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    raise RuntimeError("no VmRSS in /proc/self/status")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--iterations", type=int, default=1_000_000)
    parser.add_argument("--settle-s", type=float, default=60.0)
    parser.add_argument("--trace", action="store_true", help="also follow tracemalloc")
    args = parser.parse_args()
    if args.trace:
        tracemalloc.start()
    samples: list[tuple[float, int, float]] = []
    traced: list[float] = []
    began = time.perf_counter()

    def sample(p: Progress) -> None:
        samples.append((time.perf_counter() - began, p.iteration, rss_mb()))
        if args.trace:
            traced.append(tracemalloc.get_traced_memory()[0] / 2**20)
        if len(samples) % 50 == 0:  # a line every 102,400 transitions
            print(
                f"  {p.iteration:>9,} transitions, {samples[-1][0]:6.0f} s, "
                f"{samples[-1][2]:.1f} MB",
                flush=True,
            )

    with tempfile.TemporaryDirectory() as tmp:
        trainer = Trainer.create(preset_config("paper", iterations=args.iterations), tmp)
        try:
            trainer.run(sample)
        except TrainingStoppedError as stopped:  # a time limit: report what was soaked
            print(f"{stopped}", flush=True)
    agent = trainer.agent
    settled = next(s for s in samples if s[0] >= args.settle_s)
    last = samples[-1]
    q = agent.q[agent.mask]
    print(f"{agent.iteration:,} transitions in {last[0]:.0f} s")
    print(
        f"memory {samples[0][2]:.1f} MB at the first evaluation, {settled[2]:.1f} MB after "
        f"{settled[0]:.0f} s (iteration {settled[1]:,}), {last[2]:.1f} MB at the end: "
        f"growth {100 * (last[2] / settled[2] - 1):+.2f}% after the first minute"
    )
    if args.trace:
        at = samples.index(settled)
        print(
            f"held by Python and NumPy (tracemalloc): {traced[at]:.1f} MB after the first "
            f"minute, {traced[-1]:.1f} MB at the end: {100 * (traced[-1] / traced[at] - 1):+.2f}%"
        )
    nan, bad = int(np.isnan(q).sum()), int((~np.isfinite(q)).sum())
    print(f"NaN in the Q table: {nan}; not finite: {bad}")


if __name__ == "__main__":
    main()
