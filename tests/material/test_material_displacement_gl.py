"""Displaced material previews on the GPU: tessellated and per-pixel (relief) displacement.

- The tessellation evaluation stage's vertices, read back from a storage buffer, sit at
  ``p + A (n(p) - midlevel) nu`` with ``n`` the numpy reference's value at the interpolated
  ``p`` (and ``nu``, ``uv``) within 1e-4 object units. The GPU forms the noise point in
  float32 cell units (values agree to ~3e-5, times ``A``); a vertex may differ more where an
  impulse lies within ~1e-6 cells of the truncation radius or (surface noise) a kernel is
  within float32 rounding of parallel to the normal, so 0.1 % outliers are allowed, as in
  ``test_material_preview_gl.py``.
- The tessellation level follows the screen: more triangles as the camera nears, one per
  patch when every edge is under a pixel.
- The displaced silhouette differs from the undisplaced one only in a band around it as wide
  as the largest displacement in pixels (plus 2 pixels for the multisampled edge and
  rounding), and does differ there.
- Tessellated and per-pixel images agree away from the silhouette (see the tolerance below).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest
from scipy.ndimage import binary_erosion, distance_transform_edt

from designer.material.camera import OrbitCamera
from designer.material.meshes import builtin_mesh
from designer.material.preview import mapping_setup, reference_values
from designer.material.relief import RELIEF_SIGMAS, relief_layer, vertex_curvatures
from designer.spec import NoiseSpec, load_spec, replace, spec_to_dict

pytestmark = pytest.mark.gl

ROOT = Path(__file__).resolve().parents[2]
AMPLITUDE = 0.04
MIDLEVEL = 0.25
SIZE = 96


def displaced_spec(amplitude: float = AMPLITUDE, midlevel: float = MIDLEVEL) -> NoiseSpec:
    """Coarse isotropic solid noise (3-4 cycles per object unit, 16 impulses per kernel)."""
    spec = load_spec(ROOT / "presets" / "solid-isotropic.json")
    material = spec_to_dict(spec)["material"]
    material["displacement"] = {"amplitude": amplitude, "midlevel": midlevel}
    kernel = {**spec_to_dict(spec)["kernel"], "impulses_per_kernel": 16}
    regions = [{"frequency": [3.0, 4.0], "orientation": [0, 360], "elevation": [-90, 90]}]
    return replace(spec, material=material, kernel=kernel, regions=regions, seed=5)


def pixels_per_unit(camera: OrbitCamera, size: int) -> float:
    """Screen pixels per object unit at the object's centre distance."""
    return (size / 2) / (np.tan(np.radians(camera.fov_y) / 2) * camera.distance)


@pytest.mark.parametrize("mapping", ["solid", "surface", "uv"])
def test_tessellated_vertices_move_by_the_noise_along_the_normal(
    preview_renderer: Any, checked_gl: Any, mapping: str
) -> None:
    spec = displaced_spec()
    mesh = builtin_mesh("sphere")
    vertices = preview_renderer.tessellated_vertices(spec, mesh, mapping, size=64)
    assert vertices.total == len(vertices.noise) > mesh.triangle_count
    setup = mapping_setup(spec, mesh, mapping)
    reference = reference_values(setup, vertices.base, vertices.normal, vertices.uv)
    base = vertices.base.astype(np.float64)
    normal = vertices.normal.astype(np.float64)
    expected = base + AMPLITUDE * (reference[:, None] - MIDLEVEL) * normal
    error = np.abs(vertices.displaced - expected).max(axis=1)
    assert np.mean(error > 1e-4) <= 1e-3, (mapping, error.max())
    # the GPU's own n gives the displaced point to float32 rounding
    own = base + AMPLITUDE * (vertices.noise[:, None].astype(np.float64) - MIDLEVEL) * normal
    assert np.abs(vertices.displaced - own).max() < 2e-6
    np.testing.assert_allclose(np.linalg.norm(normal, axis=1), 1.0, atol=1e-5)


