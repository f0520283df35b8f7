"""Batch galleries: outputs, the page, the contact sheet, incremental builds, failures."""

from __future__ import annotations

import html
import json
import os
import shutil
import warnings
from collections.abc import Iterator
from html.parser import HTMLParser
from pathlib import Path

import markupsafe
import numpy as np
import pytest

import designer
from designer import gallery
from designer.gallery import (
    CONTACT_SHEET,
    EXIT_BAD_INPUT,
    EXIT_OK,
    EXIT_RENDER_FAILED,
    INDEX_HTML,
    KEY_FILE,
    GalleryResult,
    PresetResult,
    build_gallery,
    cache_key,
    contact_sheet_layout,
    gallery_command,
    image_size,
    preset_files,
    render_index,
)
from designer.gallery import plan as _plan
from designer.gallery import tasks as _tasks
from designer.imageio import read_image, read_spec_from_image
from designer.spec import dumps_spec, replace
from designer.spectrum import FIDELITY_THRESHOLD

PRESET_DIR = Path(__file__).resolve().parent.parent / "presets"
SMALL = ("lagae-demo", "stripes", "cross-hatch")  # quick to render
SIZE = 64


class _Links(HTMLParser):
    """Collects ``<img src>``, ``<a href>`` and anything that would load from elsewhere."""

    def __init__(self) -> None:
        super().__init__()
        self.images: list[str] = []
        self.links: list[str] = []
        self.external: list[str] = []

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        values = dict(attrs)
        if tag == "img" and values.get("src"):
            self.images.append(str(values["src"]))
        if tag == "a" and values.get("href"):
            self.links.append(str(values["href"]))
        if tag in ("script", "link", "iframe") or (
            tag == "img" and "://" in str(values.get("src", ""))
        ):
            self.external.append(f"<{tag} {values}>")


def _links(page: Path) -> _Links:
    parser = _Links()
    parser.feed(page.read_text(encoding="utf-8"))
    return parser


def _copy_presets(directory: Path, names: tuple[str, ...] = SMALL) -> list[Path]:
    directory.mkdir(parents=True, exist_ok=True)
    copies = []
    for name in names:
        target = directory / f"{name}.json"
        shutil.copyfile(PRESET_DIR / f"{name}.json", target)
        copies.append(target)
    return copies


def _build(inputs: list[Path], out: Path, **options: object) -> GalleryResult:
    settings: dict[str, object] = {"size": SIZE, "backend": "cpu", "progress": False}
    settings.update(options)
    return build_gallery(inputs, out, **settings)  # type: ignore[arg-type]


def _mtimes(out: Path) -> dict[str, int]:
    return {
        str(path.relative_to(out)): path.stat().st_mtime_ns
        for path in out.rglob("*")
        if path.is_file()
    }


def _temp_files(out: Path) -> list[Path]:
    return [path for path in out.rglob("*") if ".tmp" in path.name]


def _age(out: Path) -> None:
    """Set every file's mtime into the past so that any rewrite shows."""
    for path in out.rglob("*"):
        if path.is_file():
            os.utime(path, ns=(1_000_000_000, 1_000_000_000))


@pytest.fixture(scope="module")
def built(tmp_path_factory: pytest.TempPathFactory) -> Iterator[tuple[Path, GalleryResult]]:
    root = tmp_path_factory.mktemp("gallery")
    _copy_presets(root / "presets")
    result = _build([root / "presets"], root / "out")
    yield root, result


# -- outputs ------------------------------------------------------------------------------------


def test_all_rendered(built: tuple[Path, GalleryResult]) -> None:
    _, result = built
    assert [preset.name for preset in result.presets] == sorted(SMALL)
    assert [preset.status for preset in result.presets] == ["rendered"] * 3
    assert not result.failed
    assert result.exit_status == EXIT_OK
    assert result.backend == "cpu"
    for preset in result.presets:
        assert preset.fidelity is not None and 0.0 <= preset.fidelity <= 1.0
        assert (preset.width, preset.height) == (SIZE, SIZE)


