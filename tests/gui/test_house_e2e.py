"""End-to-end tests of the house of the GUI (``e2e_app.py house``): the A | B split drawn over
*Tile*, the Save / Discard / Cancel question on quitting with unsaved changes (File > Quit and
the window's close button), a file action added to ``FILE_ACTIONS`` by the test showing up
in the File menu and the browser, and the rows the browser draws (``browser_rows``: a folder
of 2 subfolders, 3 specs and a PNG; File > Open draws the folders then the specs, Export
Texture Set the folders then the files greyed, its type *Folders* the folders alone), and the
pixels of the A | B split (``split_pixels``, and ``tile_split`` over *Tile*): left of the split
line the screenshot shows A's own render, right of it B's (A and B differ by seed / F max),
each colormapped and sampled as the texture is drawn, within a mean of 2 levels of 255 (0.3
measured) and at least 15 away from the other design (25-49 measured). Run like
``test_app_e2e.py`` (under ``xvfb-run``)."""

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

SCENARIOS = ("file_action_row", "browser_rows", "split_pixels", "tile_split", "quit_question")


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


@pytest.mark.parametrize("name", ["split-pixels", "tile-split-pixels"])
def test_split_pixels_were_compared_on_both_sides(results: dict[str, Any], name: str) -> None:
    """Both sides of the split were measured (one square each without Tile, two with it)."""
    figures = results["notes"].get(f"{name}_pixels", {})
    squares = 2 if name.startswith("tile") else 1
    assert all(len(figures.get(key, [])) == squares for key in ("a_own", "b_own")), figures
