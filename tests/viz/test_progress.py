"""The long commands' progress bars."""

import io

from rich.console import Console

from hexagait.viz.progress import counting_bar


def test_a_counting_bar_ends_at_its_total_with_the_time_left_and_draws_no_frames_off_a_terminal():
    written = io.StringIO()
    with counting_bar(Console(file=written, force_terminal=False, width=100), "runs") as progress:
        for done in range(6):
            progress(done, 5)
    lines = written.getvalue().splitlines()
    assert len(lines) == 1 and "5/5" in lines[0] and "left" in lines[0]  # one line, at 100 %
    assert "\r" not in written.getvalue()
