"""Progress bars in the terminal for the long commands (training, the gait search)."""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager

from rich.console import Console
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    TextColumn,
    TimeElapsedColumn,
    TimeRemainingColumn,
)

from hexagait.analysis.optimum import SearchQuery, SearchResult, search
from hexagait.learning.trainer import Progress as TrainProgress
from hexagait.learning.trainer import Trainer


@contextmanager
def training_bar(console: Console, trainer: Trainer) -> Iterator[Callable[[TrainProgress], None]]:
    """A bar of iterations with rate, epsilon, mean reward and the greedy gait's speed,
    named for the frame it learns in (a planned run's free-frame learner is the second)."""
    started_at = trainer.agent.iteration
    began = time.perf_counter()
    free = trainer.config.preset == "free"
    columns = (
        TextColumn("[bold]training, free frame" if free else "[bold]training"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn(
            "{task.fields[rate]:>6} it/s  eps {task.fields[eps]}  reward {task.fields[reward]}"
        ),
        TextColumn("greedy {task.fields[speed]} m/s"),
        TimeElapsedColumn(),
    )
    with Progress(*columns, console=console) as bar:
        fields = dict.fromkeys(("rate", "eps", "reward", "speed"), "-")
        task = bar.add_task(
            "train", total=trainer.config.iterations, completed=started_at, **fields
        )

        def report(p: TrainProgress) -> None:
            rate = (p.iteration - started_at) / max(time.perf_counter() - began, 1e-9)
            bar.update(
                task,
                completed=p.iteration,
                rate=f"{rate:,.0f}",
                eps=f"{p.epsilon:.3f}",
                reward=f"{p.mean_reward:+.3f}",
                speed=f"{p.greedy_speed_m_s:.4f}",
            )

        yield report
        bar.update(task, completed=trainer.agent.iteration)


@contextmanager
def counting_bar(console: Console, what: str) -> Iterator[Callable[[int, int], None]]:
    """A bar over ``what`` (``progress(done, total)`` moves it): the long loops' bar, with
    the time spent and the time left at the pace so far."""
    columns = (f"[bold]{what}", BarColumn(), MofNCompleteColumn(), TimeElapsedColumn())
    with Progress(*columns, TextColumn("left"), TimeRemainingColumn(), console=console) as bar:
        task = bar.add_task(what, total=None)
        yield lambda done, total: bar.update(task, completed=done, total=total)


def run_search(console: Console, query: SearchQuery) -> SearchResult:
    """:func:`hexagait.analysis.optimum.search` with a bar over the transitions simulated."""
    with counting_bar(console, "simulating transitions") as progress:
        return search(query, progress=progress)
