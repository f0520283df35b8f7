"""Running independent tasks here, on a local process pool, or on a Dask distributed cluster.

One generator, :func:`run_tasks`, hides the three: the caller submits picklable tasks (a
module-level function and its arguments) and consumes ``(index, result, error)`` as tasks end,
in completion order or, with ``ordered=True``, in submission order with at most
``max_pending`` tasks in flight (a tiled render writes its tiles in order and so never holds
more than that many). Leaving the loop early (an exception, Ctrl-C) cancels what is still
queued: the pool's pending futures, the cluster's futures; a task already running on a worker
finishes on its own, its files written atomically, its result dropped.
"""

from __future__ import annotations

import collections
import concurrent.futures
import logging
import multiprocessing
import os
from collections.abc import Callable, Iterator, Sequence
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from distributed import Client

__all__ = [
    "RETRIES",
    "SCHEDULER_VARIABLE",
    "SchedulerLost",
    "SchedulerUnreachable",
    "connect",
    "cpu_count",
    "quiet_dask_logs",
    "run_tasks",
    "scheduler_address",
    "worker_count",
]

SCHEDULER_VARIABLE = "DASK_SCHEDULER_ADDRESS"
"""Environment variable read when ``--scheduler`` is not given (Dask's own name for it)."""

RETRIES = 2
"""Times a task that raised on a cluster worker is tried again (``Client.submit(retries=)``).
A task whose worker died is rescheduled by the scheduler itself, up to Dask's
``distributed.scheduler.allowed-failures`` (3 by default) lost workers."""

_INSTALL_HINT = "pip install 'gabor-designer[cluster]' (the packages dask and distributed)"


class SchedulerUnreachable(ValueError):
    """No Dask scheduler answers at the given address (or Dask is not installed): bad input."""


class SchedulerLost(SchedulerUnreachable):
    """The connection to the Dask scheduler was lost mid-run (the scheduler died or the
    network went): the run stops with one line, exit 2; every file written so far is whole."""


def scheduler_address(option: str | None) -> str | None:
    """The scheduler to use: ``option``, else ``$DASK_SCHEDULER_ADDRESS``, else None (local).

    Parameters
    ----------
    option : str or None
        The ``--scheduler`` value; an empty string means "local" even when the variable is set.

    Returns
    -------
    str or None
        An address such as ``tcp://10.0.0.5:8786``, or None for the local process pool.
    """
    if option is not None:
        return option.strip() or None
    return os.environ.get(SCHEDULER_VARIABLE, "").strip() or None


def connect(address: str) -> Client:
    """A Dask client connected to the scheduler at ``address``.

    The connection times out after Dask's ``distributed.comm.timeouts.connect`` (30 s by
    default; ``DASK_DISTRIBUTED__COMM__TIMEOUTS__CONNECT=5s`` shortens it).

    Parameters
    ----------
    address : str
        ``tcp://HOST:PORT`` (``HOST:PORT`` is taken as tcp).

    Returns
    -------
    distributed.Client
        Not set as Dask's default client; close it when done.

    Raises
    ------
    SchedulerUnreachable
        One line naming the address: nothing answers there, the address is malformed, or
        dask/distributed are not installed.
    """
    try:
        from distributed import Client
    except ImportError as error:
        raise SchedulerUnreachable(
            f"--scheduler {address}: Dask distributed is not installed ({error}); {_INSTALL_HINT}"
        ) from None
    try:
        return Client(address, set_as_default=False)
    except (OSError, TimeoutError, ValueError) as error:
        reason = " ".join(str(error).split()) or type(error).__name__
        raise SchedulerUnreachable(
            f"--scheduler {address}: cannot reach the Dask scheduler ({reason}); check the "
            f"address (or {SCHEDULER_VARIABLE}) and that 'dask scheduler' runs there"
        ) from None


def quiet_dask_logs() -> None:
    """Keep Dask's client from logging to stderr (below CRITICAL) in this process.

    The command line reports a lost or unreachable scheduler as one line; Dask's client
    would also log the reconnection attempts and their tracebacks. Workers are unaffected.
    Does nothing when distributed is not installed.
    """
    try:
        import distributed  # noqa: F401  (its logging configuration is applied on import)
    except ImportError:
        return
    names = [name for name in logging.root.manager.loggerDict if name.startswith("distributed.")]
    for name in ["distributed", *names]:  # Dask's config sets some children's levels itself
        logging.getLogger(name).setLevel(logging.CRITICAL)


def cpu_count() -> int:
    """CPU cores this process may run on (its affinity mask where the OS has one)."""
    if hasattr(os, "sched_getaffinity"):
        return max(1, len(os.sched_getaffinity(0)))
    return os.cpu_count() or 1


def worker_count(client: Client | None, jobs: int) -> int:
    """Tasks that can run at once: the cluster's worker threads, else ``jobs`` (0: cores)."""
    if client is not None:
        return max(1, sum(client.nthreads().values()))
    return cpu_count() if jobs == 0 else max(1, jobs)


