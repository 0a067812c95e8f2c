import numpy as np

from hexagait.learning.convergence import ConvergenceMonitor

CYCLE = (158, 466, 524)


def observe_steadily(monitor: ConvergenceMonitor, evaluations: int, tried: bool) -> None:
    for k in range(evaluations):
        monitor.observe(2048 * (k + 1), CYCLE, np.array([2.0, 2.0, 2.0]), 0.01, tried)


def test_a_steady_cycle_converges_after_patience_evaluations():
    monitor = ConvergenceMonitor(patience=4, tolerance=0.05)
    observe_steadily(monitor, 4, tried=True)
    assert monitor.converged_at is None  # the first evaluation has nothing to compare with
    observe_steadily(monitor, 1, tried=True)
    assert monitor.converged_at == 2 * 2048


def test_a_cycle_of_untried_pairs_never_converges():
    """Its values hold still only because nothing has learned them."""
    monitor = ConvergenceMonitor(patience=4, tolerance=0.05)
    observe_steadily(monitor, 20, tried=False)
    assert monitor.converged_at is None and monitor.streak == 0


def test_moving_values_break_the_streak():
    monitor = ConvergenceMonitor(patience=2, tolerance=0.05)
    for k, value in enumerate([1.0, 1.0, 1.2, 1.2, 1.2]):
        monitor.observe(k, CYCLE, np.full(3, value), 0.07)
    assert monitor.converged_at == 3
