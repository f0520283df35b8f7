"""The gallery page in a real browser: headless Chromium loads every image.

Chromium is Debian's ``chromium`` package (``.ci/system-deps.sh``), driven by Playwright (the
``dev`` extra); no browser is downloaded. Set ``GABOR_DESIGNER_CHROMIUM`` to use another
executable. A full-page screenshot is written to ``out/test-artifacts/gallery-browser.png``
(or ``$GABOR_DESIGNER_ARTIFACTS/gallery-browser.png``) for people to look at.
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

from designer.gallery import CONTACT_SHEET, build_gallery
from designer.imageio import read_image

ROOT = Path(__file__).resolve().parent.parent
PRESETS = [ROOT / "presets" / f"{name}.json" for name in ("lagae-demo", "stripes", "wood-grain")]
CHROMIUM_ARGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
]


def _chromium() -> str | None:
    configured = os.environ.get("GABOR_DESIGNER_CHROMIUM")
    if configured:
        return configured
    for candidate in ("/usr/bin/chromium", shutil.which("chromium")):
        if candidate and os.access(candidate, os.X_OK):
            return candidate
    return None


def _artifacts() -> Path:
    directory = Path(os.environ.get("GABOR_DESIGNER_ARTIFACTS", ROOT / "out" / "test-artifacts"))
    directory.mkdir(parents=True, exist_ok=True)
    return directory


def test_gallery_page_loads_every_image(tmp_path: Path) -> None:
    # `make test` installs both (dev extra, .ci/system-deps.sh): a missing one is a failure,
    # not a skip, so CI cannot pass without running the browser.
    from playwright import sync_api

    executable = _chromium()
    assert executable is not None, "no Chromium (Debian package 'chromium'; .ci/system-deps.sh)"

    out = tmp_path / "gallery"
    result = build_gallery(PRESETS, out, size=256, backend="cpu", progress=False)
    assert not result.failed
    screenshot = _artifacts() / "gallery-browser.png"

    with sync_api.sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=executable, args=CHROMIUM_ARGS)
        try:
            page = browser.new_page(viewport={"width": 1280, "height": 900})
            failed_requests: list[str] = []
            page.on("requestfailed", lambda request: failed_requests.append(request.url))
            page.goto(result.index_html.resolve().as_uri(), wait_until="load")
            page.wait_for_function(
                "Array.from(document.images).every(image => image.complete)", timeout=30_000
            )
            images = page.evaluate(
                """Array.from(document.images).map(image => ({
                    src: image.getAttribute('src'),
                    width: image.naturalWidth,
                    height: image.naturalHeight,
                }))"""
            )
            title = page.title()
            headings = page.eval_on_selector_all(
                "article h2", "nodes => nodes.map(n => n.innerText)"
            )
            page.screenshot(path=str(screenshot), full_page=True)
        finally:
            browser.close()

    assert failed_requests == []
    assert title == "Gabor noise gallery"
    assert headings == [preset.spec.name for preset in result.presets if preset.spec]
    sources = [image["src"] for image in images]
    assert CONTACT_SHEET in sources
    assert len(images) == 1 + 2 * len(PRESETS)
    for image in images:
        assert image["width"] > 0 and image["height"] > 0, image
    for preset in result.presets:
        assert f"{preset.name}/{preset.name}.png" in sources
        assert f"{preset.name}/{preset.name}-spectrum.png" in sources
    shot, _ = read_image(screenshot)
    assert shot.shape[1] == 1280 and shot.shape[0] >= 900
    assert float(shot.std()) > 0.05  # not a blank page
