"""When a run has converged: the greedy gait cycle and the values it stands on hold still.

At every evaluation the greedy policy walks from s0 and its gait cycle is the
loop of sensed states it settles into. The run has converged when, for
``patience`` evaluations in a row, that cycle is the same and the Q values of
its pairs (each cycle state with its greedy action) moved by less than
``tolerance`` since the evaluation before, every one of those pairs having
been tried at least once. The iteration reported is the first of that
streak. (Untried pairs keep their initial value exactly: in the full space an
optimistic learner's greedy walk can settle into a cycle of pairs it never
tried, whose values hold still because nothing has learned them. Before this
condition, 2 of 5 full-space runs "converged" that way at about 17,000
iterations on gaits of 0.01 m/s.) A cycle entered at another state is the
same cycle, and so, for a learner that teaches every transition's mirror
image (``mirror``), is its mirror image: such a learner's values are
symmetric up to rounding, and its greedy walk from s0 takes one image or the
other as they round. (The largest |dQ| over the whole table does not settle
under a constant exploration rate, which keeps giving first updates to
never-tried pairs; the values the learned gait stands on do.)
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from hexagait.checkpoint import check_arrays


class ConvergenceMonitor:
    """The streak of evaluations with the same greedy cycle and steady values."""

    def __init__(self, patience: int, tolerance: float, mirror: np.ndarray | None = None) -> None:
        self.patience, self.tolerance = patience, tolerance
        self.mirror = mirror
        """Each state's mirror image where mirror images are the same cycle, else None."""
        self.streak_cycle: tuple[int, ...] = ()
        self.cycle_values = np.zeros(0)
        self.streak = 0
        self.streak_start = 0
        self.converged_at: int | None = None
        self.last_speed = 0.0

    def observe(
        self,
        iteration: int,
        cycle: tuple[int, ...],
        values: np.ndarray,
        speed_m_s: float,
        tried: bool = True,
    ) -> None:
        """Take one evaluation: the greedy cycle, its pairs' Q values, its speed, and
        whether every pair of the cycle has been tried."""
        self.last_speed = speed_m_s
        aligned = self._aligned(cycle, values)
        same = aligned is not None
        moved = float(np.abs(aligned - self.cycle_values).max()) if same and cycle else np.inf
        self.cycle_values = values
        steady = bool(cycle) and tried and moved < self.tolerance
        if steady and self.streak > 0 and same:
            self.streak += 1
        elif steady:
            self.streak, self.streak_start = 1, iteration
        else:
            self.streak = 0
        self.streak_cycle = cycle
        if self.converged_at is None and self.streak >= self.patience:
            self.converged_at = self.streak_start

    def _aligned(self, cycle: tuple[int, ...], values: np.ndarray) -> np.ndarray | None:
        """``values`` in the order of the streak's cycle where ``cycle`` is that cycle
        (entered anywhere, or its mirror image where those count), else None."""
        before = self.streak_cycle
        if len(cycle) != len(before) or len(values) != len(self.cycle_values):
            return None
        images = [cycle] + (
            [tuple(int(self.mirror[s]) for s in cycle)] if self.mirror is not None else []
        )
        for image in images:
            for shift in range(len(image)):
                if image[shift:] + image[:shift] == before:
                    return np.roll(values, -shift)
        return None

    def state_arrays(self) -> dict[str, np.ndarray]:
        """The streak, for a checkpoint."""
        return {
            "streak_cycle": np.array(self.streak_cycle, dtype=np.int64),
            "streak": np.array(self.streak),
            "cycle_values": self.cycle_values,
            "streak_start": np.array(self.streak_start),
            "converged_at": np.array(-1 if self.converged_at is None else self.converged_at),
            "last_speed": np.array(self.last_speed),
        }

    def load_state(self, arrays: Mapping[str, np.ndarray], source: str = "checkpoint") -> None:
        """Take the streak saved by :meth:`state_arrays`, checking it first."""
        scalars = ("streak", "streak_start", "converged_at", "last_speed")
        check_arrays(
            arrays,
            {"streak_cycle": None, "cycle_values": None} | dict.fromkeys(scalars, ()),
            source,
        )
        self.streak_cycle = tuple(int(s) for s in arrays["streak_cycle"])
        self.streak, self.streak_start = int(arrays["streak"]), int(arrays["streak_start"])
        self.cycle_values = arrays["cycle_values"].copy()
        converged = int(arrays["converged_at"])
        self.converged_at = None if converged < 0 else converged
        self.last_speed = float(arrays["last_speed"])
