"""The material preview on the GPU: CPU/GPU parity of the mapped noise, and rendered images.

Parity: ``render_values`` draws the raw noise of a mapping into an R32F target together with
the object-space point and the normal of every pixel (RGBA32F targets); the numpy reference
evaluates the same noise at those points (:func:`designer.material.preview.reference_values`).
The GPU forms the noise point in float32 cell units (``c_frac + x k / s``) where the CPU uses
float64, so fractions differ by ~1e-6 cells; values agree to ~3e-5. A pixel differs by up to
the kernel's value at the cut (t = 5 % of one impulse, ~0.03 in n) when an impulse lies
within ~1e-6 cells of the truncation radius: about 1 pixel in 10 000 at 128 x 128 on the
stripes and Lagae presets; the test allows 0.1 % such pixels. Evaluated at the point the
shader actually formed (:func:`gpu_points`), the reference agrees at every pixel.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

from designer.material.camera import OrbitCamera
from designer.material.meshes import Mesh, builtin_mesh, load_obj, plane
from designer.material.preview import (
    BACKGROUND,
    MappingSetup,
    MaterialPreviewRenderer,
    mapping_setup,
    reference_values,
)
from designer.params import split_coordinates
from designer.reference import evaluate_points
from designer.spec import MAPPINGS, NoiseSpec, load_spec, replace

pytestmark = pytest.mark.gl

ROOT = Path(__file__).resolve().parents[2]
DATA = Path(__file__).parent / "data"
TOLERANCE = 1e-3
MAX_OUTLIER_FRACTION = 1e-3


def preset(name: str) -> NoiseSpec:
    return load_spec(ROOT / "presets" / f"{name}.json")


def band_surface() -> NoiseSpec:
    return replace(
        preset("solid-isotropic"),
        dimension="surface",
        seed=11,
        regions=[{"frequency": [6, 12], "orientation": [20, 160], "elevation": [-40, 60]}],
    )


MESHES: dict[str, Any] = {
    "sphere": lambda: builtin_mesh("sphere"),
    "torus": lambda: builtin_mesh("torus"),
    "plane": lambda: builtin_mesh("plane"),
    "octahedron.obj": lambda: load_obj(DATA / "octahedron.obj"),
}


def gpu_points(setup: MappingSetup, positions: np.ndarray) -> np.ndarray:
    """Noise points as ``shaders/material.glsl`` computes them: ``q = c_frac + x * (k / s)``
    in float32 cell units, then split into cell and frac."""
    cells, fracs = split_coordinates(setup.center, setup.params.cell_size)
    scale = np.float32(setup.object_scale / setup.params.cell_size)
    q = fracs.astype(np.float32) + positions.astype(np.float32) * scale
    base = np.floor(q)
    return (cells + base.astype(np.float64) + (q - base).astype(np.float64)) * (
        setup.params.cell_size
    )


def compare(gpu: np.ndarray, cpu: np.ndarray) -> tuple[float, float]:
    difference = np.abs(gpu.astype(np.float64) - cpu.astype(np.float64))
    outliers = float(np.mean(difference > TOLERANCE))
    inliers = difference[difference <= TOLERANCE]
    return float(inliers.max(initial=0.0)), outliers


@pytest.mark.parametrize(
    ("spec_name", "mapping", "mesh_name"),
    [
        ("solid-isotropic", "solid", "sphere"),
        ("solid-isotropic", "surface", "sphere"),
        ("band-surface", "surface", "torus"),
        ("stripes", "surface", "sphere"),
        ("stripes", "solid", "torus"),
        ("lagae-demo", "surface", "sphere"),  # window centre (128, 128): offsets in cells
    ],
)
def test_gpu_matches_reference_on_mesh_points(
    preview_renderer: MaterialPreviewRenderer, spec_name: str, mapping: str, mesh_name: str
) -> None:
    spec = band_surface() if spec_name == "band-surface" else preset(spec_name)
    mesh = MESHES[mesh_name]()
    samples = preview_renderer.render_values(spec, mesh, mapping, 80, OrbitCamera(yaw=40.0))
    assert samples.mask.mean() > 0.3
    rows, cols = np.nonzero(samples.mask)
    pick = np.arange(0, len(rows), 3)  # a third of the object pixels
    rows, cols = rows[pick], cols[pick]
    setup = mapping_setup(spec, mesh, mapping)
    cpu = reference_values(
        setup,
        samples.position[rows, cols].astype(np.float64),
        samples.normal[rows, cols].astype(np.float64),
    )
    assert np.std(cpu) > 0.3  # a real pattern, not a constant
    worst, outliers = compare(samples.noise[rows, cols], cpu)
    assert worst < TOLERANCE
    assert outliers <= MAX_OUTLIER_FRACTION
    # With the noise point formed as the shader forms it (float32 cell units), even the
    # truncation-boundary pixels agree: every pixel within the tolerance.
    exact = evaluate_points(
        setup.params,
        gpu_points(setup, samples.position[rows, cols]),
        samples.normal[rows, cols].astype(np.float64) if setup.params.surface else None,
    )
    assert np.abs(samples.noise[rows, cols] - exact).max() < TOLERANCE
    assert np.all(samples.noise[~samples.mask] == 0.0)
    lengths = np.linalg.norm(samples.normal[samples.mask], axis=1)
    assert np.allclose(lengths, 1.0, atol=1e-5)


def test_uv_mapping_matches_reference_on_the_plane(
    preview_renderer: MaterialPreviewRenderer,
) -> None:
    spec = preset("wood-grain")
    mesh = plane()
    samples = preview_renderer.render_values(spec, mesh, "uv", 80, OrbitCamera(yaw=0, pitch=0))
    rows, cols = np.nonzero(samples.mask)
    position = samples.position[rows, cols].astype(np.float64)
    half = float(np.abs(mesh.positions).max())
    uvs = position[:, :2] / (2.0 * half) + 0.5  # the plane's parametrisation
    cpu = reference_values(mapping_setup(spec, mesh, "uv"), position, uvs=uvs)
    worst, outliers = compare(samples.noise[rows, cols], cpu)
    assert worst < TOLERANCE
    assert outliers <= MAX_OUTLIER_FRACTION


def test_plane_surface_noise_is_the_designer_surface_view(
    preview_renderer: MaterialPreviewRenderer,
) -> None:
    """On the plane facing +z, surface noise is the spec's surface slice z = view.z."""
    spec = band_surface()
    samples = preview_renderer.render_values(spec, plane(), "surface", 48, OrbitCamera(0, 0))
    rows, cols = np.nonzero(samples.mask)
    setup = mapping_setup(spec, plane(), "surface")
    points = setup.center + setup.object_scale * samples.position[rows, cols].astype(np.float64)
    from designer.api import evaluate

    expected = evaluate(spec, points[:, :2])  # (N, 2) points: the plane z = view.z, normal +z
    assert np.abs(samples.noise[rows, cols] - expected).max() < TOLERANCE


