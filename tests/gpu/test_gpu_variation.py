"""Variation across the plane on the GPU backends (contract, "Variation across the plane").

The shaders do not read fields yet: a spec whose fields are all constant renders as its frozen
design (identity constants exactly as version 3), and one with a varying field is refused by
``backend="gpu"`` with one line naming the field, while ``backend="auto"`` renders it on the
CPU reference.
"""

from __future__ import annotations

import copy
from typing import Any

import numpy as np
import pytest

import designer
from designer.fields import local_design
from designer.gpu import GpuRenderer
from designer.spec import parse_spec

BASE: dict[str, Any] = {
    "format": "gabor-noise-spec",
    "version": 3,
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


def test_varying_fields_are_refused_by_gpu_and_rendered_by_auto_on_the_cpu() -> None:
    data = copy.deepcopy(BASE)
    data["variation"] = {"rotation": {"vortex": {"center": [1.5, 1.0]}}}
    spec = parse_spec(data)
    with pytest.raises(ValueError, match=r"variation\.rotation is a vortex field") as caught:
        designer.render(spec, 32, 32, backend="gpu")
    assert "\n" not in str(caught.value)
    auto = designer.render(spec, 32, 32, backend="auto")
    assert np.array_equal(auto, designer.render(spec, 32, 32, backend="cpu"))
