"""The exported WebGL page in a real browser: headless Chromium, WebGL2 through SwiftShader.

Chromium is Debian's ``chromium`` package driven by Playwright, as in
``test_gallery_browser.py`` (no browser is downloaded; ``GABOR_DESIGNER_CHROMIUM`` picks
another executable). The page is opened from ``file://`` with every network request refused,
so it must be standalone. Its canvas pixels (read back with ``gl.readPixels`` through the
page's ``gnViewer`` hook) must match the designer's 8-bit render within a few levels.
A periodic spec's page is dragged across the period's edge and moved 1e5 periods out, and
must still match the (periodic) render. A screenshot goes to
``out/test-artifacts/export-webgl.png`` for people to look at.
"""

from __future__ import annotations

import base64
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray
from test_gallery_browser import CHROMIUM_ARGS, _artifacts, _chromium

import designer
from designer.colormap import apply_colormap, quantize
from designer.export import write_shader
from designer.spec import NoiseSpec, parse_spec

SIZE = 128
# WebGL2 on the CPU: SwiftShader behind ANGLE (Chromium refuses it without the unsafe flag).
WEBGL_ARGS = [
    *[arg for arg in CHROMIUM_ARGS if arg != "--disable-gpu"],
    "--use-gl=angle",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--ignore-gpu-blocklist",
]
SPECS: dict[str, dict[str, Any]] = {
    "2d": {
        "seed": 3,
        "kernel": {"bandwidth": 10, "truncation": 0.05, "impulses_per_kernel": 32},
        "regions": [
            {"frequency": [8, 12], "orientation": [0, 90], "weight": 1.0},
            {"frequency": [16, 16], "orientation": [120, 120], "weight": 2.0},
        ],
        "colormap": {"name": "viridis"},
        "view": {"window": [1e5, -2e4, 1e5 + 1, -2e4 + 1]},  # far out: still exact
    },
    "solid": {
        "seed": 9,
        "dimension": "solid",
        "kernel": {"bandwidth": 8, "truncation": 0.05, "impulses_per_kernel": 32},
        "regions": [{"frequency": [6, 9], "orientation": [0, 360], "elevation": [-90, 90]}],
        "colormap": {"name": "magma"},
        "view": {"window": [0, 0, 1, 1], "z": 0.3},
    },
    # tileable: the page splits its centre modulo the period and pans across the period's edge
    "periodic": {
        "version": 3,
        "seed": 21,
        "kernel": {"bandwidth": 9, "truncation": 0.05, "impulses_per_kernel": 32},
        "regions": [{"frequency": [10, 14], "orientation": [0, 360]}],
        "colormap": {"name": "viridis"},
        "view": {"window": [0.5, -0.25, 1.5, 0.75], "periodic": True},
    },
}


def _spec(name: str) -> NoiseSpec:
    data: dict[str, Any] = {"format": "gabor-noise-spec", "version": 1, "name": f"web-{name}"}
    data.update(SPECS[name])
    return parse_spec(data)


def _expected(spec: NoiseSpec, window: Any = None) -> NDArray[np.int64]:
    image = designer.render(spec, SIZE, SIZE, window=window, backend="cpu")
    return quantize(apply_colormap(image, spec.colormap.resolved_stops()), 8).astype(np.int64)


def _canvas(page: Any) -> NDArray[np.int64]:
    encoded = page.evaluate("gnViewer.pixels()")
    rgba = np.frombuffer(base64.b64decode(encoded), dtype=np.uint8).reshape(SIZE, SIZE, 4)
    return rgba[::-1, :, :3].astype(np.int64)  # readPixels gives the bottom row first


def _assert_close(shown: NDArray[np.int64], expected: NDArray[np.int64], label: str) -> None:
    """Within a few levels: 1 from rounding at level boundaries (n agrees to ~1e-5), rarely
    more where a kernel's truncation edge passes within float32 rounding of a pixel (ES 3.00
    has no `precise`; a step of at most t / sigma in n, about 2 levels)."""
    levels = np.abs(shown - expected)
    print(f"{label}: max {levels.max()} levels, {np.mean(levels > 1):.3%} of channels above 1")
    assert int(levels.max()) <= 3
    assert float(np.mean(levels > 1)) <= 0.002