def test_preset_files_exist_and_read(built: tuple[Path, GalleryResult]) -> None:
    root, result = built
    out = root / "out"
    for preset in result.presets:
        files = preset.files(out)
        assert all(path.is_file() for path in files.values()), files
        spec = designer.load_spec(root / "presets" / f"{preset.name}.json")
        # EXR: the float noise itself, as designer.render gives it
        pixels, meta = read_image(files["exr"])
        assert pixels.shape == (SIZE, SIZE, 1)
        expected = designer.render(spec, SIZE, SIZE, backend="cpu")
        np.testing.assert_array_equal(pixels[:, :, 0], expected)
        assert read_spec_from_image(files["exr"]) == spec
        # PNG: colormapped 8-bit RGB
        rgb, meta = read_image(files["png"])
        assert rgb.shape == (SIZE, SIZE, 3)
        assert meta["format"] == "uint8"
        assert float(rgb.std()) > 0.01
        # spectrum plot: a real image
        plot, _ = read_image(files["spectrum"])
        assert plot.shape[0] > 100 and plot.shape[1] > 200
        assert float(plot.std()) > 0.01
        # JSON: the spec as dumps_spec writes it
        assert files["json"].read_text(encoding="utf-8") == dumps_spec(spec)
        record = json.loads(files["key"].read_text(encoding="utf-8"))
        assert record["key"] == cache_key(spec, SIZE)
        assert record["fidelity"] == pytest.approx(preset.fidelity)


def test_index_references_every_file(built: tuple[Path, GalleryResult]) -> None:
    root, result = built
    out = root / "out"
    page = out / INDEX_HTML
    links = _links(page)
    assert links.external == []
    referenced = set(links.images) | set(links.links)
    for target in referenced:
        assert "://" not in target and not target.startswith("/")
        assert (out / target).is_file(), target
    assert CONTACT_SHEET in links.images
    text = page.read_text(encoding="utf-8")
    assert "<style>" in text
    for preset in result.presets:
        name = preset.name
        assert f"{name}/{name}.png" in links.images
        assert f"{name}/{name}-spectrum.png" in links.images
        assert f"{name}/{name}.json" in links.links
        spec = preset.spec
        assert spec is not None
        assert str(markupsafe.escape(spec.description)) in text  # the page's HTML escaping
        assert f"{preset.fidelity:.3f}" in text
        assert f"a = {spec.kernel.bandwidth:g} per unit" in text
    # one verdict badge per card, the right one (at 64 px most or all presets score above
    # the threshold, so the two counts are checked, not just one)
    matching = sum(preset.matches for preset in result.presets)
    assert text.count('<span class="badge ok">matches theory</span>') == matching
    assert text.count('<span class="badge bad">differs from theory') == len(SMALL) - matching
    assert f"{matching} of {len(SMALL)} match theory" in text


def test_index_verdict_follows_the_threshold() -> None:
    """Each card's badge says "matches theory" exactly when fidelity < FIDELITY_THRESHOLD."""
    spec = designer.load_spec(PRESET_DIR / "stripes.json")
    scores = {
        "well-below": 0.5 * FIDELITY_THRESHOLD,
        "just-below": np.nextafter(FIDELITY_THRESHOLD, 0.0),
        "at": FIDELITY_THRESHOLD,
        "above": 1.5 * FIDELITY_THRESHOLD,
    }
    presets = [
        PresetResult(
            name,
            Path(f"{name}.json"),
            "rendered",
            fidelity=float(score),
            spec=replace(spec, name=name),
            width=256,
            height=256,
            backend="cpu",
        )
        for name, score in scores.items()
    ]
    page = render_index(presets, 256, has_sheet=False, backend="cpu")
    cards = {
        name: page.split(f'<article class="card" id="{name}">', 1)[1].split("</article>", 1)[0]
        for name in scores
    }
    for name in ("well-below", "just-below"):
        assert '<span class="badge ok">matches theory</span>' in cards[name], name
        assert "differs from theory" not in cards[name], name
    for name in ("at", "above"):
        assert '<span class="badge bad">differs from theory' in cards[name], name
        assert "matches theory" not in cards[name], name
    assert "2 of 4 match theory" in page
    assert "At 256 px the spectrum estimate is noisy" not in page  # reliable from 256 px


