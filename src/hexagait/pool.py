"""A local process pool that a signal stops as a whole, and whose workers die with it.

``concurrent.futures.ProcessPoolExecutor`` alone does neither:

- a worker whose call raised a BaseException (a training run stopped by
  SIGINT or SIGTERM, ``TrainingStoppedError``) sends it back and takes the
  next call, and the executor keeps a call queued ahead for every worker;
- a worker whose parent was killed goes on with the calls already queued to
  it, for as long as they take.

So each worker here starts with :func:`_start_worker`. It ignores SIGINT
between runs (a training run catches its own, checkpoints and stops), and a
thread sends the worker SIGTERM when its parent dies. A worker that was
stopped starts no call after it (:func:`call_unless_stopped`). In the parent,
:func:`stoppable_pool` turns Ctrl-C, SIGTERM and a worker's stop into
:class:`PoolStoppedError`, after it has stopped every worker and cancelled
what had not started.
"""

from __future__ import annotations

import multiprocessing
import multiprocessing.connection
import os
import signal
import threading
import time
from collections.abc import Callable, Iterator
from concurrent.futures import ProcessPoolExecutor
from contextlib import contextmanager
from typing import Any, TypeVar

T = TypeVar("T")

ORPHAN_GRACE_S = 60.0
"""How long a worker whose parent died has to checkpoint its run before it exits anyway."""

_STOPPED: list[int] = []
"""In a worker: the signals that stopped it (it starts no call after the first)."""


class PoolStoppedError(BaseException):
    """A signal stopped the pool: running tasks checkpointed, no task started after it.

    A BaseException, as KeyboardInterrupt is: a request to stop, which code that
    retries failures (``except Exception``) must not swallow.
    """

    def __init__(self, signum: int) -> None:
        super().__init__(f"stopped by {signal.Signals(signum).name}")
        self.signum = signum

    def __reduce__(self) -> tuple[type, tuple[int]]:
        return type(self), (self.signum,)


SEARCH_WORKERS_VARIABLE = "HEXAGAIT_SEARCH_WORKERS"
"""The environment variable that gives a planned run's search workers
(``hexagait.analysis.planner.search_workers``)."""


def search_on_every_core() -> None:
    """A planned run's searches side by side, one worker a core, unless the environment
    says otherwise: what the command line, whose main module is guarded, asks for."""
    os.environ.setdefault(SEARCH_WORKERS_VARIABLE, str(os.cpu_count() or 1))


def default_workers() -> int:
    """Local worker processes when none are asked for: half the cores, so that the
    machine stays usable."""
    return max(1, (os.cpu_count() or 1) // 2)


def _start_worker() -> None:
    """A worker's first act: SIGINT is the runs' to catch, and the worker dies with its parent."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # a training run installs its own handler
    parent = multiprocessing.parent_process()
    if parent is not None:
        threading.Thread(target=_stop_when_orphaned, args=(parent.sentinel,), daemon=True).start()


def _stop_when_orphaned(parent_sentinel: int) -> None:
    """Wait for the parent to die, then stop this worker: SIGTERM, and exit after a grace."""
    multiprocessing.connection.wait([parent_sentinel])
    _STOPPED.append(signal.SIGTERM)
    os.kill(os.getpid(), signal.SIGTERM)  # a training run checkpoints; anything else just ends
    time.sleep(ORPHAN_GRACE_S)
    os._exit(128 + signal.SIGTERM)


def _orphaned() -> bool:
    parent = multiprocessing.parent_process()
    return parent is not None and not parent.is_alive()


def call_unless_stopped(
    function: Callable[..., T], *args: Any, stops: tuple[type[BaseException], ...]
) -> T:
    """``function(*args)`` in a worker, unless the worker was stopped before.

    ``stops`` are the exceptions that mean a signal stopped the call (they
    carry its number as ``signum``). One of them marks the worker stopped and
    goes back to the parent, or, where the parent is gone, ends the worker.
    """
    if _STOPPED:
        raise PoolStoppedError(_STOPPED[0])
    try:
        return function(*args)
    except stops as stop:
        _STOPPED.append(getattr(stop, "signum", signal.SIGTERM))
        if _orphaned():  # nobody to tell: the worker's work is over
            os._exit(128 + _STOPPED[0])
        raise


def _workers_of(pool: ProcessPoolExecutor) -> list[multiprocessing.Process]:
    # The executor has no public way to signal its workers; its process table is it.
    return list((getattr(pool, "_processes", None) or {}).values())


@contextmanager
def stoppable_pool(workers: int) -> Iterator[ProcessPoolExecutor]:
    """A spawn pool of ``workers`` for the block; a stop inside it becomes ``PoolStoppedError``.

    A stop is SIGINT (Ctrl-C) or SIGTERM to this process (while the block runs
    in the main thread, as a training run catches them), KeyboardInterrupt, or
    a worker's stop coming back as a task's exception (``PoolStoppedError`` or
    any BaseException that carries a ``signum``). Every worker is then sent
    SIGTERM and waited for, and the tasks not started are cancelled.
    """
    handler_set = threading.current_thread() is threading.main_thread()
    if handler_set:  # SIGINT too: a process started with it ignored is stopped by it all the same
        previous = {s: signal.signal(s, _raise_stop) for s in (signal.SIGINT, signal.SIGTERM)}
    pool = ProcessPoolExecutor(
        max_workers=workers, mp_context=multiprocessing.get_context("spawn"),
        initializer=_start_worker,
    )  # fmt: skip
    try:
        yield pool
    except BaseException as stop:
        signum = _signal_of(stop)
        if signum is None:
            pool.shutdown(wait=True, cancel_futures=True)
            raise
        for process in _workers_of(pool):
            if process.is_alive():
                process.terminate()  # SIGTERM: a training run checkpoints and stops
        pool.shutdown(wait=True, cancel_futures=True)
        raise PoolStoppedError(signum) from None
    else:
        pool.shutdown(wait=True)
    finally:
        if handler_set:
            for signum, handler in previous.items():
                signal.signal(signum, handler)


def _raise_stop(signum: int, _frame: object) -> None:
    raise PoolStoppedError(signum)


def _signal_of(error: BaseException) -> int | None:
    """The signal a stop came from, or None for an error that is not a stop."""
    if isinstance(error, KeyboardInterrupt):
        return signal.SIGINT
    signum = getattr(error, "signum", None)
    if isinstance(error, Exception) or not isinstance(signum, int):
        return None
    return signum
