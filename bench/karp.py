"""The maximum mean cycle over the edges only, against the dense relaxation it replaced.

Karp's algorithm relaxes every edge once a round, for as many rounds as the
graph has nodes. The search's graphs are sparse (the healthy robot's reduced
space: 729 states, about 31 edges each), so relaxing the edges rather than
the whole n x n matrix is the difference between seconds and tenths for each
search, and the straight search prices many cycles. Both must find the same
cycle; the ratio is the dense time over the sparse one, same process.

    python bench/karp.py
"""

from __future__ import annotations

import time

import numpy as np

from hexagait.analysis.optimum import max_mean_cycle

NODES = 729
EDGES_PER_NODE = 31


def dense_rounds(weights: np.ndarray) -> np.ndarray:
    """The reference: each round relaxes the whole matrix (best walks and their parents)."""
    n = len(weights)
    best = np.full((n + 1, n), -np.inf)
    best[0] = 0.0
    parent = np.zeros((n + 1, n), dtype=np.int64)
    for k in range(1, n + 1):
        walks = best[k - 1][:, None] + weights
        parent[k] = walks.argmax(axis=0)
        best[k] = walks.max(axis=0)
    return best


def main() -> None:
    rng = np.random.default_rng(0)
    weights = np.full((NODES, NODES), -np.inf)
    for source in range(NODES):
        targets = rng.choice(NODES, EDGES_PER_NODE, replace=False)
        weights[source, targets] = rng.normal(size=EDGES_PER_NODE)
    began = time.perf_counter()
    dense_rounds(weights)
    dense_s = time.perf_counter() - began
    began = time.perf_counter()
    cycle, mean = max_mean_cycle(weights)
    sparse_s = time.perf_counter() - began
    print(
        f"{NODES} nodes, {EDGES_PER_NODE} edges each: best cycle of {len(cycle)}, mean {mean:+.4f}"
    )
    print(f"dense rounds {dense_s:.3f} s, max_mean_cycle (sparse) {sparse_s:.3f} s")
    print(f"speed-up {dense_s / sparse_s:.1f}x")


if __name__ == "__main__":
    main()
