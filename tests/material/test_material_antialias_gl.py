"""The material preview's anti-aliasing: kernels filtered with each shaded point's footprint.

The GPU (``shaders/lib/footprint.glsl`` through ``shaders/material.glsl``) against the numpy
twin :func:`designer.reference.evaluate_filtered` with a fixed covariance, and the
screen-space footprint's effect: fine noise seen from afar fades instead of aliasing, and a
close view is left as it is.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

from designer.material.camera import OrbitCamera
from designer.material.meshes import builtin_mesh, plane
from designer.material.preview import (
    BACKGROUND,
    FOOTPRINT_REACH,
    MaterialPreviewRenderer,
    mapping_setup,
    noise_points,
)
from designer.reference import evaluate_filtered
from designer.spec import NoiseSpec, load_spec, replace

pytestmark = pytest.mark.gl

ROOT = Path(__file__).resolve().parents[2]


def preset(name: str) -> NoiseSpec:
    return load_spec(ROOT / "presets" / f"{name}.json")


@pytest.mark.parametrize(
    ("name", "mapping", "mesh_name"),
    [
        ("wood-grain", "uv", "plane"),
        ("surface-plaster", "surface", "sphere"),
        ("tileable-stone-floor", "uv", "torus"),  # periodic uv: nominal vs periodic cells
    ],
)
def test_fixed_footprint_matches_reference(
    preview_renderer: MaterialPreviewRenderer, name: str, mapping: str, mesh_name: str
) -> None:
    """A fixed, rotated covariance at every pixel: the GPU's filtered kernels equal the
    reference's with the same bounded-reach rule. Float32 vs float64 kernels agree to ~1e-6
    (measured 2e-8 - 4e-6); a kernel whose truncation edge passes within rounding of a point
    may be cut differently (a step of at most t times its amplitude): 99 % within 1e-4, all
    within 0.05."""
    spec = preset(name)
    mesh = plane() if mesh_name == "plane" else builtin_mesh(mesh_name)
    setup = mapping_setup(spec, mesh, mapping)
    dims = 2 if mapping == "uv" else 3
    side = setup.params.cell_size
    covariance = np.diag([(0.7 * side) ** 2, (0.3 * side) ** 2, (0.5 * side) ** 2][:dims])
    covariance[0, 1] = covariance[1, 0] = 0.5 * 0.7 * 0.3 * side**2
    samples = preview_renderer.render_values(
        spec, mesh, mapping, 48, OrbitCamera(yaw=20.0), antialias=True, footprint=covariance
    )
    rows, cols = np.nonzero(samples.mask)
    points = noise_points(
        setup, samples.position[rows, cols].astype(np.float64), samples.uv[rows, cols]
    )
    normals = samples.normal[rows, cols].astype(np.float64) if setup.params.surface else None
    reach = FOOTPRINT_REACH["uv" if dims == 2 else "3d"]
    cpu = evaluate_filtered(setup.params, points, covariance, normals, max_reach=reach)
    error = np.abs(samples.noise[rows, cols] - cpu)
    assert np.percentile(error, 99) < 1e-4
    assert error.max() < 0.05
    plain = preview_renderer.render_values(spec, mesh, mapping, 48, OrbitCamera(yaw=20.0))
    assert np.abs(plain.noise - samples.noise)[samples.mask].max() > 0.1  # it filtered


def test_far_view_fades_instead_of_aliasing(preview_renderer: MaterialPreviewRenderer) -> None:
    """The default design (F 24-32 cycles per unit, a = 16) on the plane in a 64-pixel view
    from 3 units away: a pixel covers 0.025-0.05 noise units (Nyquist 10-20 cycles per unit,
    below the band), so point samples alias (variance ~1) and the footprint-filtered noise
    fades (variance <= 0.25; measured 0.15 in uv and solid)."""
    spec = preset("default")
    camera = OrbitCamera(yaw=0.0, pitch=60.0, distance=3.0)
    for mapping in ("uv", "solid"):
        filtered = preview_renderer.render_values(
            spec, plane(), mapping, 64, camera, antialias=True
        )
        aliased = preview_renderer.render_values(spec, plane(), mapping, 64, camera)
        mask = filtered.mask
        assert mask.mean() > 0.3
        assert 0.7 < aliased.noise[mask].var() < 1.3
        assert filtered.noise[mask].var() <= 0.25


def test_close_view_is_left_as_it_is(preview_renderer: MaterialPreviewRenderer) -> None:
    """Where a pixel is much smaller than the wavelength the footprint does (almost) nothing:
    a 256-pixel view of the default design at a quarter of its scale. Measured: correlation
    1.000, the same variance."""
    spec = preset("default")
    spec = replace(spec, material={**spec.material.model_dump(mode="json"), "scale": 0.25})
    camera = OrbitCamera(yaw=0.0, pitch=30.0, distance=2.5)
    for mapping in ("uv", "surface"):
        filtered = preview_renderer.render_values(
            spec, plane(), mapping, 256, camera, antialias=True
        )
        plain = preview_renderer.render_values(spec, plane(), mapping, 256, camera)
        mask = filtered.mask
        assert mask.mean() > 0.5
        correlation = np.corrcoef(filtered.noise[mask], plain.noise[mask])[0, 1]
        assert correlation > 0.995
        assert filtered.noise[mask].var() == pytest.approx(plain.noise[mask].var(), rel=0.02)


def test_shaded_render_is_filtered_by_default(preview_renderer: MaterialPreviewRenderer) -> None:
    """``render`` filters unless told not to: the far view's shaded pixels vary less."""
    spec = preset("default")
    camera = OrbitCamera(yaw=0.0, pitch=60.0, distance=3.0)
    filtered: Any = preview_renderer.render(spec, plane(), "uv", 64, camera)
    aliased: Any = preview_renderer.render(spec, plane(), "uv", 64, camera, antialias=False)
    background = np.round(np.asarray(BACKGROUND[:3]) * 255.0)
    on_plane = np.any(np.abs(aliased.astype(float) - background) > 1.0, axis=-1)
    assert on_plane.mean() > 0.3
    assert filtered[on_plane].astype(float).std() < 0.7 * aliased[on_plane].astype(float).std()
