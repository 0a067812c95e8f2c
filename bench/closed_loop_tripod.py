"""The tripod closed loop on the sensed state, in the learner's own class of policies.

A learned gait is a map from the sensed state to a target state, and the
reduced space says which targets it may pick. The scripted tripod is neither:
it ignores the sensed state. This walks, over hard ground, two maps built by
hand from the tripod's cycle:

- closed-loop tripod: from every sensed state, the successor of the cycle
  state nearest to it (by legs that differ; ties to the cycle's order);
- the same, in the reduced space: where the reduced space forbids that
  successor from the sensed state, the allowed target nearest to it.

beside the scripted tripod, on ``hexagait.analysis.terrain``'s table (the
same draws, success and reasons as ``hexagait terrain``). Where a map in the
learner's class walks worse than the scripted tripod, the learner is beaten
before it starts on that ground.

    python bench/closed_loop_tripod.py [--kind gaps --kind steps ...] [--levels 0.8,1.0]
"""

from __future__ import annotations

import argparse

import numpy as np

from hexagait.analysis.robustness import GaitUnderTest, scripted_gait
from hexagait.analysis.terrain import terrain_table
from hexagait.gaits import GAITS, cycle_states, gait_from_s0
from hexagait.learning.spaces import action_mask
from hexagait.scenario import Scenario
from hexagait.states import N_STATES, state_legs_table
from hexagait.viz.text import describe_terrain_table


def closed_loop_tripod(space: str | None) -> np.ndarray:
    """The target for every sensed state (s0: the scripted tripod's stand-up)."""
    legs = state_legs_table()
    cycle = cycle_states(GAITS["tripod"])
    successor = np.roll(cycle, -1)
    differ = (legs[:, None, :] != legs[None, cycle, :]).sum(axis=2)  # (729, 4)
    table = successor[np.argmin(differ, axis=1)]
    table[0] = gait_from_s0("tripod")(0)
    if space is not None:
        mask = action_mask(space)
        for state in np.flatnonzero(~mask[np.arange(N_STATES), table]):
            allowed = np.flatnonzero(mask[state])
            table[state] = allowed[np.argmin((legs[allowed] != legs[table[state]]).sum(axis=1))]
    return table


def as_gait(name: str, table: np.ndarray) -> GaitUnderTest:
    def make():
        return lambda step, sensed: table[np.asarray(sensed, dtype=np.int64)]

    return GaitUnderTest(name, Scenario(), make)


def main(kinds: tuple[str, ...], levels: tuple[float, ...], seeds: int) -> None:
    gaits = [
        scripted_gait("tripod"),
        as_gait("closed-loop tripod", closed_loop_tripod(None)),
        as_gait("closed-loop tripod, reduced space", closed_loop_tripod("reduced")),
    ]
    result = terrain_table(gaits, kinds, levels, seeds)
    print("\n".join(describe_terrain_table(result)))


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--kind", action="append", help="kinds of ground (default: gaps, steps, stones)"
    )
    parser.add_argument("--levels", default="0.8,1.0")
    parser.add_argument("--seeds", type=int, default=20)
    args = parser.parse_args()
    main(
        tuple(args.kind or ("gaps", "steps", "stones")),
        tuple(float(v) for v in args.levels.split(",")),
        args.seeds,
    )