@contextmanager
def offline_page() -> Iterator[tuple[Any, list[str], list[str]]]:
    """A SIZE x SIZE page in headless Chromium with WebGL2 (SwiftShader) and no network: (the
    page, the URLs it asked for and was refused, its uncaught errors)."""
    # `make test` installs both (dev extra, .ci/system-deps.sh): a missing one is a failure
    from playwright import sync_api

    executable = _chromium()
    assert executable is not None, "no Chromium (Debian package 'chromium'; .ci/system-deps.sh)"
    with sync_api.sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=executable, args=WEBGL_ARGS)
        try:
            context = browser.new_context(
                viewport={"width": SIZE, "height": SIZE}, device_scale_factor=1
            )
            requests: list[str] = []

            def refuse(route: Any) -> None:
                requests.append(route.request.url)
                route.abort()

            context.route("http*://**", refuse)  # no network: anything asked for fails
            page = context.new_page()
            errors: list[str] = []
            page.on("pageerror", lambda error: errors.append(str(error)))
            yield page, requests, errors
        finally:
            browser.close()


def open_viewer(page: Any, path: Path) -> None:
    """Open the exported page ``path`` and wait for its viewer; it must report no error."""
    page.goto(path.resolve().as_uri(), wait_until="load")
    page.wait_for_function("window.gnViewer !== undefined", timeout=60_000)
    assert page.evaluate("gnViewer.error") is None, page.evaluate("gnViewer.error")


def drag(page: Any, to: tuple[int, int]) -> None:
    """Drag the canvas from its centre (64, 64) to ``to`` (pixels), in 4 steps."""
    page.mouse.move(64, 64)
    page.mouse.down()
    page.mouse.move(*to, steps=4)
    page.mouse.up()
    page.wait_for_timeout(100)


def test_webgl_page_draws_the_noise_pans_and_zooms(tmp_path: Path) -> None:
    with offline_page() as (page, requests, errors):
        for name in SPECS:
            spec = _spec(name)
            path = tmp_path / f"{name}.html"
            write_shader(spec, path, "webgl")
            open_viewer(page, path)
            # the page fits the spec's window to the canvas (SIZE x SIZE, square window)
            assert page.evaluate("document.getElementById('gn-canvas').width") == SIZE
            np.testing.assert_allclose(page.evaluate("gnViewer.window()"), spec.view.window,
                                       rtol=0, atol=1e-9)
            _assert_close(_canvas(page), _expected(spec), name)
            if name == "2d":
                page.screenshot(path=str(_artifacts() / "export-webgl.png"))
                # drag by a quarter of the canvas to the right: the view moves left
                x0, y0, x1, y1 = spec.view.window
                drag(page, (96, 64))
                shift = 0.25 * (x1 - x0)
                moved = (x0 - shift, y0, x1 - shift, y1)
                np.testing.assert_allclose(page.evaluate("gnViewer.window()"), moved,
                                           rtol=0, atol=1e-6)
                _assert_close(_canvas(page), _expected(spec, moved), "2d dragged")
                # the wheel zooms about the cursor: the centre under it stays put
                page.mouse.move(64, 64)
                page.mouse.wheel(0, 200)
                page.wait_for_timeout(100)
                zoomed = page.evaluate("gnViewer.window()")
                assert zoomed[2] - zoomed[0] > 1.2 * (x1 - x0)  # zoomed out
                np.testing.assert_allclose(
                    [(zoomed[0] + zoomed[2]) / 2, (zoomed[1] + zoomed[3]) / 2],
                    [(moved[0] + moved[2]) / 2, (moved[1] + moved[3]) / 2], atol=1e-6)
                # double-click resets to the spec's window
                page.mouse.dblclick(64, 64)
                page.wait_for_timeout(100)
                np.testing.assert_allclose(page.evaluate("gnViewer.window()"),
                                           spec.view.window, rtol=0, atol=1e-9)
            if name == "periodic":
                # drag by a quarter canvas right and up: the view crosses the period's
                # edge in x and y, seamlessly (the periodic render of the moved window)
                x0, y0, x1, y1 = spec.view.window
                drag(page, (96, 32))
                shift = 0.25 * (x1 - x0)
                moved = (x0 - shift, y0 - shift, x1 - shift, y1 - shift)
                np.testing.assert_allclose(page.evaluate("gnViewer.window()"), moved,
                                           rtol=0, atol=1e-6)
                _assert_close(_canvas(page), _expected(spec, moved), "periodic dragged")
                # 1e5 periods out and across the edge: the same noise, as exact
                far = (x0 + 1e5 + 0.5, y0 - 1e5 + 0.5, x1 + 1e5 + 0.5, y1 - 1e5 + 0.5)
                page.evaluate(f"gnViewer.setWindow({list(far)})")
                _assert_close(_canvas(page), _expected(spec, far), "periodic far")
    assert requests == []
    assert errors == []


