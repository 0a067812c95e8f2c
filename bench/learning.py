"""Train a preset over several seeds and print the results table of docs/results.md.

Each seed trains from s0 into its own run directory, then the greedy policy and
the scripted tripod each walk 120 transitions from s0 in the same simulator.

    python bench/learning.py --preset default --seeds 0 1 2 3 4 --out runs/seeds
"""

from __future__ import annotations

import argparse
import shutil
from pathlib import Path

from hexagait.analysis.compare import compare_with_tripod
from hexagait.learning.config import preset_config
from hexagait.learning.trainer import Trainer, cycle_text, greedy_policy


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--preset", default="default")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2, 3, 4])
    parser.add_argument("--iterations", type=int, default=None)
    parser.add_argument("--out", type=Path, default=Path("runs/seeds"))
    args = parser.parse_args()
    print(
        "| seed | iterations run | converged at | wall s | learned m/s | tripod m/s | ratio "
        "| drift deg | falls | contacts after standing | cycle |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for seed in args.seeds:
        run = args.out / f"{args.preset}-seed{seed}"
        shutil.rmtree(run, ignore_errors=True)
        config = preset_config(args.preset, seed=seed, iterations=args.iterations)
        trainer = Trainer.create(config, run)
        result = trainer.run()
        c = compare_with_tripod(trainer.evaluator, greedy_policy(result.agent, seed))
        print(
            f"| {seed} | {result.iterations:,} | {result.converged_at or '-'} "
            f"| {result.wall_s:.0f} "
            f"| {c.learned.speed_m_s:.5f} | {c.tripod.speed_m_s:.5f} | {c.speed_ratio:.4f} "
            f"| {c.learned.heading_drift_deg:+.2f} | {c.learned.falls} "
            f"| {c.learned.body_contacts_after_standing} | {cycle_text(c.learned.cycle)} |",
            flush=True,
        )


if __name__ == "__main__":
    main()
