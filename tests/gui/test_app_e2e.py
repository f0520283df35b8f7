"""End-to-end tests of the GUI under Xvfb: the real app driven by the imgui test engine.

The app runs in a subprocess (``e2e_app.py``) so that a crash fails these tests instead of
killing pytest. They need a display: ``make test`` runs pytest under ``xvfb-run``; without
``DISPLAY`` they are skipped (with DISPLAY set they always run; with ``CI`` set a skip is a
failure, see ``tests/ci_guard.py``).

The screenshot taken after painting a region is kept at ``out/gui/e2e-after-paint.png``
(override with ``$GABOR_DESIGNER_E2E_SCREENSHOT``); the one after File > Import from image
(the exemplar's spectrum under the fitted regions, the exemplar beside the preview) is
written beside the results file, ``e2e-import.png``, as are those of the Help window
(``e2e-help.png``), of the A | B split (``e2e-compare.png``), of the file browser
(``e2e-browser.png``, ``e2e-overwrite.png``: the overwrite question) and of File > Recent after
the restart (``e2e-recent.png``, a missing file greyed out).
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
DRIVER = Path(__file__).with_name("e2e_app.py")
SCREENSHOT = Path(
    os.environ.get("GABOR_DESIGNER_E2E_SCREENSHOT", ROOT / "out" / "gui" / "e2e-after-paint.png")
)
TIMEOUT = 600

pytestmark = [
    pytest.mark.gl,
    pytest.mark.skipif(
        not os.environ.get("DISPLAY"), reason="needs a display (run under xvfb-run)"
    ),
]


def _run(
    args: list[str], env: dict[str, str], timeout: int = TIMEOUT
) -> subprocess.CompletedProcess[str]:
    """Run a command in its own process group; kill the whole group on timeout."""
    process = subprocess.Popen(
        args,
        cwd=ROOT,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        start_new_session=True,
    )
    try:
        out, _ = process.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)
        out, _ = process.communicate()
        pytest.fail(f"{args[1:]} timed out after {timeout} s:\n{out[-4000:]}")
    return subprocess.CompletedProcess(args, process.returncode, out, "")


def _env(state: Path, presets: Path) -> dict[str, str]:
    env = dict(os.environ)
    env["GABOR_DESIGNER_STATE_DIR"] = str(state)
    env["GABOR_DESIGNER_PRESETS_DIR"] = str(presets)
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(ROOT), env.get("PYTHONPATH")]))
    env.pop("E2E_ONLY", None)
    return env


@pytest.fixture(scope="module")
def workdir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("gui-e2e")
    presets = root / "presets"
    presets.mkdir()
    shutil.copy(ROOT / "presets" / "default.json", presets / "default.json")
    good = ROOT / "presets" / "stripes.json"
    if not good.is_file():
        good = ROOT / "presets" / "default.json"
    shutil.copy(good, presets / "good-preset.json")
    (presets / "broken.json").write_text(
        '{"format": "gabor-noise-spec", "version": 1, "name": "broken", "regions": []}\n'
    )
    (root / "state").mkdir()
    return root


@pytest.fixture(scope="module")
def results(workdir: Path) -> dict[str, Any]:
    SCREENSHOT.parent.mkdir(parents=True, exist_ok=True)
    out = workdir / "results.json"
    proc = _run(
        [
            sys.executable,
            str(DRIVER),
            "main",
            str(out),
            str(SCREENSHOT),
            str(workdir / "presets" / "good-preset.json"),
        ],
        _env(workdir / "state", workdir / "presets"),
    )
    assert out.is_file(), f"the app did not finish (exit {proc.returncode}):\n{proc.stdout[-6000:]}"
    data: dict[str, Any] = json.loads(out.read_text())
    data["log"] = proc.stdout
    data["returncode"] = proc.returncode
    return data


def _check(results: dict[str, Any], name: str) -> None:
    assert name in results["done"], f"test {name} did not run"
    failures = [f for f in results["failures"] if f.startswith(f"{name}:")]
    error = results["errors"].get(name)
    status = results["statuses"].get(name)
    assert not failures and error is None and status == "success", (
        f"{name}: status {status}, failures {failures}, error {error}\n{results['log'][-3000:]}"
    )


def test_app_exits_by_itself(results: dict[str, Any]) -> None:
    assert results["returncode"] == 0, results["log"][-3000:]
    assert len(results["done"]) == len(results["statuses"]) == 29


@pytest.mark.parametrize(
    "name",
    [
        "paint",
        "edge",
        "undo",
        "edit_number",
        "save",
        "load_preset",
        "bad_preset",
        "delete_key",
        "colormap",
        "measured_heatmap",
        "import_image",
        "export_image",
        "export_shader",
        "export_texture_set",
        "tile",
        "output",
        "animation",
        "seed",
        "help",
        "compare_hold",
        "compare",
        "browser_open",
        "browser_save_overwrite",
        "browser_export_image",
        "drop",
        "recent",
        "material",
        "randomise_seed",
    ],
)
def test_interaction(results: dict[str, Any], name: str) -> None:
    _check(results, name)


def test_bad_preset_message_names_file(results: dict[str, Any]) -> None:
    message = results["notes"].get("bad_preset_error", "")
    assert "broken.json" in message and "regions" in message


def test_screenshot_after_painting_is_not_degenerate(results: dict[str, Any]) -> None:
    from PIL import Image

    _check(results, "screenshot")
    image = np.asarray(Image.open(SCREENSHOT).convert("RGB"), dtype=np.float64)
    assert image.shape[0] >= 600 and image.shape[1] >= 900
    scale = float(results["notes"].get("framebuffer_scale") or 1.0)

    def crop(rect: list[float]) -> np.ndarray:
        x, y, w, h = (round(v * scale) for v in rect)
        return image[y + 4 : y + h - 4, x + 4 : x + w - 4]

    preview = crop(results["notes"]["preview_rect"])
    canvas = crop(results["notes"]["canvas_rect"])
    assert preview.size and canvas.size
    # The noise preview has texture: strong contrast between pixels, many grey levels.
    assert preview.std() > 20, f"preview looks blank (std {preview.std():.1f})"
    assert len(np.unique(preview[..., 0])) > 50
    # The canvas shows the heat map and regions: many distinct colours, not one flat fill.
    colours = np.unique(canvas.reshape(-1, 3).astype(np.int64) @ np.array([65536, 256, 1]))
    assert len(colours) > 200, f"canvas looks blank ({len(colours)} colours)"
    assert canvas.std() > 10


@pytest.fixture(scope="module")
def restart(results: dict[str, Any], workdir: Path) -> dict[str, Any]:
    """The second start, with the state directory the first left: recovery, File > Recent."""
    out = workdir / "recovery.json"
    proc = _run(
        [sys.executable, str(DRIVER), "recovery", str(out), str(workdir / "unused.png")],
        _env(workdir / "state", workdir / "presets"),
    )
    assert out.is_file(), proc.stdout[-4000:]
    data: dict[str, Any] = json.loads(out.read_text())
    data["log"] = proc.stdout
    return data


def test_recovery_offered_on_next_start(restart: dict[str, Any]) -> None:
    _check(restart, "recovery")


def test_recent_files_survive_a_restart(results: dict[str, Any], restart: dict[str, Any]) -> None:
    _check(results, "recent")
    _check(restart, "recent_after_restart")
    # The first run opened a Recent entry after taking its note: that entry moved to the top.
    before = results["notes"]["recent"]
    after = restart["notes"]["recent"]
    assert sorted(after) == sorted(before) and len(after) >= 4
    assert dict(zip(after, restart["notes"]["recent_exists"], strict=True)) == dict(
        zip(before, results["notes"]["recent_exists"], strict=True)
    )
    assert False in restart["notes"]["recent_exists"]  # the deleted file is still listed


def test_browser_screenshots_written(results: dict[str, Any], workdir: Path) -> None:
    from PIL import Image

    _check(results, "browser_open")
    for name in ("e2e-browser.png", "e2e-overwrite.png"):
        with Image.open(workdir / name) as image:
            assert image.size[0] >= 900 and image.size[1] >= 600, name


def test_frames_and_screenshot_flags(tmp_path: Path, workdir: Path) -> None:
    shot = tmp_path / "final.png"
    proc = _run(
        [sys.executable, "-m", "designer.gui", "--frames", "20", "--screenshot", str(shot)],
        _env(tmp_path / "state", workdir / "presets"),
        timeout=300,
    )
    assert proc.returncode == 0, proc.stdout[-3000:]
    assert shot.is_file() and shot.stat().st_size > 10_000
    assert "frame time: mean" in proc.stdout and "p95" in proc.stdout


def test_bad_spec_argument_keeps_app_running(tmp_path: Path, workdir: Path) -> None:
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    proc = _run(
        [sys.executable, "-m", "designer.gui", str(bad), "--frames", "10"],
        _env(tmp_path / "state", workdir / "presets"),
        timeout=300,
    )
    assert proc.returncode == 0, proc.stdout[-3000:]