def test_webgl_page_says_when_webgl2_is_missing(tmp_path: Path) -> None:
    from playwright import sync_api

    executable = _chromium()
    assert executable is not None, "no Chromium (Debian package 'chromium'; .ci/system-deps.sh)"
    path = tmp_path / "page.html"
    write_shader(_spec("2d"), path)
    with sync_api.sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=executable, args=CHROMIUM_ARGS)
        try:
            page = browser.new_page()
            # a browser without WebGL2: getContext("webgl2") answers null
            page.add_init_script(
                "const original = HTMLCanvasElement.prototype.getContext;"
                "HTMLCanvasElement.prototype.getContext = function (kind, ...rest) {"
                "  return kind === 'webgl2' ? null : original.call(this, kind, ...rest); };"
            )
            page.goto(path.resolve().as_uri(), wait_until="load")
            message = page.inner_text("#gn-error")
            visible = page.is_visible("#gn-error")
            error = page.evaluate("gnViewer.error")
        finally:
            browser.close()
    assert visible
    assert "needs WebGL2" in message
    assert error is not None and "needs WebGL2" in error


def _varied_spec(folder: Path) -> NoiseSpec:
    """Spec version 4 fields: a repeating rotation image (float degrees), a clamped 8-bit mask
    on region 1 and a radial frequency scale (code), so the page's embedded atlas is read."""
    import json

    import OpenImageIO as oiio

    from designer.spec import load_spec

    rng = np.random.default_rng(12)
    maps = folder / "maps"
    maps.mkdir(parents=True, exist_ok=True)
    for name, pixels, kind in (
        ("rotation.exr", rng.uniform(-90, 90, (4, 6, 1)).astype(np.float32), oiio.FLOAT),
        ("mask.png", np.array([[0, 255, 90], [255, 30, 200]], np.uint8)[:, :, None], oiio.UINT8),
    ):
        out = oiio.ImageOutput.create(str(maps / name))
        assert out is not None
        height, width, _ = pixels.shape
        assert out.open(str(maps / name), oiio.ImageSpec(width, height, 1, kind))
        assert out.write_image(pixels)
        out.close()
    data: dict[str, Any] = {
        "format": "gabor-noise-spec", "version": 4, "name": "web-varied", "seed": 4,
        "kernel": {"bandwidth": 9, "truncation": 0.05, "impulses_per_kernel": 32},
        "regions": [{"frequency": [14, 14], "orientation": [0, 0]},
                    {"frequency": [6, 9], "orientation": [0, 360], "weight": 0.7,
                     "mask": {"image": "maps/mask.png", "window": [0.2, 0.1, 0.9, 0.8]}}],
        "colormap": {"name": "viridis"},
        "view": {"window": [0, 0, 1, 1]},
        "variation": {
            "rotation": {"image": "maps/rotation.exr", "window": [0.1, 0.2, 0.6, 0.7],
                         "wrap": "repeat"},
            "frequency_scale": {"radial": {"center": [0.5, 0.5], "radius": 0.7,
                                           "values": [0.8, 1.2]}},
        },
    }
    path = folder / "spec.json"
    path.write_text(json.dumps(data))
    return load_spec(path)


def test_webgl_page_of_a_varied_design_embeds_its_maps_and_pans(tmp_path: Path) -> None:
    """The page of a design with image and procedural fields: standalone (the atlas embedded,
    no map file read), the canvas within a few levels of the CPU render, before and after a
    drag and a zoom (the fields move and scale with the noise)."""
    spec = _varied_spec(tmp_path / "design")
    page_path = tmp_path / "page" / "varied.html"
    page_path.parent.mkdir()
    write_shader(spec, page_path)
    assert sorted(p.name for p in page_path.parent.iterdir()) == ["varied.html"]
    with offline_page() as (page, requests, errors):
        open_viewer(page, page_path)
        _assert_close(_canvas(page), _expected(spec), "varied")
        page.screenshot(path=str(_artifacts() / "export-webgl-varied.png"))
        x0, y0, x1, y1 = spec.view.window
        drag(page, (96, 32))
        shift = 0.25 * (x1 - x0)
        moved = (x0 - shift, y0 - shift, x1 - shift, y1 - shift)
        np.testing.assert_allclose(page.evaluate("gnViewer.window()"), moved,
                                   rtol=0, atol=1e-6)
        _assert_close(_canvas(page), _expected(spec, moved), "varied dragged")
        page.mouse.wheel(0, 150)  # zoom out about the cursor: more of the maps in view
        page.wait_for_timeout(100)
        zoomed = page.evaluate("gnViewer.window()")
        assert zoomed[2] - zoomed[0] > 1.2 * (x1 - x0)
        _assert_close(_canvas(page), _expected(spec, zoomed), "varied zoomed")
    assert requests == []
    assert errors == []