def test_tessellation_level_rises_as_the_camera_nears(
    preview_renderer: Any, checked_gl: Any
) -> None:
    spec = displaced_spec()
    mesh = builtin_mesh("plane")
    counts = [
        preview_renderer.tessellated_primitives(
            spec, mesh, "solid", size=SIZE, camera=OrbitCamera(distance=distance)
        )
        for distance in (400.0, 8.0, 4.0, 2.5)
    ]
    assert counts[0] == mesh.triangle_count  # every edge under a pixel: level 1
    assert counts[0] < counts[1] < counts[2] < counts[3], counts


def coverage(renderer: Any, spec: NoiseSpec, method: str, mesh_name: str = "sphere") -> Any:
    return renderer.render_frame(
        spec, builtin_mesh(mesh_name), "solid", size=SIZE, method=method
    ).coverage


@pytest.mark.parametrize("method", ["tessellated", "per-pixel"])
def test_displaced_silhouette_moves_within_a_band(
    preview_renderer: Any, checked_gl: Any, method: str
) -> None:
    flat = coverage(preview_renderer, displaced_spec(0.0, 0.0), "tessellated") > 0.5
    moved = coverage(preview_renderer, displaced_spec(), method) > 0.5
    camera = OrbitCamera()
    reach = AMPLITUDE * (RELIEF_SIGMAS + abs(MIDLEVEL)) * pixels_per_unit(camera, SIZE)
    edge = flat ^ binary_erosion(flat)
    distance = distance_transform_edt(~edge)
    changed = flat != moved
    assert changed.sum() >= 0.2 * edge.sum(), (changed.sum(), edge.sum())  # it moves
    assert distance[changed].max() <= reach + 2.0, (distance[changed].max(), reach)


def test_tessellated_and_per_pixel_agree_away_from_the_silhouette(
    preview_renderer: Any, checked_gl: Any
) -> None:
    """Mean absolute difference of interior pixels (sRGB, 0 to 1) under 0.04 on the plane and
    0.03 on the sphere (measured 0.020 and 0.009). They differ by the tessellation's linear
    interpolation between vertices about 4 pixels apart (the shading point moves by a
    fraction of a pixel), by the relief search's finite steps, and on the sphere by the
    relief's local sphere model of the base surface (exact on this mesh only up to its flat
    facets); specular highlights
    magnify sub-pixel shifts. The images differ by ~0.3 where the geometry differs (the
    silhouette), hence the band of the previous test is left out."""
    spec = displaced_spec()
    camera = OrbitCamera(pitch=35.0, distance=3.0)
    reach = AMPLITUDE * (RELIEF_SIGMAS + abs(MIDLEVEL)) * pixels_per_unit(camera, SIZE)
    for mesh_name, tolerance in (("plane", 0.04), ("sphere", 0.03)):
        mesh = builtin_mesh(mesh_name)
        frames = [
            preview_renderer.render_frame(spec, mesh, "solid", SIZE, camera, method=method)
            for method in ("tessellated", "per-pixel")
        ]
        inside = (frames[0].coverage == 1.0) & (frames[1].coverage == 1.0)
        interior = binary_erosion(inside, iterations=int(np.ceil(reach)) + 1)
        assert interior.sum() > 0.15 * SIZE * SIZE, mesh_name
        a, b = (frame.image.astype(np.float64) / 255.0 for frame in frames)
        difference = np.abs(a - b).mean(axis=2)[interior].mean()
        assert difference < tolerance, (mesh_name, difference)


