"""Variation across the plane on the GPU (contract, "Variation across the plane").

Constant fields render as their frozen design (identity constants exactly as version 3);
varying fields are read where impulses are generated (``shaders/lib/fields.glsl``), by the
direct and the binned paths, within 1e-3 of the CPU reference.
"""

from __future__ import annotations

import copy
import json
import sys
from pathlib import Path
from typing import Any

import numpy as np
import OpenImageIO as oiio
import pytest

import designer
from designer.fields import local_design
from designer.gpu import GpuRenderer
from designer.spec import NoiseSpec, load_spec, parse_spec

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from test_variation import (
    make,
    orientation_error_degrees,
    vortex_spec,
    write_map,
)

BASE: dict[str, Any] = {
    "format": "gabor-noise-spec",
    "version": 4,
    "name": "variation-gpu",
    "seed": 9,
    "kernel": {"bandwidth": 8.0, "impulses_per_kernel": 32},
    "regions": [
        {"frequency": [12, 12], "orientation": [0, 0]},
        {"frequency": [5, 8], "orientation": [0, 360], "weight": 0.5},
    ],
    "view": {"window": [0, 0, 3, 2]},
}


def with_fields(rotation: float, scale: float, mask: float) -> dict[str, Any]:
    data = copy.deepcopy(BASE)
    data["variation"] = {"rotation": {"constant": rotation}, "frequency_scale": {"constant": scale}}
    for region in data["regions"]:
        region["mask"] = {"constant": mask}
    return data


@pytest.mark.parametrize("method", ["direct", "binned"])
def test_identity_constant_fields_render_as_version_3_bit_for_bit(
    renderer: GpuRenderer, method: str
) -> None:
    plain, varied = parse_spec(BASE), parse_spec(with_fields(0.0, 1.0, 1.0))
    renderer.method = method
    try:
        for antialias in (False, True):
            a = renderer.render(plain, 96, 64, antialias=antialias)
            b = renderer.render(varied, 96, 64, antialias=antialias)
            assert np.array_equal(a, b)
    finally:
        renderer.method = "auto"


def test_constant_fields_render_their_frozen_design(renderer: GpuRenderer) -> None:
    spec = parse_spec(with_fields(25.0, 1.25, 0.5))
    frozen = local_design(spec, (0.0, 0.0))
    assert frozen is not None
    assert np.array_equal(renderer.render(spec, 80, 60), renderer.render(frozen, 80, 60))
    cpu = designer.render(spec, 80, 60, backend="cpu")
    np.testing.assert_allclose(renderer.render(spec, 80, 60), cpu, atol=1e-3)


def varying_specs(folder: Path) -> dict[str, NoiseSpec]:
    """Every kind of field, masks, image maps (8/16-bit, float; clamp and repeat), periodic."""
    rng = np.random.default_rng(0)
    write_map(
        folder / "maps" / "rot.png", rng.uniform(0, 255, (9, 13)).astype(np.uint8), oiio.UINT8
    )
    write_map(
        folder / "maps" / "mask.exr", rng.uniform(0, 1, (7, 5)).astype(np.float32), oiio.FLOAT
    )
    write_map(
        folder / "maps" / "scale.tif", rng.uniform(0, 65535, (6, 6)).astype(np.uint16), oiio.UINT16
    )
    ramps = make(
        variation={
            "rotation": {"linear": {"from": [0, 0], "to": [3, 0], "values": [0, 80]}},
            "frequency_scale": {"radial": {"center": [1.5, 1], "radius": 1.5, "values": [1, 2]}},
        }
    )
    ramps["regions"][0]["mask"] = {"linear": {"from": [0, 0], "to": [0, 2], "values": [1, 0]}}
    vortex = make(variation={"rotation": {"vortex": {"center": [1.5, 1.0]}}})
    images = make(
        view={"window": [0, 0, 2, 2], "periodic": True},
        variation={
            "rotation": {"image": "maps/rot.png", "range": [0, 180], "wrap": "repeat"},
            "frequency_scale": {"image": "maps/scale.tif", "range": [0.7, 1.6], "wrap": "repeat"},
        },
    )
    images["regions"][1]["mask"] = {"image": "maps/mask.exr", "wrap": "repeat"}
    clamped = copy.deepcopy(images)
    clamped["view"]["periodic"] = False
    clamped["variation"]["rotation"]["wrap"] = "clamp"
    specs = {}
    for name, data in (
        ("ramps", ramps),
        ("vortex", vortex),
        ("images", images),
        ("clamped", clamped),
    ):
        path = folder / f"{name}.json"
        path.write_text(json.dumps(data))
        specs[name] = load_spec(path)
    return specs


