"""The GUI's GPU preview path (``designer.gui.frame.render_gpu``) for every kind of noise."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from designer.api import render
from designer.gpu import GpuRenderer
from designer.gui import files
from designer.gui.app import make_session
from designer.gui.frame import render_gpu
from designer.gui.preview import PreviewRequest
from designer.spec import load_spec

PRESETS = Path(__file__).resolve().parents[2] / "presets"


@pytest.mark.gl
@pytest.mark.parametrize("name", ["default", "solid-marble", "surface-plaster"])
def test_gpu_preview_matches_reference(
    name: str, renderer: GpuRenderer, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """2D, solid and surface designs all preview on the GPU, equal to the CPU reference
    (tolerance 1e-3: the renderer's parity bound, tests/gpu/test_gpu_render.py)."""
    monkeypatch.setenv(files.STATE_DIR_ENV, str(tmp_path))
    spec = load_spec(PRESETS / f"{name}.json")
    session = make_session(str(PRESETS / f"{name}.json"))
    session.gl.gpu = renderer  # no GL context of imgui's: textures are not uploaded
    window = spec.view.window
    request = PreviewRequest((spec, window), 64)
    render_gpu(session, request, spec, window)
    assert session.a.view.error is None
    assert session.a.view.image is not None and session.a.view.image.shape == (64, 64)
    expected = render(spec, 64, 64, window, backend="cpu")
    assert float(np.std(expected)) > 0.3  # a real image, not a blank one
    np.testing.assert_allclose(session.a.view.image, expected, atol=1e-3)
    assert session.a.scheduler.current_shown == request


@pytest.mark.gl
def test_zoomed_out_preview_is_anti_aliased(
    renderer: GpuRenderer, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Zoomed out 16 times, the default design (F up to 32 cycles/unit, a = 16) is far above
    the 64-pixel preview's Nyquist frequency (2 cycles/unit): the preview is the filtered
    render (a fading grey), and with the flag off the aliased point samples."""
    monkeypatch.setenv(files.STATE_DIR_ENV, str(tmp_path))
    spec = load_spec(PRESETS / "default.json")
    session = make_session(str(PRESETS / "default.json"))
    session.gl.gpu = renderer
    x0, y0, x1, y1 = spec.view.window
    window = (x0, y0, x0 + 16 * (x1 - x0), y0 + 16 * (y1 - y0))
    request = PreviewRequest((spec, window), 64)
    render_gpu(session, request, spec, window)
    filtered = session.a.view.image
    assert filtered is not None
    expected = render(spec, 64, 64, window, backend="cpu", antialias=True)
    np.testing.assert_allclose(filtered, expected, atol=1e-4)
    assert float(np.var(filtered)) < 0.01
    spacing = (window[2] - window[0]) / 64
    assert session.a.view.filter == pytest.approx((spacing / 2, spacing / 2))
    session.state.flags.antialias = False
    render_gpu(session, PreviewRequest((spec, window), 64), spec, window)
    assert session.a.view.image is not None and float(np.var(session.a.view.image)) > 0.5
    assert session.a.view.filter is None
    # at the design's own window the 64-pixel draft does not alias: no filter, exact samples
    session.state.flags.antialias = True
    render_gpu(session, PreviewRequest((spec, spec.view.window), 512), spec, spec.view.window)
    assert session.a.view.filter is None
