"""Start-up of a GUI session and the background jobs, without a window."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from designer.gui import files
from designer.gui.app import Options, export_image, make_session, open_file, save_file
from designer.gui.jobs import (
    FFT_SEGMENT,
    THUMB_SIZE,
    HeatJob,
    MeasuredHeatJob,
    MeasureJob,
    PreviewJob,
    heat_map,
    measure,
    measured_heat,
    measured_heat_segment,
    render_preview,
    thumbnails,
)
from designer.gui.preview import PreviewRequest
from designer.spec import load_spec, replace, save_spec

DEFAULT = Path(__file__).resolve().parents[2] / "presets" / "default.json"


@pytest.fixture(autouse=True)
def state_dir(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    folder = tmp_path / "state"
    monkeypatch.setenv(files.STATE_DIR_ENV, str(folder))
    return folder


def test_session_opens_spec(tmp_path: Path) -> None:
    path = tmp_path / "d.json"
    save_spec(replace(load_spec(DEFAULT), seed=3), path)
    session = make_session(str(path))
    assert session.state.spec.seed == 3
    assert session.state.path == str(path)
    assert not session.state.dirty and session.state.error is None


def test_bad_spec_starts_with_default_and_shows_error(tmp_path: Path) -> None:
    bad = tmp_path / "bad.json"
    bad.write_text('{"format": "gabor-noise-spec", "version": 1}')
    session = make_session(str(bad))
    assert session.state.spec == load_spec(DEFAULT)
    assert session.state.path is None
    assert session.state.error is not None and "bad.json" in session.state.error
    assert session.error_open_requested


def test_recovery_is_offered(tmp_path: Path) -> None:
    changed = replace(load_spec(DEFAULT), seed=99)
    files.write_recovery(changed, None)
    session = make_session(None, Options(frames=1))
    assert session.state.recovery_offer is not None
    assert session.state.recovery_offer.spec == changed


def test_open_bad_file_keeps_design(tmp_path: Path) -> None:
    session = make_session(None)
    before = session.state.spec
    bad = tmp_path / "x.json"
    bad.write_text("[]")
    assert not open_file(session, str(bad))
    assert session.state.spec == before
    assert "x.json" in (session.state.error or "")


def test_save_marks_clean_and_export_does_not(tmp_path: Path) -> None:
    session = make_session(None)
    session.state.history.push(replace(session.state.spec, seed=5), "seed")  # the spec follows
    assert session.state.dirty
    target = tmp_path / "out.json"
    assert save_file(session, str(export := tmp_path / "copy.json"), export=True)
    assert session.state.dirty and load_spec(export).seed == 5
    assert save_file(session, str(target))
    assert not session.state.dirty and session.state.path == str(target)
    assert load_spec(target) == session.state.spec
    files.write_recovery(session.state.spec, None)
    assert save_file(session)  # to its own file; clears the recovery file
    assert files.read_recovery() is None


def test_save_without_path_asks_for_one() -> None:
    session = make_session(None)
    assert not save_file(session)
    assert session.dialog.mode == "save_as" and session.dialog.open_requested


def test_save_to_missing_folder_shows_error(tmp_path: Path) -> None:
    session = make_session(None)
    assert not save_file(session, str(tmp_path / "missing" / "x.json"))
    assert session.state.error is not None


def test_export_image_png(tmp_path: Path) -> None:
    from PIL import Image

    session = make_session(None)
    target = tmp_path / "noise.png"
    assert export_image(session, str(target), size=64)
    with Image.open(target) as image:
        assert image.size == (64, 64)
    assert not export_image(session, str(tmp_path / "noise.xyz"), size=16)
    assert session.state.error is not None


def test_jobs() -> None:
    spec = load_spec(DEFAULT)
    image = render_preview(PreviewJob(PreviewRequest("k", 64), spec, (0.0, 0.0, 1.0, 1.0)))
    assert image.shape == (64, 64) and image.dtype == np.float32
    assert abs(float(image.std()) - 1.0) < 0.5
    heat = heat_map(HeatJob(spec, (-40.0, -40.0, 40.0, 40.0), 16, 4.0))
    assert len(heat) == 16 * 16 * 4
    spectrum = measure(MeasureJob(spec, image, (1 / 64, 1 / 64)))
    assert spectrum.shape == (FFT_SEGMENT, FFT_SEGMENT)
    thumbs = thumbnails(tuple(files.list_presets(DEFAULT.parent))[:2])
    assert all(len(v) == THUMB_SIZE * THUMB_SIZE * 4 for v in thumbs.values())


def test_heat_map_peaks_at_region_radius() -> None:
    spec = load_spec(DEFAULT)  # ring 24..32 cycles/unit
    grid = 64
    data = np.frombuffer(heat_map(HeatJob(spec, (-50.0, -50.0, 50.0, 50.0), grid, 4.0)), np.uint8)
    alpha = data.reshape(grid, grid, 4)[..., 3].astype(float)
    rows, cols = np.nonzero(alpha >= alpha.max() - 1)
    centres = -50.0 + (np.stack([cols, rows], axis=1) + 0.5) * 100.0 / grid
    radii = np.hypot(centres[:, 0], centres[:, 1])
    assert 22.0 < float(np.median(radii)) < 34.0


def test_measured_heat_segment() -> None:
    assert [measured_heat_segment(n) for n in (512, 128, 2048, 10)] == [256, 64, 256, 8]


def test_measured_heat_map_peaks_at_region_radius_on_the_preview_grid() -> None:
    """The measured heat map of a rendered preview: bounds are the preview's frequency grid
    (+-Nyquist, pixel edges) and the strongest bins lie in the painted ring (24..32 c/u).

    Deterministic (the spec's seed); the ring is 4 bins of 2 c/u wide, and the median radius
    of the brightest bins is asked to lie within one bin of the ring."""
    from designer.api import render

    spec = load_spec(DEFAULT)
    size = 256
    image = render(spec, size, size, (0.0, 0.0, 1.0, 1.0), backend="cpu")
    segment = measured_heat_segment(size)
    data, width, height, bounds = measured_heat(
        MeasuredHeatJob(image, (1.0 / size, 1.0 / size), segment, 4.0)
    )
    assert (width, height) == (segment, segment) and len(data) == segment * segment * 4
    step = size / segment  # cycles per unit between bins
    nyquist = size / 2
    edges = (-nyquist - step / 2, -nyquist - step / 2, nyquist - step / 2, nyquist - step / 2)
    assert bounds == pytest.approx(edges)
    alpha = np.frombuffer(data, np.uint8).reshape(height, width, 4)[..., 3].astype(float)
    rows, cols = np.nonzero(alpha >= np.percentile(alpha, 99))
    fx = bounds[0] + (cols + 0.5) * step
    fy = bounds[3] - (rows + 0.5) * step  # row 0 is the highest f_y
    radius = float(np.median(np.hypot(fx, fy)))
    assert 24.0 - step < radius < 32.0 + step


def test_interactive_sessions_idle_and_automation_does_not() -> None:
    """A still window drops to hello_imgui's idle rate (measured: 9 fps and 13 % of a core
    instead of ~100 fps on both cores); --frames and --replay-drag measure frames at full rate."""
    from designer.gui.app import build_runner_params

    assert build_runner_params(make_session(None, Options())).fps_idling.enable_idling
    for options in (Options(frames=10), Options(replay_drag=True)):
        assert not build_runner_params(make_session(None, options)).fps_idling.enable_idling


def test_runner_params_avoid_costly_fill_on_software_gl() -> None:
    """The two settings that took the llvmpipe frame from ~50 ms to ~12 ms (bench_gui.py):
    no MSAA framebuffer, and no per-window background quads under the docked windows."""
    from imgui_bundle import imgui

    from designer.gui.app import BACKGROUND, build_runner_params

    params = build_runner_params(make_session(None, Options(frames=1)))
    assert params.renderer_backend_options.open_gl_options.anti_aliasing_samples == 0
    clear = params.imgui_window_params.background_color
    assert (clear.x, clear.y, clear.z, clear.w) == pytest.approx(BACKGROUND)
    imgui.create_context()
    try:
        params.callbacks.setup_imgui_style()
        style = imgui.get_style()
        for colour in (imgui.Col_.window_bg, imgui.Col_.docking_empty_bg, imgui.Col_.child_bg):
            assert style.color_(colour).w == 0.0
        assert style.color_(imgui.Col_.popup_bg).w > 0.9  # menus and popups stay opaque
    finally:
        imgui.destroy_context()


class _DoneWorker:
    """A worker whose job is already finished (what ``LatestWorker.take`` hands the frame)."""

    def __init__(self, result: object) -> None:
        self.result: object | None = result

    def take(self) -> object | None:
        result, self.result = self.result, None
        return result


def test_import_from_image_is_one_undoable_edit(tmp_path: Path) -> None:
    """The fit job (as the worker process runs it) and its application in the frame: the
    fitted spec replaces the design as one undo step, the exemplar's spectrum is the heat map,
    the panel's lines give the figures; undo restores the design."""
    import OpenImageIO as oiio

    from designer import render
    from designer.gui.frame import update_fit, update_heat
    from designer.gui.jobs import FitJob, fit_exemplar
    from designer.gui.panels.exemplar import exemplar_lines
    from designer.gui.worker import Result
    from designer.spec import parse_spec

    spec = parse_spec(
        {
            "format": "gabor-noise-spec",
            "version": 3,
            "name": "x",
            "seed": 2,
            "kernel": {"bandwidth": 10},
            "regions": [{"frequency": [30, 36], "orientation": [40, 70]}],
        }
    )
    unit = np.clip(0.5 + render(spec, 192, 128, window=[0, 0, 1.5, 1], backend="cpu") / 6, 0, 1)
    path = tmp_path / "ex.png"
    output = oiio.ImageOutput.create(str(path))
    output.open(str(path), oiio.ImageSpec(192, 128, 1, oiio.UINT8))
    output.write_image(np.round(unit * 255).astype(np.uint8)[:, :, None])
    output.close()
    job = FitJob(str(path), regions=2)
    fitted = fit_exemplar(job)
    assert 1 <= len(fitted.spec.regions) <= 2 and fitted.spec.view.window == (0, 0, 1, 128 / 192)

    session = make_session(None)
    before = session.state.spec
    session.workers.fit = _DoneWorker(Result(job, fitted, None, 1.0))  # type: ignore[assignment]
    update_fit(session)
    state = session.state
    assert state.spec == fitted.spec and state.history.undo_label == "import from image"
    assert state.flags.heatmap_exemplar and not state.flags.heatmap_measured
    assert session.exemplar is fitted and "imported" in state.status
    lines = exemplar_lines(session)
    assert str(path) in lines[0] and f"{fitted.fidelity:.3f}" in lines[1]
    state.canvas = state.canvas.with_rect(0, 0, 400, 400)
    update_heat(session)
    assert session.a.view.heat_key is not None and session.a.view.heat_key[0] == "exemplar"
    from designer.gui.state import undo

    assert undo(state) and state.spec == before

    failed = FitJob(str(tmp_path / "missing.png"))
    session.workers.fit = _DoneWorker(  # type: ignore[assignment]
        Result(failed, None, "ImageIOError: cannot read", 0.1)
    )
    update_fit(session)
    assert session.error_open_requested and "missing.png" in (state.error or "")
    assert state.spec == before
