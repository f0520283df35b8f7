"""End-to-end test of the variation brushes (``e2e_brush.py``): a comb stroke and a mask stroke
painted on the preview, one undone, Save As, the file reopened: its maps round-trip and it
renders as the edited design; then a live stroke: halfway through the drag the preview already
shows it, and it is one undo step. Screenshots with the overlay are written beside the results
(``e2e-brush-comb.png``, ``e2e-brush-mask-overlay.png``, ``e2e-brush-live.png`` mid-drag).
Run under ``xvfb-run``."""

from __future__ import annotations

import json
import shutil
import sys
from pathlib import Path
from typing import Any

import pytest
from test_app_e2e import ROOT, _check, _env, _run

pytestmark = [pytest.mark.gl]

DRIVER = Path(__file__).with_name("e2e_brush.py")
SCENARIOS = ("comb", "local", "mask", "undo", "save_reopen", "live")


@pytest.fixture(scope="module")
def results(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    import os

    if not os.environ.get("DISPLAY"):
        pytest.skip("needs a display (run under xvfb-run)")
    root = tmp_path_factory.mktemp("gui-brush-e2e")
    presets = root / "presets"
    presets.mkdir()
    shutil.copy(ROOT / "presets" / "default.json", presets / "default.json")
    shutil.copy(ROOT / "presets" / "stripes.json", root / "stripes.json")
    (root / "state").mkdir()
    out = root / "results.json"
    keep = os.environ.get("GABOR_DESIGNER_BRUSH_E2E_DIR")
    out_dir = Path(keep) if keep else root
    out_dir.mkdir(parents=True, exist_ok=True)
    proc = _run(
        [sys.executable, str(DRIVER), str(out), str(out_dir), str(root / "stripes.json")],
        _env(root / "state", presets),
    )
    assert out.is_file(), f"the app did not finish (exit {proc.returncode}):\n{proc.stdout[-6000:]}"
    data: dict[str, Any] = json.loads(out.read_text())
    data["log"] = proc.stdout
    data["returncode"] = proc.returncode
    data["dir"] = str(out_dir)
    return data


def test_the_brush_run_exits_by_itself(results: dict[str, Any]) -> None:
    assert results["returncode"] == 0, results["log"][-3000:]
    assert sorted(results["done"]) == sorted(SCENARIOS)


@pytest.mark.parametrize("name", SCENARIOS)
def test_brush_interaction(results: dict[str, Any], name: str) -> None:
    _check(results, name)


@pytest.mark.parametrize(
    "name",
    [
        "e2e-brush-comb.png",
        "e2e-brush-local.png",
        "e2e-brush-mask-overlay.png",
        "e2e-brush-live.png",
    ],
)
def test_overlay_screenshots_written(results: dict[str, Any], name: str) -> None:
    assert (Path(results["dir"]) / name).stat().st_size > 10_000