# --------------------------------------------------------------------------------------------
# Shaded images


@pytest.fixture(scope="module")
def images(preview_renderer: MaterialPreviewRenderer) -> dict[tuple[str, str], np.ndarray]:
    spec = band_surface()  # directions off the xy plane: surface differs from solid on a plane
    return {
        (mesh_name, mapping): preview_renderer.render(spec, make(), mapping, 64)
        for mesh_name, make in MESHES.items()
        for mapping in MAPPINGS
    }


@pytest.mark.parametrize("mesh_name", list(MESHES))
@pytest.mark.parametrize("mapping", MAPPINGS)
def test_preview_is_not_degenerate(
    images: dict[tuple[str, str], np.ndarray], mesh_name: str, mapping: str
) -> None:
    image = images[(mesh_name, mapping)]
    assert image.shape == (64, 64, 3) and image.dtype == np.uint8
    background = np.round(np.array(BACKGROUND) * 255).astype(np.uint8)
    assert np.array_equal(image[0, 0], background)  # a corner is background
    on_object = np.any(np.abs(image.astype(int) - background) > 2, axis=2)
    assert 0.1 < on_object.mean() < 0.95
    assert image[on_object].std() > 10.0  # a pattern, not a flat colour


@pytest.mark.parametrize("mesh_name", list(MESHES))
def test_the_three_mappings_differ(
    images: dict[tuple[str, str], np.ndarray], mesh_name: str
) -> None:
    shown = [images[(mesh_name, mapping)].astype(np.float64) for mapping in MAPPINGS]
    for first in range(3):
        for second in range(first + 1, 3):
            assert np.abs(shown[first] - shown[second]).mean() > 2.0