def test_per_pixel_plane_seen_from_behind_shows_its_base(
    preview_renderer: Any, checked_gl: Any
) -> None:
    """From behind (yaw 180 + 25), the relief's flat back faces show the un-displaced plane,
    bump-shaded, not nothing: inside the bump preview's outline, short of it by at most the
    shell's offset (the shell, pushed away from this viewer by the layer's top height, is what
    is rasterised), and shaded like the tessellated back (mean abs difference of interior
    pixels under 0.06, measured 0.039; the tessellated back is displaced, this one is flat).
    Without the fallback nothing shows (coverage 0)."""
    spec = displaced_spec()
    mesh = builtin_mesh("plane")
    camera = OrbitCamera(yaw=205.0, pitch=35.0, distance=3.0)
    frames = {
        method: preview_renderer.render_frame(spec, mesh, "solid", SIZE, camera, method=method)
        for method in ("bump", "per-pixel", "tessellated")
    }
    base = frames["bump"].coverage > 0.5
    shown = frames["per-pixel"].coverage > 0.5
    assert shown.sum() > 0.85 * base.sum() > 0.1 * SIZE * SIZE, (shown.sum(), base.sum())
    reach = AMPLITUDE * (RELIEF_SIGMAS + abs(MIDLEVEL)) * pixels_per_unit(camera, SIZE)
    edge = base ^ binary_erosion(base)
    assert distance_transform_edt(~edge)[base != shown].max(initial=0.0) <= reach + 2.0
    interior = binary_erosion(base & shown, iterations=int(np.ceil(reach)) + 1)
    a, b = (frames[m].image.astype(np.float64) / 255.0 for m in ("per-pixel", "tessellated"))
    difference = np.abs(a - b).mean(axis=2)[interior].mean()
    assert difference < 0.06, difference


def test_vertex_curvatures_of_the_builtin_meshes() -> None:
    sphere = builtin_mesh("sphere")
    np.testing.assert_allclose(
        vertex_curvatures(sphere.positions, sphere.normals, sphere.indices), 1.0, atol=1e-3
    )
    plane = builtin_mesh("plane")
    assert np.all(vertex_curvatures(plane.positions, plane.normals, plane.indices) == 0.0)
    spec = displaced_spec(0.05, 1.0)
    assert relief_layer(spec.material.displacement) == pytest.approx((-0.25, 0.15))
    assert relief_layer(displaced_spec(-0.05, 0.0).material.displacement) == pytest.approx(
        (-0.2, 0.2)
    )


@pytest.mark.parametrize(("mesh_name", "overlap"), [("torus", 0.85), ("octahedron.obj", 0.5)])
def test_every_mesh_displaces_by_both_methods(
    preview_renderer: Any, checked_gl: Any, mesh_name: str, overlap: float
) -> None:
    """The torus (saddles inside) and an OBJ's eight flat faces: the tessellated silhouette
    stays within the band of the bump-only one, and the per-pixel coverage overlaps the
    tessellated one (intersection over union at least ``overlap``). The relief's local model
    of the base surface (a sphere of the normal curvature along the ray, its positions
    curving with its normals) misses part of the torus's inner wall seen at grazing
    incidence, and on the octahedron, whose positions are flat while its smooth normals turn
    by 110 degrees from face to face, it leaves gaps along the edges (measured 0.89 and 0.58
    at 64 px): per-pixel displacement is for meshes whose normals follow their shape."""
    from designer.material.meshes import load_obj

    mesh = (
        load_obj(Path(__file__).parent / "data" / mesh_name)
        if mesh_name.endswith(".obj")
        else builtin_mesh(mesh_name)
    )
    spec = displaced_spec()
    frames = [
        preview_renderer.render_frame(spec, mesh, "solid", 64, method=method)
        for method in ("bump", "tessellated", "per-pixel")
    ]
    bump, tessellated, per_pixel = (frame.coverage > 0.5 for frame in frames)
    assert bump.sum() > 0.1 * 64 * 64
    reach = AMPLITUDE * (RELIEF_SIGMAS + abs(MIDLEVEL)) * pixels_per_unit(OrbitCamera(), 64)
    edge = bump ^ binary_erosion(bump)
    near = distance_transform_edt(~edge) <= reach + 2.0
    assert np.all((tessellated == bump) | near)
    union = (tessellated | per_pixel).sum()
    assert (tessellated & per_pixel).sum() >= overlap * union, (
        tessellated & per_pixel
    ).sum() / union
