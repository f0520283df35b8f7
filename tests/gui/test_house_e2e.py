"""End-to-end tests of the house of the GUI (``e2e_app.py house``): the A | B split drawn over
*Tile*, the Save / Discard / Cancel question on quitting with unsaved changes (File > Quit and
the window's close button), and a file action added to ``FILE_ACTIONS`` by the test showing up
in the File menu and the browser. Run like ``test_app_e2e.py`` (under ``xvfb-run``)."""

from __future__ import annotations

import json
import os
import shutil
import sys
from pathlib import Path
from typing import Any

import pytest
from test_app_e2e import DRIVER, ROOT, _check, _env, _run

pytestmark = [
    pytest.mark.gl,
    pytest.mark.skipif(
        not os.environ.get("DISPLAY"), reason="needs a display (run under xvfb-run)"
    ),
]

SCENARIOS = ("file_action_row", "tile_split", "quit_question")


@pytest.fixture(scope="module")
def results(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    root = tmp_path_factory.mktemp("gui-house-e2e")
    presets = root / "presets"
    presets.mkdir()
    shutil.copy(ROOT / "presets" / "default.json", presets / "default.json")
    (root / "state").mkdir()
    out = root / "results.json"
    proc = _run(
        [sys.executable, str(DRIVER), "house", str(out), str(root / "unused.png")],
        _env(root / "state", presets),
    )
    assert out.is_file(), f"the app did not finish (exit {proc.returncode}):\n{proc.stdout[-6000:]}"
    data: dict[str, Any] = json.loads(out.read_text())
    data["log"] = proc.stdout
    data["returncode"] = proc.returncode
    data["dir"] = str(root)
    return data


def test_the_house_run_exits_by_itself(results: dict[str, Any]) -> None:
    assert results["returncode"] == 0, results["log"][-3000:]
    assert sorted(results["done"]) == sorted(SCENARIOS)


@pytest.mark.parametrize("name", SCENARIOS)
def test_house_interaction(results: dict[str, Any], name: str) -> None:
    _check(results, name)


def test_tile_split_screenshot_written(results: dict[str, Any]) -> None:
    assert (Path(results["dir"]) / "e2e-tile-split.png").stat().st_size > 10_000