def test_surface_equals_solid_on_the_plane_for_planar_directions(
    preview_renderer: MaterialPreviewRenderer,
) -> None:
    """A 2D spec's directions lie in the xy plane, so on the plane z = 0 projecting them into
    the tangent plane changes nothing: surface and solid noise are the same image there
    (and differ from UV-mapped 2D noise, a different impulse process)."""
    spec, mesh = preset("stripes"), builtin_mesh("plane")
    uv, surface, solid = (preview_renderer.render(spec, mesh, m, 48) for m in MAPPINGS)
    assert np.array_equal(surface, solid)
    assert np.abs(uv.astype(int) - surface.astype(int)).mean() > 2.0


def test_comparison_is_the_three_renders_side_by_side(
    preview_renderer: MaterialPreviewRenderer, checked_gl: Any
) -> None:
    spec, mesh = preset("wood-grain"), builtin_mesh("sphere")
    framebuffer = checked_gl.fbo
    strip = preview_renderer.render_comparison(spec, mesh, 40)
    assert checked_gl.fbo == framebuffer  # the bound framebuffer is restored
    assert strip.shape == (40, 120, 3)
    for index, mapping in enumerate(MAPPINGS):
        panel = preview_renderer.render(spec, mesh, mapping, 40)
        assert np.array_equal(strip[:, 40 * index : 40 * (index + 1)], panel)


def test_material_channels_change_the_image(preview_renderer: MaterialPreviewRenderer) -> None:
    spec, mesh = preset("stripes"), builtin_mesh("sphere")
    base = preview_renderer.render(spec, mesh, "surface", 48).astype(np.float64)

    def changed(**material: Any) -> float:
        edited = replace(spec, material={**spec.material.model_dump(mode="json"), **material})
        image = preview_renderer.render(edited, mesh, "surface", 48).astype(np.float64)
        return float(np.abs(image - base).mean())

    assert changed(height=0.0) > 0.3  # the bump shading
    assert changed(metalness=[1.0, 1.0]) > 2.0
    assert changed(roughness=[0.05, 0.05]) > 0.5
    flat = replace(spec, material={"albedo": "#808080", "height": 0.0})
    grey = preview_renderer.render(flat, mesh, "surface", 48)
    assert np.ptp(grey[24, 20:28, 0].astype(int) - grey[24, 20:28, 2].astype(int)) < 8


def test_render_size_and_camera(preview_renderer: MaterialPreviewRenderer) -> None:
    spec, mesh = preset("stripes"), builtin_mesh("torus")
    wide = preview_renderer.render(spec, mesh, "solid", (80, 40))
    assert wide.shape == (40, 80, 3)
    front = preview_renderer.render(spec, mesh, "solid", 40, OrbitCamera(yaw=0, pitch=0))
    top = preview_renderer.render(spec, mesh, "solid", 40, OrbitCamera(yaw=0, pitch=80))
    assert np.abs(front.astype(int) - top.astype(int)).mean() > 5.0
    with pytest.raises(ValueError, match="size"):
        preview_renderer.render(spec, mesh, "solid", 0)
    with pytest.raises(ValueError, match="mapping"):
        preview_renderer.render(spec, mesh, "cube", 16)


def test_mesh_buffers_are_cached_and_released(gl_context: Any) -> None:
    renderer = MaterialPreviewRenderer(gl_context)
    spec = preset("stripes")
    meshes: list[Mesh] = [builtin_mesh("plane") for _ in range(6)]
    for mesh in meshes:
        renderer.render(spec, mesh, "uv", 8)
    assert len(renderer._meshes) <= 4
    renderer.release()
    assert gl_context.error == "GL_NO_ERROR"
