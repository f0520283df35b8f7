"""Pytest hooks: with ``CI`` set, a skipped test is a failed one (not a test module).

GL tests skip when no EGL context can be made, GUI tests when there is no ``DISPLAY``, the
notebook tests when nbformat, nbclient or ipykernel are missing. On a developer's machine
that is a convenience; in CI it would hide a broken environment behind a green run, because
CI promises all of them (``make test`` installs Mesa EGL/llvmpipe, Xvfb and the dev extra,
and runs pytest under ``xvfb-run``). So when the environment variable ``CI`` is set to
anything but ``""``, ``0``, ``false``, ``no`` or ``off``, every skip, of any kind (a
``skip``/``skipif`` mark, ``pytest.skip`` in a fixture or test, ``importorskip``, an empty
parameter set), is reported as a failure with its reason. Expected failures (``xfail``) are
left alone. A skip at collection (a module-level ``importorskip``) becomes a collection
error, which stops the run.

``tests/conftest.py`` imports these hooks; ``tests/test_ci_guard.py`` checks them.
"""

from __future__ import annotations

import os
from collections.abc import Generator, Mapping
from typing import Any

import pytest

__all__ = ["ci_requested", "pytest_make_collect_report", "pytest_runtest_makereport"]

_FALSE = ("", "0", "false", "no", "off")


def ci_requested(environ: Mapping[str, str] | None = None) -> bool:
    """Whether ``CI`` is set to a true value (``CI=true`` as CI services set it)."""
    value = (os.environ if environ is None else environ).get("CI", "")
    return value.strip().lower() not in _FALSE


def _reason(longrepr: Any) -> str:
    """The message of a skip report (a (path, line, message) tuple, or text)."""
    if isinstance(longrepr, tuple) and len(longrepr) == 3:
        path, line, message = longrepr
        return f"{message} ({path}:{line})"
    return str(longrepr)


def _as_failure(report: pytest.TestReport | pytest.CollectReport) -> None:
    reason = _reason(report.longrepr)
    report.outcome = "failed"
    report.longrepr = (
        f"skipped with CI={os.environ.get('CI', '')!r}, where a skip fails: {reason}\n"
        "CI promises an OpenGL 4.3 context through EGL, an X display (xvfb-run) and the "
        "notebook packages (.ci/system-deps.sh, the dev extra); unset CI to allow skips."
    )


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(
    item: pytest.Item, call: pytest.CallInfo[None]
) -> Generator[None, Any, None]:
    """Turn a skipped setup, call or teardown into a failure when CI is set."""
    outcome = yield
    report: pytest.TestReport = outcome.get_result()
    if report.skipped and not hasattr(report, "wasxfail") and ci_requested():
        _as_failure(report)


@pytest.hookimpl(hookwrapper=True)
def pytest_make_collect_report(collector: pytest.Collector) -> Generator[None, Any, None]:
    """Turn a module skipped at collection into a collection error when CI is set."""
    outcome = yield
    report: pytest.CollectReport = outcome.get_result()
    if report.skipped and ci_requested():
        _as_failure(report)
