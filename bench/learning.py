"""Train a preset over several seeds and print the results table of docs/results.md.

Each seed trains from s0 into its own run directory, then the greedy policy and
the scripted tripod each walk 120 transitions from s0 (``evaluate_agent``).

    python bench/learning.py --preset default --seeds 0 1 2 3 4 --out runs/seeds
"""

from __future__ import annotations

import argparse
from pathlib import Path

from hexagait.analysis.evaluate import evaluate_agent
from hexagait.learning.config import preset_config
from hexagait.learning.trainer import Trainer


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
        config = preset_config(args.preset, seed=seed, iterations=args.iterations)
        trainer = Trainer.create(config, run, replace=True)
        result = trainer.run()
        e = evaluate_agent(result.agent, config)
        learned = e["learned"]
        print(
            f"| {seed} | {result.iterations:,} | {result.converged_at or '-'} "
            f"| {result.wall_s:.0f} "
            f"| {learned['speed_m_s']:.5f} | {e['tripod']['speed_m_s']:.5f} "
            f"| {e['speed_ratio']:.4f} | {learned['heading_drift_deg']:+.2f} | {learned['falls']} "
            f"| {learned['body_contacts_after_standing']} | {'>'.join(learned['cycle'])} |",
            flush=True,
        )


if __name__ == "__main__":
    main()