def test_contact_sheet_grid(built: tuple[Path, GalleryResult]) -> None:
    root, result = built
    layout = contact_sheet_layout(3, SIZE)
    assert (layout.columns, layout.rows) == (2, 2)
    assert result.contact_sheet == root / "out" / CONTACT_SHEET
    pixels, _ = read_image(root / "out" / CONTACT_SHEET)
    assert pixels.shape[:2] == (layout.height, layout.width)
    # three tiles hold noise (textured), the fourth cell is empty background
    for index in range(4):
        x, y = layout.tile_origin(index)
        tile = pixels[y : y + layout.tile, x : x + layout.tile, :3]
        spread = float(tile.std(axis=(0, 1)).max())
        if index < 3:
            assert spread > 0.05, index
        else:
            assert spread < 1e-3


def test_no_temp_files(built: tuple[Path, GalleryResult]) -> None:
    root, _ = built
    assert _temp_files(root / "out") == []


def test_layout_sizes() -> None:
    layout = contact_sheet_layout(18, 512)
    assert (layout.columns, layout.rows, layout.tile) == (5, 4, 192)
    assert layout.width == 5 * layout.cell_width and layout.height == 4 * layout.cell_height
    assert contact_sheet_layout(1, 16).tile == 96
    with pytest.raises(ValueError, match="count"):
        contact_sheet_layout(0, 64)


def test_image_size_keeps_aspect() -> None:
    spec = designer.load_spec(PRESET_DIR / "default.json")
    from designer.spec import View

    wide = replace(spec, view=View(window=(0.0, 0.0, 2.0, 1.0)))
    tall = replace(spec, view=View(window=(0.0, 0.0, 1.0, 4.0)))
    assert image_size(spec, 64) == (64, 64)
    assert image_size(wide, 64) == (64, 32)
    assert image_size(tall, 64) == (16, 64)


def test_preset_files_from_dirs_and_files(tmp_path: Path) -> None:
    copies = _copy_presets(tmp_path / "p")
    (tmp_path / "p" / "notes.txt").write_text("not a preset")
    listed = preset_files([tmp_path / "p", copies[0]])
    assert listed == sorted(copies)  # directory sorted, the duplicate file dropped


# -- incremental builds -------------------------------------------------------------------------


def test_incremental_then_force(tmp_path: Path) -> None:
    presets = _copy_presets(tmp_path / "presets", SMALL[:2])
    out = tmp_path / "out"
    first = _build(presets, out)
    assert [p.status for p in first.presets] == ["rendered", "rendered"]

    _age(out)
    before = _mtimes(out)
    second = _build(presets, out)
    assert [p.status for p in second.presets] == ["cached", "cached"]
    assert [p.fidelity for p in second.presets] == [p.fidelity for p in first.presets]
    after = _mtimes(out)
    for name, mtime in before.items():
        if name in (INDEX_HTML, CONTACT_SHEET):
            assert after[name] != mtime, f"{name} is rebuilt"
        else:
            assert after[name] == mtime, f"{name} was rewritten"

    _age(out)
    before = _mtimes(out)
    forced = _build(presets, out, force=True)
    assert [p.status for p in forced.presets] == ["rendered", "rendered"]
    after = _mtimes(out)
    assert all(after[name] != mtime for name, mtime in before.items())
    assert _temp_files(out) == []


def test_changed_spec_or_size_renders_again(tmp_path: Path) -> None:
    presets = _copy_presets(tmp_path / "presets", SMALL[:2])
    out = tmp_path / "out"
    _build(presets, out)
    spec = designer.load_spec(presets[0])
    presets[0].write_text(dumps_spec(replace(spec, seed=spec.seed + 1)), encoding="utf-8")
    result = _build(presets, out)
    assert [p.status for p in result.presets] == ["rendered", "cached"]
    # the same spec with different formatting is still cached
    presets[1].write_text(json.dumps(json.loads(presets[1].read_text()), indent=8))
    assert [p.status for p in _build(presets, out).presets] == ["cached", "cached"]
    # a missing output is rendered again
    (out / SMALL[1] / f"{SMALL[1]}.png").unlink()
    assert [p.status for p in _build(presets, out).presets] == ["cached", "rendered"]
    # another size is another key
    assert [p.status for p in _build(presets, out, size=48).presets] == ["rendered"] * 2


