"""Gallery and bake outputs of phasor presets: the value's images, the fidelity of Re Z."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np

import designer
from designer.baking import bake_maps
from designer.colormap import quantize
from designer.gallery import INDEX_HTML, KEY_FILE, build_gallery
from designer.imageio import read_channels, read_image
from designer.phasor import real_part
from designer.spec import load_spec, replace
from designer.spectrum import spectrum_report

PRESET_DIR = Path(__file__).resolve().parent.parent / "presets"
SIZE = 64


def test_gallery_renders_the_phasor_value(tmp_path: Path) -> None:
    presets = tmp_path / "presets"
    presets.mkdir()
    shutil.copyfile(PRESET_DIR / "phasor-square-stripes.json", presets / "square.json")
    out = tmp_path / "out"
    result = build_gallery([presets], out, size=SIZE, backend="cpu", progress=False)
    (preset,) = result.presets
    assert preset.status == "rendered"
    folder = out / preset.name
    spec = load_spec(presets / "square.json")
    # the EXR holds the value: the square wave, +-1
    exr = read_channels(folder / f"{preset.name}.exr")["Y"]
    np.testing.assert_array_equal(exr, designer.render(spec, SIZE, SIZE, backend="cpu"))
    assert set(np.unique(exr).tolist()) == {-1.0, 1.0}
    # the PNG maps 0.5 + 0.5 * value: exactly the colormap's two end colours
    png, _ = read_image(folder / f"{preset.name}.png")
    stops = spec.colormap.resolved_stops()
    ends = {tuple(c) for c in quantize(np.array([stops[0][1], stops[-1][1]]), 8).tolist()}
    assert {tuple(c) for c in np.rint(png * 255).astype(int).reshape(-1, 3).tolist()} == ends
    # the fidelity is that of Re Z against the Gabor theory
    channels = designer.render(spec, SIZE, SIZE, backend="cpu", channels=("phase", "intensity"))
    gabor = replace(spec, output={"mode": "gabor"})
    expected = spectrum_report(
        gabor, real_part(channels[..., 0], channels[..., 1]), (1 / SIZE, 1 / SIZE)
    )
    assert preset.fidelity is not None
    assert abs(preset.fidelity - expected.fidelity) < 1e-6
    assert json.loads((folder / KEY_FILE).read_text())["fidelity"] == preset.fidelity
    page = (out / INDEX_HTML).read_text(encoding="utf-8")
    assert "<th>fidelity of Re Z</th>" in page
    assert "phasor, square profile of arg Z" in page


def test_bake_of_a_phasor_spec_maps_the_value(tmp_path: Path) -> None:
    spec = replace(
        load_spec(PRESET_DIR / "phasor-square-stripes.json"),
        material={"roughness": [0.2, 0.8], "metalness": [0.0, 1.0]},
    )
    maps = bake_maps(spec, 48, tile=False, backend="cpu")
    assert set(np.unique(maps.height).tolist()) == {-1.0, 1.0}
    # t = 0.5 + 0.5 * value is 0 or 1: the material's two ends, nothing between
    assert np.allclose(np.unique(maps.roughness), [0.2, 0.8])
    assert set(np.unique(maps.metalness).tolist()) == {0.0, 1.0}