@pytest.mark.parametrize("name", ["ramps", "vortex", "images", "clamped"])
@pytest.mark.parametrize("method", ["direct", "binned"])
def test_varying_fields_match_the_cpu_reference(
    renderer: GpuRenderer, tmp_path: Path, name: str, method: str
) -> None:
    spec = varying_specs(tmp_path)[name]
    window = (-0.5, -0.5, 3.5, 2.5)  # beyond the maps' edges too
    cpu = designer.render(spec, 96, 72, window=window, backend="cpu")
    renderer.method = method
    try:
        gpu = renderer.render(spec, 96, 72, window)
        assert renderer.last_method == method
    finally:
        renderer.method = "auto"
    np.testing.assert_allclose(gpu, cpu, atol=1e-3)
    assert float(np.std(cpu)) > 0.5


@pytest.mark.parametrize("method", ["direct", "binned"])
def test_repeating_image_fields_are_exact_far_from_the_origin(
    renderer: GpuRenderer, tmp_path: Path, method: str
) -> None:
    """A non-periodic spec with repeating image fields (rotation, scale, mask) 1e5 units out:
    the images are read at exact pixel coordinates (``_gn_field_cell_pixel``). The float32
    impulse position (cell + p) side was off by 0.98 there (1.1e-2 at x = 140); measured
    3e-5 (the CPU reference computes the position in float64)."""
    varying_specs(tmp_path)
    data = json.loads((tmp_path / "images.json").read_text())
    data["view"]["periodic"] = False
    path = tmp_path / "far.json"
    path.write_text(json.dumps(data))
    spec = load_spec(path)
    window = (1.0e5 + 0.123, -3.0e4 + 0.456, 1.0e5 + 3.123, -3.0e4 + 2.456)
    cpu = designer.render(spec, 64, 48, window=window, backend="cpu")
    renderer.method = method
    try:
        gpu = renderer.render(spec, 64, 48, window)
        assert renderer.last_method == method
    finally:
        renderer.method = "auto"
    np.testing.assert_allclose(gpu, cpu, atol=1e-3)
    assert float(np.std(cpu)) > 0.5


@pytest.mark.parametrize("name", ["ramps", "images"])
def test_varying_fields_antialiased_and_phasor_match_the_cpu(
    renderer: GpuRenderer, tmp_path: Path, name: str
) -> None:
    spec = varying_specs(tmp_path)[name]
    cpu = designer.render(spec, 64, 48, backend="cpu", antialias=True)
    np.testing.assert_allclose(renderer.render(spec, 64, 48, antialias=True), cpu, atol=1e-3)
    phasor = spec.with_changes(output={"mode": "phasor", "profile": "sine"})
    channels = ("value", "phase", "intensity")
    cpu = designer.render(phasor, 64, 48, backend="cpu", channels=channels)
    gpu = renderer.render(phasor, 64, 48, channels=channels)
    np.testing.assert_allclose(gpu[:, :, 2], cpu[:, :, 2], atol=1e-3)
    np.testing.assert_allclose(gpu[:, :, 0], cpu[:, :, 0], atol=2e-3)


def test_vortex_orientation_follows_the_field_on_the_gpu(renderer: GpuRenderer) -> None:
    spec = vortex_spec()
    window = (-2.0, -2.0, 2.0, 2.0)
    image = renderer.render(spec, 256, 256, window)
    error, radius = orientation_error_degrees(image, window, (0.0, 0.0))
    outside = (radius > 0.5) & (radius < 1.9)
    assert float(np.median(error[outside])) <= 5.0


def test_fields_block_and_atlas_pack_every_field(tmp_path: Path) -> None:
    """GnFields describes field 0 (rotation), 1 (scale), 2 + j (masks); images in the atlas."""
    from designer.gpu.blocks import FIELD_ATLAS_WIDTH, FIELDS_BLOCK, field_atlas, fields_block
    from designer.params import noise_params

    params = noise_params(varying_specs(tmp_path)["images"])
    values = FIELDS_BLOCK.unpack(fields_block(params))
    info = values["_gn_field_info"]
    assert info[0].tolist() == [5, 1, 0, 13]  # image, repeat, offset 0, 13 columns
    assert info[1].tolist() == [5, 1, 9 * 13, 6]  # after the rotation map's 9 x 13 texels
    assert info[2, 0] == 0 and info[3].tolist() == [5, 1, 9 * 13 + 36, 5]  # mask of region 1
    assert values["_gn_field_extent"][:4, 0].tolist() == [9, 6, 0, 7]
    atlas = field_atlas(params)
    assert atlas.shape == (1, FIELD_ATLAS_WIDTH, 2)
    rotation = params.variation.rotation  # type: ignore[union-attr]
    assert rotation is not None and rotation.pixels is not None
    np.testing.assert_array_equal(atlas[0, : 9 * 13], rotation.pixels.reshape(-1, 2))
    doubled = atlas[0, : 9 * 13]
    np.testing.assert_allclose(np.hypot(doubled[:, 0], doubled[:, 1]), 1.0, rtol=1e-6)