def test_cache_key_depends_on_spec_renderer_and_size(monkeypatch: pytest.MonkeyPatch) -> None:
    spec = designer.load_spec(PRESET_DIR / "default.json")
    key = cache_key(spec, 64)
    assert key == cache_key(designer.load_spec(PRESET_DIR / "default.json"), 64)
    assert key != cache_key(spec, 128)
    assert key != cache_key(replace(spec, seed=9), 64)
    monkeypatch.setattr(_plan, "RENDERER_ID", gallery.RENDERER_ID + "+next")
    assert key != cache_key(spec, 64)


# -- failures -----------------------------------------------------------------------------------


def _broken_presets(directory: Path) -> dict[str, Path]:
    directory.mkdir(parents=True, exist_ok=True)
    good = _copy_presets(directory, SMALL[:2])
    bad_json = directory / "bad-json.json"
    bad_json.write_text('{"format": "gabor-noise-spec", "version": 1,,}')
    invalid = directory / "bad-spec.json"
    raw = json.loads(good[0].read_text())
    raw["name"] = "bad-spec"
    raw["kernel"]["bandwidth"] = -1.0
    invalid.write_text(json.dumps(raw))
    # a valid spec that cannot render: its window lies beyond the int32 cell range, so the
    # renderer refuses it (designer.params.split_coordinates), a real render failure
    unrenderable = directory / "too-far.json"
    raw = json.loads(good[0].read_text())
    raw["name"] = "too-far"
    raw["view"]["window"] = [1e12, 1e12, 1e12 + 256, 1e12 + 256]
    unrenderable.write_text(json.dumps(raw))
    return {
        "good0": good[0],
        "good1": good[1],
        "json": bad_json,
        "spec": invalid,
        "unrenderable": unrenderable,
    }


