"""Gallery outputs of periodic presets: a 2 x 2 tiled thumbnail and the baked texture set."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np

from designer.gallery import INDEX_HTML, build_gallery
from designer.imageio import read_image
from designer.spec import CURRENT_VERSION, load_spec

PRESET_DIR = Path(__file__).resolve().parent.parent / "presets"
PERIODIC = (
    "tileable-fabric",
    "tileable-wood-planks",
    "tileable-stone-floor",
    "tileable-brushed-metal",
)


def test_periodic_presets_exist() -> None:
    for name in PERIODIC:
        spec = load_spec(PRESET_DIR / f"{name}.json")
        assert spec.view.periodic and spec.version == CURRENT_VERSION, name


def test_gallery_shows_tiled_thumbnail_and_bake(tmp_path: Path) -> None:
    presets = tmp_path / "presets"
    presets.mkdir()
    shutil.copyfile(PRESET_DIR / "tileable-stone-floor.json", presets / "stone.json")
    out = tmp_path / "out"
    result = build_gallery([presets], out, size=48, backend="cpu", progress=False)
    assert [preset.status for preset in result.presets] == ["rendered"]
    name = result.presets[0].name
    folder = out / name
    single, _ = read_image(folder / f"{name}.png")
    tiled, _ = read_image(folder / f"{name}-tiled.png")
    assert tiled.shape == (96, 96, 3)
    np.testing.assert_array_equal(tiled, np.tile(single, (2, 2, 1)))
    stem = load_spec(folder / f"{name}.json").name
    bake = folder / "bake"
    for suffix in (".gltf", "_height.exr", "_albedo.png", "_normal.png", "_orm.png"):
        assert (bake / f"{stem}{suffix}").is_file(), suffix
    page = (out / INDEX_HTML).read_text(encoding="utf-8")
    assert f'src="{name}/{name}-tiled.png"' in page
    assert f'href="{name}/bake/{stem}.gltf"' in page
    assert "tileable (period 2 × 2; shown 2 × 2)" in page
    again = build_gallery([presets], out, size=48, backend="cpu", progress=False)
    assert [preset.status for preset in again.presets] == ["cached"]
