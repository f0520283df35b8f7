"""The field atlas an export writes beside it (designer.export.maps): same texels, same offsets
as the renderer's atlas, written losslessly, and refused where a target cannot carry it."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import OpenImageIO as oiio
import pytest
from test_variation import make, write_map

import designer
from designer.export import TARGETS, export_shader, field_texture_file
from designer.export.maps import (
    field_texture,
    field_texture_name,
    field_texture_width,
    image_field_paths,
    write_field_texture,
)
from designer.gpu.blocks import fields_members
from designer.imageio import read_channels
from designer.params import noise_params


def image_spec(tmp_path: Path) -> designer.NoiseSpec:
    rng = np.random.default_rng(7)
    write_map(tmp_path / "maps" / "rot.exr", rng.uniform(0, 90, (3, 5)).astype(np.float32),
              oiio.FLOAT)
    write_map(tmp_path / "maps" / "mask.png", np.array([[0, 255], [128, 64]], np.uint8),
              oiio.UINT8)
    data: dict[str, Any] = make(
        name="maps test",
        variation={"rotation": {"image": "maps/rot.exr"},
                   "frequency_scale": {"linear": {"from": [0, 0], "to": [3, 0],
                                                  "values": [0.8, 1.2]}}},
    )
    data["regions"][1]["mask"] = {"image": "maps/mask.png", "wrap": "repeat"}
    path = tmp_path / "spec.json"
    path.write_text(json.dumps(data))
    return designer.load_spec(path)


def test_the_atlas_holds_each_image_at_the_renderers_offsets(tmp_path: Path) -> None:
    spec = image_spec(tmp_path)
    params = noise_params(spec)
    atlas = field_texture(params)
    assert atlas is not None
    assert image_field_paths(spec) == ["variation.rotation", "regions[1].mask"]
    width = field_texture_width(params)
    assert width == 3 * 5 + 2 * 2  # small maps: one row of every texel
    assert atlas.shape == (1, width, 2)
    info = fields_members(params)["_gn_field_info"]
    flat = atlas.reshape(-1, 2)
    rotation_offset, mask_offset = int(info[0, 2]), int(info[3, 2])
    phi = np.radians(params.variation.rotation.pixels)  # type: ignore[union-attr]
    assert phi.shape[:2] == (3, 5)
    # rotation texels are the doubled-angle unit vectors, row-major from the top row
    np.testing.assert_array_equal(flat[rotation_offset:rotation_offset + 15],
                                  params.variation.rotation.pixels.reshape(-1, 2))  # type: ignore[union-attr]
    mask = flat[mask_offset:mask_offset + 4]
    np.testing.assert_allclose(mask[:, 0], np.array([0, 255, 128, 64]) / 255.0, atol=1e-7)
    assert np.all(mask[:, 1] == 0.0)


def test_the_written_texture_reads_back_bit_for_bit(tmp_path: Path) -> None:
    spec = image_spec(tmp_path)
    atlas = field_texture(noise_params(spec))
    assert atlas is not None
    path = tmp_path / field_texture_name(spec)
    assert path.name == "maps-test_fields.exr"
    write_field_texture(path, atlas, spec)
    channels = read_channels(path)
    np.testing.assert_array_equal(channels["R"], atlas[:, :, 0])
    np.testing.assert_array_equal(channels["G"], atlas[:, :, 1])
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # nothing staged left


def test_a_spec_without_image_fields_has_no_texture(tmp_path: Path) -> None:
    spec = designer.load_spec("presets/blend-stone-to-grain.json")
    assert image_field_paths(spec) == []
    assert field_texture(noise_params(spec)) is None
    assert all(field_texture_file(spec, target) is None for target in TARGETS)


def test_targets_that_cannot_carry_a_field_refuse_it_in_one_line(tmp_path: Path) -> None:
    spec = image_spec(tmp_path)
    for target in TARGETS:
        if target.fields == "none":
            with pytest.raises(ValueError, match=r"^variation\.rotation: .*allowed: constant"):
                export_shader(spec, target)
        elif target.fields == "procedural":
            with pytest.raises(ValueError, match=r"^variation\.rotation: an image field"):
                export_shader(spec, target)
        elif target.fields == "texture":
            assert field_texture_file(spec, target) == "maps-test_fields.exr"
