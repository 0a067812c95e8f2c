"""The adaptation figure: seeds that stopped adapting early end their curves there."""

from hexagait.viz.adapt import plot_adaptation


def _row(fault, speeds, budget=300):
    return {
        "fault": fault,
        "healthy_tripod_m_s": 0.075,
        "speeds_m_s": speeds,
        "budget": budget,
        "scratch": [[50, 0.001], [100, 0.002]],
        "transitions": len(speeds),
        "from_s0_speed_m_s": 0.03,
        "heading_drift_deg": -1.5,
    }


def test_the_figure_takes_seeds_that_stopped_after_different_transitions(tmp_path):
    rows = [
        _row("L1:missing", [0.01] * 28),  # stopped early
        _row("L1:missing", [0.02] * 300),  # the whole budget
        _row("L2:missing,R2:missing", [0.015] * 40),
    ]
    path = plot_adaptation(rows, tmp_path / "adapt.png")
    assert path.stat().st_size > 10_000 and path.read_bytes()[:4] == b"\x89PNG"
