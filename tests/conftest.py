"""Root of the test suite: the CI guard hooks, and ``tests/`` importable from every test.

Being here, in ``tests/`` (no ``__init__.py``), puts ``tests/`` on ``sys.path`` for every test
module, also ``tests/gpu/...`` run alone, so the helper modules beside it (``goldens``,
``spec_helpers``) import everywhere.

With ``CI`` set, a skipped test fails instead (see ``ci_guard``).
"""

from __future__ import annotations

from ci_guard import pytest_make_collect_report, pytest_runtest_makereport

__all__ = ["pytest_make_collect_report", "pytest_runtest_makereport"]
