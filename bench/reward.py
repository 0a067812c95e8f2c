"""Batched fuzzy reward evaluations per second against scikit-fuzzy's ``compute()`` per second.

Both evaluate the default rule base (``hexagait.reward.DEFAULT_RULES``) on the
same random inputs; skfuzzy's ``ControlSystemSimulation`` is built from the same
TOML, as in the tests. The two are timed in alternation, several rounds, and
the best round of each is kept (least disturbed by other load on the machine).

    python bench/reward.py [--batch 100000] [--rounds 5]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

from hexagait.reward import DEFAULT_RULES, FuzzyReward

# skfuzzy's own control system, built from a rule file: the tests' oracle, not package code.
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "reward"))
from skfuzzy_oracle import skfuzzy_simulation


def random_inputs(reward: FuzzyReward, n: int, seed: int) -> dict[str, np.ndarray]:
    """Uniform inputs over each universe, widened by 10% on each side."""
    rng = np.random.default_rng(seed)
    out = {}
    for v in reward.inputs:
        lo, hi = v.universe[0], v.universe[-1]
        pad = 0.1 * (hi - lo)
        out[v.name] = rng.uniform(lo - pad, hi + pad, n)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--batch", type=int, default=100_000)
    parser.add_argument("--samples", type=int, default=300, help="skfuzzy computes a round")
    parser.add_argument("--rounds", type=int, default=5)
    args = parser.parse_args()
    reward = FuzzyReward.from_toml(DEFAULT_RULES)
    simulation = skfuzzy_simulation(DEFAULT_RULES)
    batch = random_inputs(reward, args.batch, seed=0)
    singles = random_inputs(reward, args.samples, seed=1)
    ours_rate = skfuzzy_rate = 0.0
    for _ in range(args.rounds):
        start = time.perf_counter()
        reward.evaluate(batch)
        ours_rate = max(ours_rate, args.batch / (time.perf_counter() - start))
        start = time.perf_counter()
        for i in range(args.samples):
            for name, values in singles.items():
                simulation.input[name] = values[i]
            simulation.compute()
        skfuzzy_rate = max(skfuzzy_rate, args.samples / (time.perf_counter() - start))
    print(f"hexagait FuzzyReward.evaluate, batch {args.batch:,}: {ours_rate:12,.0f} evaluations/s")
    print(f"skfuzzy ControlSystemSimulation.compute():   {skfuzzy_rate:12,.0f} evaluations/s")
    print(f"ratio: {ours_rate / skfuzzy_rate:,.0f}")


if __name__ == "__main__":
    main()