def run_tasks(
    function: Callable[..., Any],
    arguments: Sequence[tuple[Any, ...]],
    *,
    jobs: int = 1,
    client: Client | None = None,
    ordered: bool = False,
    max_pending: int | None = None,
    names: Sequence[str] | None = None,
) -> Iterator[tuple[int, Any, BaseException | None]]:
    """Run ``function(*arguments[i])`` for every i; yield each result as it comes.

    Parameters
    ----------
    function : callable
        A module-level (picklable) function.
    arguments : sequence of tuple
        One argument tuple per task (picklable).
    jobs : int
        Without ``client``: 1 runs the tasks here, one after another; more uses a pool of that
        many ``spawn``-ed processes (GL contexts do not survive ``fork``); 0 one per core.
    client : distributed.Client, optional
        Run on this Dask cluster instead (``submit(..., pure=False, retries=RETRIES)``).
    ordered : bool
        Yield in submission order (else in completion order).
    max_pending : int, optional
        With ``ordered``, at most this many tasks submitted and not yet yielded (default:
        all at once).
    names : sequence of str, optional
        Dask task-name prefixes, one per task (shown in the Dask dashboard).

    Yields
    ------
    index : int
        The task's position in ``arguments``.
    result : object
        Its return value (None when it failed).
    error : BaseException or None
        What it raised, or what killed it (a pool's ``BrokenProcessPool``, Dask's
        ``KilledWorker`` after too many lost workers); None on success.
    """
    count = len(arguments)
    if count == 0:
        return
    if client is None and (jobs == 1 or count == 1):
        for index, args in enumerate(arguments):
            try:
                result = function(*args)
            except Exception as error:
                yield index, None, error
            else:
                yield index, result, None
        return
    limit = count if max_pending is None or not ordered else max(1, max_pending)
    if client is not None:
        yield from _run_dask(client, function, arguments, ordered, limit, names)
    else:
        workers = min(cpu_count() if jobs == 0 else jobs, count)
        yield from _run_pool(workers, function, arguments, ordered, limit)


def _run_pool(
    workers: int,
    function: Callable[..., Any],
    arguments: Sequence[tuple[Any, ...]],
    ordered: bool,
    limit: int,
) -> Iterator[tuple[int, Any, BaseException | None]]:
    context = multiprocessing.get_context("spawn")
    pool = concurrent.futures.ProcessPoolExecutor(max_workers=workers, mp_context=context)
    try:
        pending: collections.deque[tuple[int, concurrent.futures.Future[Any]]] = collections.deque()
        next_index = 0
        if ordered:
            while next_index < len(arguments) or pending:
                while next_index < len(arguments) and len(pending) < limit:
                    pending.append((next_index, pool.submit(function, *arguments[next_index])))
                    next_index += 1
                index, future = pending.popleft()
                yield (index, *_pool_outcome(future))
        else:
            futures = {pool.submit(function, *args): i for i, args in enumerate(arguments)}
            for future in concurrent.futures.as_completed(futures):
                yield (futures[future], *_pool_outcome(future))
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def _pool_outcome(future: concurrent.futures.Future[Any]) -> tuple[Any, BaseException | None]:
    try:
        return future.result(), None
    except Exception as error:  # the task raised, or its process died
        return None, error


def _run_dask(
    client: Client,
    function: Callable[..., Any],
    arguments: Sequence[tuple[Any, ...]],
    ordered: bool,
    limit: int,
    names: Sequence[str] | None,
) -> Iterator[tuple[int, Any, BaseException | None]]:
    from distributed import as_completed

    def outcome(future: Any) -> tuple[Any, BaseException | None]:
        result, error = _dask_outcome(future)
        if error is not None and _scheduler_lost(client, error):
            address = getattr(client.scheduler, "address", None) or "the scheduler"
            raise SchedulerLost(
                f"--scheduler {address}: lost the connection to the Dask scheduler mid-run; "
                "the files written so far are complete (run the command again to finish)"
            ) from None
        return result, error

    def submit(index: int) -> Any:
        key = None
        if names is not None:
            key = f"{names[index]}-{os.urandom(6).hex()}"
        return client.submit(function, *arguments[index], pure=False, retries=RETRIES, key=key)

    live: dict[str, Any] = {}  # key -> future, submitted and not yet yielded
    try:
        if ordered:
            pending: collections.deque[tuple[int, Any]] = collections.deque()
            next_index = 0
            while next_index < len(arguments) or pending:
                while next_index < len(arguments) and len(pending) < limit:
                    future = submit(next_index)
                    live[future.key] = future
                    pending.append((next_index, future))
                    next_index += 1
                index, future = pending.popleft()
                result, error = outcome(future)
                del live[future.key]
                yield index, result, error
        else:
            indices = {}
            for index in range(len(arguments)):
                future = submit(index)
                indices[future.key] = index
                live[future.key] = future
            for future in as_completed(list(live.values()), loop=client.loop):
                result, error = outcome(future)
                del live[future.key]
                yield indices[future.key], result, error
    finally:
        if live and client.status == "running":
            client.cancel(list(live.values()))


def _scheduler_lost(client: Client, error: BaseException) -> bool:
    """Whether ``error`` (a future's) is the client having lost its scheduler."""
    if "scheduler-connection-lost" in str(error):  # FutureCancelledError's reason
        return True
    cancelled = type(error).__name__ in ("FutureCancelledError", "CancelledError")
    return cancelled and client.status != "running"


def _dask_outcome(future: Any) -> tuple[Any, BaseException | None]:
    try:
        return future.result(), None
    except Exception as error:  # raised RETRIES + 1 times, or KilledWorker
        return None, error
