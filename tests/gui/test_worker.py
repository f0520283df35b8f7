"""The latest-request worker used for spectra (no window)."""

from __future__ import annotations

import operator
import threading
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context

from designer.gui.worker import LatestWorker


def test_result_comes_back() -> None:
    worker: LatestWorker[int, int] = LatestWorker(lambda k: k * 2)
    try:
        worker.submit(21)
        assert worker.wait_idle(5.0)
        result = worker.take()
        assert result is not None and result.key == 21 and result.value == 42
        assert result.error is None and result.seconds >= 0
        assert worker.take() is None
    finally:
        worker.stop()


def test_only_latest_pending_request_runs() -> None:
    gate = threading.Event()
    started = threading.Event()
    seen: list[int] = []

    def job(key: int) -> int:
        if key == 0:
            started.set()
            gate.wait(5.0)
        seen.append(key)
        return key

    worker: LatestWorker[int, int] = LatestWorker(job)
    try:
        worker.submit(0)
        assert started.wait(5.0)
        for key in range(1, 10):
            worker.submit(key)
        gate.set()
        assert worker.wait_idle(5.0)
        assert seen == [0, 9]
        result = worker.take()
        assert result is not None and result.key == 9
    finally:
        worker.stop()


def test_errors_are_reported_not_raised() -> None:
    def job(key: int) -> int:
        raise ValueError(f"bad {key}")

    worker: LatestWorker[int, int] = LatestWorker(job)
    try:
        worker.submit(3)
        assert worker.wait_idle(5.0)
        result = worker.take()
        assert result is not None and result.value is None
        assert result.error == "ValueError: bad 3"
        worker.submit(4)  # the thread survived
        assert worker.wait_idle(5.0)
        assert worker.take() is not None
    finally:
        worker.stop()


def test_jobs_can_run_in_another_process() -> None:
    with ProcessPoolExecutor(1, mp_context=get_context("spawn")) as pool:
        worker: LatestWorker[int, int] = LatestWorker(operator.neg, executor=pool)
        try:
            worker.submit(5)
            assert worker.wait_idle(60.0)
            result = worker.take()
            assert result is not None and result.value == -5
        finally:
            worker.stop()
