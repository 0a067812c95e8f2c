"""The search's walks, one simulation each and shared by its weights, against the walks
as the search made them before: a walk for the summary, and another for the
outcomes wherever the round re-measured its cycle, each weight its own.

One robot's transition graph is built once; then the three weights'
refinements (``refined_best``: most forward, most rewarded, fastest straight)
run on it twice, with the reference's walks and with one ``CycleWalks`` for
all three (as ``search`` and the planner run them). Both find the same
cycles (checked). Printed: the transitions each way simulated and the ratio
of their wall times, in this process.

    python bench/search_walks.py --fault L2:missing [--repeats 20]
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Iterator, Mapping

import numpy as np

from hexagait.analysis.optimum import (
    WEIGHTS,
    CycleWalks,
    OptimalCycle,
    SearchQuery,
    refined_best,
    transition_graph,
    walk_and_outcomes,
    walk_sequence,
)
from hexagait.scenario import Scenario


class TwoWalks(CycleWalks):
    """The reference: a cycle walked for its summary, and walked again for its outcomes
    when the search first reads them (a search that ends on that walk does not)."""

    def __call__(self, cycle: OptimalCycle) -> tuple:
        q = self.query
        summary = walk_sequence(cycle.actions, cycle.states[0], q.scenario, self.config, q.repeats)
        self.transitions += q.repeats * len(cycle.actions)
        return summary, _Outcomes(self, cycle)


class _Outcomes(Mapping):
    """A cycle's outcomes, walked on first reading."""

    def __init__(self, walks: TwoWalks, cycle: OptimalCycle) -> None:
        self.walks, self.cycle, self.values = walks, cycle, None

    def _walked(self) -> dict[str, np.ndarray]:
        if self.values is None:
            q, length = self.walks.query, len(self.cycle.actions)
            _, self.values = walk_and_outcomes(
                self.cycle, q.reward, q.scenario, self.walks.config, q.repeats
            )
            self.walks.transitions += max(q.repeats, 2) * length
        return self.values

    def __getitem__(self, key: str) -> np.ndarray:
        return self._walked()[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self._walked())

    def __len__(self) -> int:
        return len(self._walked())


def main(faults: list[str], repeats: int = SearchQuery.repeats) -> None:
    robot = Scenario.build(faults or None)
    query = SearchQuery(scenario=robot, repeats=repeats)
    began = time.perf_counter()
    graph = transition_graph(query.space, query.reward, robot)
    print(
        f"robot {' '.join(faults) or 'healthy'}: graph of {graph.edges:,} transitions, "
        f"{time.perf_counter() - began:.0f} s"
    )

    began = time.perf_counter()
    before = {w: TwoWalks(query) for w in WEIGHTS}
    reference = {w: refined_best(graph, query, w, walks=before[w]) for w in WEIGHTS}
    before_s = time.perf_counter() - began
    before_transitions = sum(walks.transitions for walks in before.values())

    began = time.perf_counter()
    shared = CycleWalks(query)
    found = {w: refined_best(graph, query, w, walks=shared) for w in WEIGHTS}
    shared_s = time.perf_counter() - began

    for w in WEIGHTS:
        a, b = found[w], reference[w]
        same = (a is None and b is None) or (
            a is not None and b is not None and a.cycle == b.cycle and a.walked == b.walked
        )
        assert same, f"the {w} search found another cycle with the walks shared"
        rounds = "-" if a is None else a.rounds
        print(f"  {w}: {rounds} rounds, {before[w].transitions:,} transitions walked before")
    print(f"walks before:         {before_transitions:,} transitions, {before_s:.1f} s")
    print(f"walks now (shared):   {shared.transitions:,} transitions, {shared_s:.1f} s")
    print(
        f"ratio (now / before): transitions {shared.transitions / before_transitions:.3f}, "
        f"time {shared_s / before_s:.3f}"
    )


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fault", action="append", default=[], help="LEG:KIND, repeatable")
    parser.add_argument(
        "--repeats", type=int, default=SearchQuery.repeats, help="cycles a found gait walks"
    )
    args = parser.parse_args()
    main(args.fault, args.repeats)