def test_broken_presets_are_reported_and_skipped(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    _broken_presets(tmp_path / "presets")
    out = tmp_path / "out"
    status = gallery_command([tmp_path / "presets"], out, SIZE, 1, False, "cpu")
    assert status == EXIT_BAD_INPUT
    captured = capsys.readouterr()
    assert "bad-json.json" in captured.err and "invalid JSON" in captured.err
    assert "kernel.bandwidth" in captured.err
    assert "failed" in captured.out  # the summary table

    result = _build([tmp_path / "presets"], out)
    statuses = {preset.name: (preset.status, preset.failure) for preset in result.presets}
    assert statuses["bad-json"] == ("failed", "invalid")
    assert statuses["bad-spec"] == ("failed", "invalid")
    assert statuses["too-far"] == ("failed", "render")  # reported, but invalid input wins
    for name in SMALL[:2]:
        assert statuses[name] == ("cached", None)
        assert (out / name / f"{name}.png").is_file()
    assert result.failed and result.exit_status == EXIT_BAD_INPUT
    links = _links(out / INDEX_HTML)
    assert all((out / target).is_file() for target in links.images + links.links)
    page = (out / INDEX_HTML).read_text(encoding="utf-8")
    assert "bad-json" in page and "invalid input" in page
    assert _temp_files(out) == []


def test_render_failure_exit_status(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    files = _broken_presets(tmp_path / "presets")
    out = tmp_path / "out"
    inputs = [files["good0"], files["unrenderable"]]
    assert designer.load_spec(files["unrenderable"]).name == "too-far"  # valid input
    status = gallery_command(inputs, out, SIZE, 1, False, "cpu")
    assert status == EXIT_RENDER_FAILED == 1
    captured = capsys.readouterr()
    report = [line for line in captured.err.splitlines() if line.startswith("render failed")]
    assert len(report) == 1, captured.err
    assert "too-far" in report[0] and "coordinates" in report[0], report
    assert "failed" in captured.out and "1 rendered, 0 cached, 1 failed" in captured.out

    result = _build(inputs, out)
    good, bad = result.presets
    assert (good.status, good.failure) == ("cached", None)
    assert (bad.status, bad.failure) == ("failed", "render")
    assert bad.error is not None and "coordinates" in bad.error
    assert result.exit_status == EXIT_RENDER_FAILED
    page = (out / INDEX_HTML).read_text(encoding="utf-8")
    assert "too-far" in page and "render failed" in page and "invalid input" not in page
    assert not (out / "too-far" / KEY_FILE).exists()
    assert _temp_files(out) == []


def test_failure_mid_write_leaves_nothing_half_written(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    presets = _copy_presets(tmp_path / "presets", SMALL[:2])
    out = tmp_path / "out"

    def explode(spec: object, report: object) -> object:
        raise RuntimeError("plotting exploded")

    monkeypatch.setattr(_tasks, "spectrum_thumbnail", explode)
    result = _build(presets, out)
    assert [p.status for p in result.presets] == ["failed", "failed"]
    assert {p.failure for p in result.presets} == {"render"}
    assert "plotting exploded" in (result.presets[0].error or "")
    assert result.exit_status == EXIT_RENDER_FAILED
    assert _temp_files(out) == []
    assert not any(path.name == KEY_FILE for path in out.rglob("*"))
    assert result.contact_sheet is None and not (out / CONTACT_SHEET).exists()
    monkeypatch.undo()
    again = _build(presets, out)  # no key: everything is rendered now
    assert [p.status for p in again.presets] == ["rendered", "rendered"]


def test_bad_arguments(tmp_path: Path) -> None:
    presets = _copy_presets(tmp_path / "presets", SMALL[:1])
    with pytest.raises(ValueError, match="size"):
        _build(presets, tmp_path / "out", size=4)
    with pytest.raises(ValueError, match="backend"):
        _build(presets, tmp_path / "out", backend="vulkan")
    with pytest.raises(ValueError, match="jobs"):
        _build(presets, tmp_path / "out", jobs=-1)
    empty = tmp_path / "empty"
    empty.mkdir()
    with pytest.raises(ValueError, match="no presets"):
        _build([empty], tmp_path / "out")
    assert gallery_command([empty], tmp_path / "out", SIZE, 1, False, "cpu") == EXIT_BAD_INPUT


def test_duplicate_names_get_distinct_directories(tmp_path: Path) -> None:
    first = _copy_presets(tmp_path / "a", SMALL[:1])[0]
    second = _copy_presets(tmp_path / "b", SMALL[:1])[0]
    result = _build([first, second], tmp_path / "out")
    names = [preset.name for preset in result.presets]
    assert names == [SMALL[0], f"{SMALL[0]}-2"]
    assert all(preset.status == "rendered" for preset in result.presets)


# -- parallel and backends ----------------------------------------------------------------------


def test_parallel_jobs_match_serial(tmp_path: Path) -> None:
    presets = _copy_presets(tmp_path / "presets", SMALL[:2])
    serial = _build(presets, tmp_path / "serial", size=32)
    parallel = _build(presets, tmp_path / "parallel", size=32, jobs=2)
    assert parallel.jobs == 2
    assert [p.status for p in parallel.presets] == ["rendered", "rendered"]
    for a, b in zip(serial.presets, parallel.presets, strict=True):
        left, _ = read_image(a.files(tmp_path / "serial")["exr"])
        right, _ = read_image(b.files(tmp_path / "parallel")["exr"])
        np.testing.assert_array_equal(left, right)
        assert a.fidelity == pytest.approx(b.fidelity)


def test_auto_backend_warns_only_on_fallback(tmp_path: Path) -> None:
    presets = _copy_presets(tmp_path / "presets", SMALL[:1])
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = _build(presets, tmp_path / "out", backend="auto", size=32)
    fallbacks = [w for w in caught if issubclass(w.category, RuntimeWarning)]
    assert result.presets[0].status == "rendered"
    if result.backend == "cpu":
        assert len(fallbacks) == 1 and "CPU" in str(fallbacks[0].message)
        assert result.notes
    else:
        assert result.backend == "gpu" and fallbacks == []


@pytest.mark.gl
def test_gpu_gallery_matches_cpu(tmp_path: Path) -> None:
    presets = _copy_presets(tmp_path / "presets", SMALL[:1])
    try:
        gpu = _build(presets, tmp_path / "gpu", backend="gpu", size=32)
    except designer.BackendUnavailable as error:
        pytest.skip(f"no GPU backend: {error}")
    cpu = _build(presets, tmp_path / "cpu", backend="cpu", size=32)
    assert gpu.backend == "gpu" and gpu.presets[0].status == "rendered"
    left, _ = read_image(gpu.presets[0].files(tmp_path / "gpu")["exr"])
    right, _ = read_image(cpu.presets[0].files(tmp_path / "cpu")["exr"])
    np.testing.assert_allclose(left, right, atol=1e-4)


def test_damaged_cached_image_is_a_render_failure(tmp_path: Path) -> None:
    presets = _copy_presets(tmp_path / "presets", SMALL[:2])
    out = tmp_path / "out"
    _build(presets, out)
    (out / SMALL[0] / f"{SMALL[0]}.png").write_bytes(b"not a png")
    result = _build(presets, out)
    first, second = result.presets
    assert (first.status, first.failure) == ("failed", "render")
    assert second.status == "cached"
    assert result.exit_status == EXIT_RENDER_FAILED
    assert contact_sheet_layout(1, SIZE).width == read_image(out / CONTACT_SHEET)[0].shape[1]
    assert not (out / SMALL[0] / KEY_FILE).exists()
    repaired = _build(presets, out)
    assert [p.status for p in repaired.presets] == ["rendered", "cached"]
    assert repaired.exit_status == EXIT_OK


def test_summary_table_lists_every_preset(built: tuple[Path, GalleryResult]) -> None:
    from rich.console import Console

    _, result = built
    console = Console(width=160, record=True)
    console.print(result.summary_table())
    text = console.export_text()
    for preset in result.presets:
        assert preset.name in text
    assert "rendered" in text and "fidelity" in text


def test_odd_names_are_safe_on_disk_and_escaped_on_the_page(tmp_path: Path) -> None:
    raw = json.loads((PRESET_DIR / f"{SMALL[0]}.json").read_text())
    raw["name"] = "Wood <b>grain</b> / v2 é"
    raw["description"] = 'Quotes " and <script>alert(1)</script>'
    source = tmp_path / "odd.json"
    source.write_text(json.dumps(raw), encoding="utf-8")
    result = _build([source], tmp_path / "out")
    (preset,) = result.presets
    assert preset.status == "rendered"
    assert preset.name == "Wood-b-grain-b-v2"
    assert (tmp_path / "out" / preset.name / f"{preset.name}.png").is_file()
    page = (tmp_path / "out" / INDEX_HTML).read_text(encoding="utf-8")
    assert "<script>" not in page and "<b>" not in page
    assert html.escape(raw["name"]) in page
    links = _links(tmp_path / "out" / INDEX_HTML)
    assert all((tmp_path / "out" / target).is_file() for target in links.images + links.links)


@pytest.mark.gl
def test_three_d_presets_get_a_material_preview(tmp_path: Path) -> None:
    """Solid and surface presets: uv | surface | solid on a sphere, shown on the page."""
    presets = [PRESET_DIR / "solid-marble.json", PRESET_DIR / "stripes.json"]
    out = tmp_path / "gallery"
    result = build_gallery(presets, out, size=64, backend="cpu", progress=False)
    assert not result.failed
    solid, flat = result.presets
    assert "material" in solid.files(out) and "material" not in flat.files(out)
    pixels, _ = read_image(solid.files(out)["material"])
    panel = 64 // 2  # half the render size (at most gallery.MATERIAL_PANEL)
    assert pixels.shape[:2] == (panel, 3 * panel)
    thirds = [pixels[:, i * panel : (i + 1) * panel] for i in range(3)]
    assert all(float(third.std()) > 0.02 for third in thirds)  # an object, not a blank panel
    assert float(np.abs(thirds[0] - thirds[2]).mean()) > 0.01  # uv and solid mappings differ
    page = (out / "index.html").read_text(encoding="utf-8")
    assert f"{solid.name}/{solid.name}-material.png" in page
    assert f"{flat.name}-material.png" not in page
    again = build_gallery(presets, out, size=64, backend="cpu", progress=False)
    assert [preset.status for preset in again.presets] == ["cached", "cached"]
