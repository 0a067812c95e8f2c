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


def test_the_same_cycle_entered_elsewhere_or_mirrored_continues_the_streak():
    from hexagait.learning.agent import mirror_states

    mirror = mirror_states()
    monitor = ConvergenceMonitor(patience=3, tolerance=0.05, mirror=mirror)
    values = np.array([2.1, 2.2, 2.3])
    monitor.observe(0, CYCLE, values, 0.14)
    monitor.observe(1, CYCLE[1:] + CYCLE[:1], np.roll(values, -1), 0.14)  # entered at 466
    monitor.observe(2, tuple(int(mirror[s]) for s in CYCLE), values + 0.01, 0.14)
    monitor.observe(3, CYCLE, values, 0.14)
    assert monitor.converged_at == 1
    plain = ConvergenceMonitor(patience=3, tolerance=0.05)  # a learner without mirror images
    for k in range(6):
        image = CYCLE if k % 2 == 0 else tuple(int(mirror[s]) for s in CYCLE)
        plain.observe(k, image, values, 0.14)
    assert plain.converged_at is None
