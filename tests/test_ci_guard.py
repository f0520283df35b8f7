"""With ``CI`` set, nothing skips silently: the pytest hooks of ``ci_guard`` and ``make pytest``.

Each check runs a real pytest (or make) in a subprocess, once with ``CI=true`` and once
without, so that it shows both that the environment really hides what a test needs (the
run without CI skips) and that CI turns that into a failure.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ElementTree
from pathlib import Path

import pytest
from ci_guard import ci_requested

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
TIMEOUT = 300

SAMPLE = """
import pytest

def test_passes():
    pass

def test_skip_in_call():
    pytest.skip("no GL here")

@pytest.mark.skipif(True, reason="needs a display")
def test_skipif_mark():
    pass

@pytest.fixture
def context():
    pytest.skip("no EGL context")

def test_skip_in_fixture(context):
    pass

def test_importorskip():
    pytest.importorskip("a_module_that_is_not_installed_anywhere")

@pytest.mark.parametrize("value", [])
def test_empty_parameters(value):
    pass

@pytest.mark.xfail(reason="a known bug", strict=True)
def test_expected_failure():
    assert False
"""

MODULE_SKIP = """
import pytest

pytest.importorskip("a_module_that_is_not_installed_anywhere")

def test_never_collected():
    pass
"""


def _environment(ci: bool, **changes: str | None) -> dict[str, str]:
    env = {key: value for key, value in os.environ.items() if key not in ("CI", "DISPLAY")}
    if ci:
        env["CI"] = "true"
    for key, value in changes.items():
        if value is None:
            env.pop(key, None)
        else:
            env[key] = value
    env.pop("PYTEST_ADDOPTS", None)
    return env


def _outcomes(junit: Path) -> dict[str, str]:
    """Test name -> passed / failed / error / skipped (xfail shows as skipped) from JUnit XML."""
    outcomes: dict[str, str] = {}
    for case in ElementTree.parse(junit).getroot().iter("testcase"):
        kinds = [child.tag for child in case if child.tag in ("failure", "error", "skipped")]
        name = case.get("name") or case.get("classname") or "?"
        outcomes[name] = kinds[0] if kinds else "passed"
    return outcomes


def _pytest(
    args: list[str], env: dict[str, str], cwd: Path, junit: Path
) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "pytest", "-p", "no:cacheprovider", f"--junitxml={junit}", *args],
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
        timeout=TIMEOUT,
        check=False,
    )


@pytest.mark.parametrize(
    ("value", "expected"),
    [
        ("true", True),
        ("1", True),
        ("yes", True),
        ("TRUE", True),
        ("", False),
        ("0", False),
        ("false", False),
        (" False ", False),
        ("no", False),
        ("off", False),
    ],
)
def test_ci_values(value: str, expected: bool) -> None:
    assert ci_requested({"CI": value}) is expected
    assert ci_requested({}) is False


@pytest.mark.parametrize("ci", [False, True], ids=["without-ci", "with-ci"])
def test_every_kind_of_skip_fails_under_ci(tmp_path: Path, ci: bool) -> None:
    (tmp_path / "pytest.ini").write_text("[pytest]\n")
    (tmp_path / "test_sample.py").write_text(SAMPLE)
    (tmp_path / "test_module_skip.py").write_text(MODULE_SKIP)
    env = _environment(ci, PYTHONPATH=str(HERE))
    junit = tmp_path / "junit.xml"
    args = ["-p", "ci_guard", "-c", "pytest.ini", "--continue-on-collection-errors"]
    completed = _pytest([*args, "test_sample.py", "test_module_skip.py"], env, tmp_path, junit)
    outcomes = _outcomes(junit)
    log = completed.stdout + completed.stderr
    skips = (
        "test_skip_in_call",
        "test_skipif_mark",
        "test_skip_in_fixture",
        "test_importorskip",
        next(name for name in outcomes if name.startswith("test_empty_parameters")),
    )
    assert outcomes["test_passes"] == "passed", log
    assert outcomes["test_expected_failure"] == "skipped", log  # xfail stays an xfail
    module = next(name for name in outcomes if "test_module_skip" in name)
    if ci:
        assert completed.returncode == 1, log
        for name in skips:
            assert outcomes[name] in ("failure", "error"), (name, log)
        assert outcomes[module] == "error", log
        assert "no EGL context" in log and "where a skip fails" in log
    else:
        assert completed.returncode == 0, log
        for name in skips:
            assert outcomes[name] == "skipped", (name, log)
        assert outcomes[module] == "skipped", log


REAL_TESTS = [
    # no EGL: the GPU fixture of tests/gpu and tests/material, and the gallery's GPU backend
    "tests/gpu/test_gpu_render.py::test_default_window_and_explicit_window",
    "tests/material/test_material_preview_gl.py::test_render_size_and_camera",
    "tests/test_gallery.py::test_gpu_gallery_matches_cpu",
    # no DISPLAY: the GUI tests
    "tests/gui/test_app_e2e.py::test_frames_and_screenshot_flags",
    "tests/material/test_material_gui.py::test_panel_under_the_test_engine",
]


def _hidden(tmp_path: Path, ci: bool) -> dict[str, str]:
    """An environment without EGL (glvnd finds no vendor), DISPLAY or nbformat."""
    stub = tmp_path / "stubs" / "nbformat"
    stub.mkdir(parents=True, exist_ok=True)
    (stub / "__init__.py").write_text(
        'raise ModuleNotFoundError("nbformat hidden by the test", name="nbformat")\n'
    )
    return _environment(
        ci,
        __EGL_VENDOR_LIBRARY_FILENAMES=str(tmp_path / "no-such-vendor.json"),
        PYTHONPATH=str(tmp_path / "stubs"),
    )


@pytest.mark.parametrize("ci", [False, True], ids=["without-ci", "with-ci"])
def test_missing_gl_and_display_fail_the_real_tests_under_ci(tmp_path: Path, ci: bool) -> None:
    junit = tmp_path / "junit.xml"
    completed = _pytest(REAL_TESTS, _hidden(tmp_path, ci), ROOT, junit)
    log = completed.stdout[-6000:] + completed.stderr[-3000:]
    outcomes = _outcomes(junit)
    assert len(outcomes) == len(REAL_TESTS), log
    if ci:
        assert completed.returncode == 1, log
        assert set(outcomes.values()) <= {"failure", "error"}, (outcomes, log)
        assert "where a skip fails" in log
    else:
        assert completed.returncode == 0, log
        assert set(outcomes.values()) == {"skipped"}, (outcomes, log)


@pytest.mark.parametrize("ci", [False, True], ids=["without-ci", "with-ci"])
def test_missing_notebook_package_fails_the_run_under_ci(tmp_path: Path, ci: bool) -> None:
    junit = tmp_path / "junit.xml"
    args = ["tests/test_notebooks.py", "tests/test_goldens.py::test_pcg_matches_goldens"]
    completed = _pytest(args, _hidden(tmp_path, ci), ROOT, junit)
    log = completed.stdout[-4000:] + completed.stderr[-2000:]
    assert "nbformat hidden by the test" in log
    if ci:
        # a module skipped at collection is a collection error: pytest stops with status 2
        assert completed.returncode == 2, log
        assert "where a skip fails" in log
    else:
        assert completed.returncode == 0, log
        assert sorted(_outcomes(junit).values()) == ["passed", "skipped"], log


@pytest.mark.parametrize("ci", ["", "true"], ids=["without-ci", "with-ci"])
def test_make_pytest_without_xvfb_run(tmp_path: Path, ci: str) -> None:
    """``make pytest`` without xvfb-run on the PATH: a note and plain pytest, or with CI an
    error. The venv's python is replaced by a stand-in that only says it ran, so the real
    suite never starts from here."""
    make = shutil.which("make")
    assert make is not None, "make is needed (Debian package make)"
    tools = tmp_path / "bin"
    tools.mkdir()
    for tool in ("bash", "dpkg-query", "grep", "tr", "printf"):
        found = shutil.which(tool)
        if found:
            (tools / tool).symlink_to(found)
    assert shutil.which("xvfb-run", path=str(tools)) is None
    venv = tmp_path / "venv"
    venv.mkdir()
    (venv / "python").write_text('#!/bin/sh\necho "stand-in pytest ran: $*"\n')
    (venv / "python").chmod(0o755)
    completed = subprocess.run(
        [
            make,
            "-s",
            "-C",
            str(ROOT),
            "-o",
            "system-deps",
            "-o",
            ".venv/.installed-stamp",
            "pytest",
            f"BIN={venv}",
        ],
        env={"PATH": str(tools), "CI": ci, "HOME": str(tmp_path)},
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )
    log = completed.stdout + completed.stderr
    if ci:
        assert completed.returncode != 0, log
        assert "xvfb-run is missing" in log
        assert "stand-in pytest ran" not in log
    else:
        assert completed.returncode == 0, log
        assert "stand-in pytest ran: -m pytest" in log
        assert "GUI tests will be skipped" in log


def test_no_test_reads_ci_itself() -> None:
    """Tests learn whether CI runs only through the guard (a skip, which CI turns into a
    failure, or ``ci_guard.ci_requested``), never by reading ``CI`` themselves: a direct
    ``os.environ.get("CI")`` treats ``CI=false`` or ``CI=0`` as CI."""
    import re

    direct = re.compile(r"""environ(\.get\(\s*|\[\s*)["']CI["']|getenv\(\s*["']CI["']""")
    allowed = {HERE / "ci_guard.py", Path(__file__).resolve()}
    readers = [
        f"{path.relative_to(ROOT)}:{number}"
        for path in sorted(HERE.rglob("*.py"))
        if path not in allowed
        for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1)
        if direct.search(line)
    ]
    assert readers == [], f"read CI through tests/ci_guard.py: {readers}"
