"""A background worker that computes only the latest request.

The spectrum heat map and the FFT estimate are too slow to compute in a frame (the analytic
spectrum on a 128 x 128 grid takes about a second on a laptop CPU), so the UI thread submits
requests to a :class:`LatestWorker` and picks the results up when they are ready. While a job
runs, newer submissions replace each other: when the job ends, only the newest one runs next,
so a fast drag never builds a queue.

With an ``executor`` (a one-process ``ProcessPoolExecutor``) the job runs in another process
and the worker thread only waits for it: CPU-heavy numpy/Python work then does not compete with
the UI thread for the GIL. The function and its argument must be picklable then.
"""

from __future__ import annotations

import threading
import time
import traceback
from collections.abc import Callable
from concurrent.futures import Executor
from dataclasses import dataclass
from typing import Generic, TypeVar

__all__ = ["LatestWorker", "Result"]

K = TypeVar("K")
R = TypeVar("R")


@dataclass(frozen=True)
class Result(Generic[K, R]):
    """A finished job.

    Attributes
    ----------
    key : K
        The request it answers.
    value : R or None
        The result (None when the job failed).
    error : str or None
        The exception's one-line description when it failed.
    seconds : float
        How long it took.
    """

    key: K
    value: R | None
    error: str | None
    seconds: float


class LatestWorker(Generic[K, R]):
    """One daemon thread running ``function(key)`` for the newest submitted key.

    Parameters
    ----------
    function : callable
        ``key -> result``; runs on the worker thread, so it must not touch GL or imgui.
    name : str
        Thread name.
    executor : concurrent.futures.Executor, optional
        Where to run ``function``; default the worker thread itself.
    """

    def __init__(
        self,
        function: Callable[[K], R],
        name: str = "gui-worker",
        executor: Executor | None = None,
    ) -> None:
        self._function = function
        self._executor = executor
        self._condition = threading.Condition()
        self._pending: tuple[K] | None = None
        self._result: Result[K, R] | None = None
        self._busy = False
        self._stopped = False
        self._thread = threading.Thread(target=self._run, name=name, daemon=True)
        self._thread.start()

    def submit(self, key: K) -> None:
        """Ask for ``function(key)``, replacing any request not started yet."""
        with self._condition:
            self._pending = (key,)
            self._condition.notify()

    def take(self) -> Result[K, R] | None:
        """The newest finished result not taken yet, else None (never blocks)."""
        with self._condition:
            result, self._result = self._result, None
            return result

    @property
    def idle(self) -> bool:
        """Whether nothing is running or waiting."""
        with self._condition:
            return not self._busy and self._pending is None

    def wait_idle(self, timeout: float = 10.0) -> bool:
        """Block until :attr:`idle` (for tests and benchmarks); returns whether it became so."""
        deadline = time.monotonic() + timeout
        with self._condition:
            while self._busy or self._pending is not None:
                remaining = deadline - time.monotonic()
                if remaining <= 0:
                    return False
                self._condition.wait(remaining)
            return True

    def stop(self, timeout: float = 5.0) -> None:
        """Stop the thread after the job in progress (if any)."""
        with self._condition:
            self._stopped = True
            self._pending = None
            self._condition.notify_all()
        self._thread.join(timeout)

    def _run(self) -> None:
        while True:
            with self._condition:
                while self._pending is None and not self._stopped:
                    self._condition.wait()
                if self._stopped:
                    return
                assert self._pending is not None
                (key,) = self._pending
                self._pending = None
                self._busy = True
            start = time.perf_counter()
            value: R | None
            try:
                if self._executor is not None:
                    value, error = self._executor.submit(self._function, key).result(), None
                else:
                    value, error = self._function(key), None
            except Exception as exc:  # reported to the UI, never kills the thread
                value = None
                error = "".join(traceback.format_exception_only(type(exc), exc)).strip()
            result = Result(key, value, error, time.perf_counter() - start)
            with self._condition:
                self._result = result
                self._busy = False
                self._condition.notify_all()
