"""The material preview's noise mapping on the CPU (numpy reference, no GL): the uv mapping of
periodic designs is the baked texture set's, and everything else is as before.

A periodic design (``view.periodic``) in the ``"uv"`` mapping evaluates the exact periodic
noise at ``(x0, y0) + uv * uv_scale * P`` (OpenGL texture coordinates, v up), one period per
UV unit: the noise at ``u`` and ``u + 1`` (``v`` and ``v + 1``) is the same, so a mesh's UV
seam has none, and the noise at a texture coordinate is the baked height map's there.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

from designer.baking import bake_maps
from designer.material.meshes import builtin_mesh, load_obj
from designer.material.preview import mapping_setup, noise_points, reference_values, shader_cells
from designer.params import pixel_centers
from designer.spec import NoiseSpec, load_spec, replace

ROOT = Path(__file__).resolve().parents[2]
TILEABLE = [
    "tileable-brushed-metal",
    "tileable-fabric",
    "tileable-stone-floor",
    "tileable-wood-planks",
]
PARITY_TOLERANCE = 1e-3  # the renderers' CPU/GPU parity tolerance (tests/gpu)


def preset(name: str) -> NoiseSpec:
    return load_spec(ROOT / "presets" / f"{name}.json")


def with_view(spec: NoiseSpec, **view: Any) -> NoiseSpec:
    return replace(spec, view={**spec.view.model_dump(mode="json"), **view})


def with_material(spec: NoiseSpec, **material: Any) -> NoiseSpec:
    return replace(spec, material={**spec.material.model_dump(mode="json"), **material})


def uv_values(spec: NoiseSpec, uvs: np.ndarray, mesh_name: str = "torus") -> np.ndarray:
    setup = mapping_setup(spec, builtin_mesh(mesh_name), "uv")
    return reference_values(setup, np.zeros((len(uvs), 3)), uvs=uvs)


def edge_pairs(count: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Points on the u = 0 and v = 0 edges of the UV square and their images at u = 1, v = 1."""
    rng = np.random.default_rng(seed)
    along = np.concatenate([np.linspace(0.0, 1.0, 17), rng.uniform(0.0, 1.0, count)])
    zeros, ones = np.zeros_like(along), np.ones_like(along)
    first = np.concatenate([np.column_stack([zeros, along]), np.column_stack([along, zeros])])
    second = np.concatenate([np.column_stack([ones, along]), np.column_stack([along, ones])])
    return first, second


@pytest.mark.parametrize("name", TILEABLE)
def test_periodic_uv_noise_is_the_same_across_the_uv_edges(name: str) -> None:
    """n at uv (0, v) equals n at (1, v), and n at (u, 0) equals (u, 1): to float rounding
    (1e-6; bit for bit here, since x0 + P is exact for these windows). The same spec with
    ``periodic: false`` differs there like independent noise (rms > 0.5): the check detects
    a seam."""
    spec = preset(name)
    assert spec.view.periodic
    first, second = edge_pairs(200, seed=1)
    a, b = uv_values(spec, first), uv_values(spec, second)
    assert float(np.std(a)) > 0.3  # a real pattern along the edges
    assert float(np.max(np.abs(a - b))) <= 1e-6
    plain = with_view(spec, periodic=False)
    seam = uv_values(plain, first) - uv_values(plain, second)
    assert float(np.sqrt(np.mean(seam.astype(np.float64) ** 2))) > 0.5


def test_whole_uv_shifts_and_offset_windows() -> None:
    """Any whole UV shift (i, j) gives the same noise, also for a window that does not start
    at the origin (x0 + P then rounds in float64: equal to float rounding), for a
    non-square period and whole ``uv_scale`` repeats (uv_scale = 3: three periods per UV unit,
    so u and u + 1/3 agree too)."""
    spec = with_view(
        preset("tileable-stone-floor"), window=[0.3, -0.7, 2.55, 1.05], periodic=True
    )  # P = (2.25, 1.75)
    rng = np.random.default_rng(2)
    uvs = rng.uniform(0.0, 1.0, (300, 2))
    base = uv_values(spec, uvs)
    assert float(np.std(base)) > 0.3
    for shift in ((1, 0), (0, 1), (-2, 3), (40, -17)):
        moved = uv_values(spec, uvs + np.array(shift, dtype=np.float64))
        assert float(np.max(np.abs(moved - base))) <= 1e-5, shift
    repeated = with_material(spec, uv_scale=3.0)
    thirds = uv_values(repeated, uvs / 3.0)
    np.testing.assert_allclose(thirds, base, atol=1e-5)  # one period per third of a UV unit
    np.testing.assert_allclose(uv_values(repeated, uvs / 3.0 + 1 / 3), base, atol=1e-5)


@pytest.mark.parametrize("name", TILEABLE)
def test_periodic_uv_mapping_is_the_baked_height_map(name: str) -> None:
    """The noise the preview shows at a texture coordinate is the baked height map's texel
    there: pixel (row r, column c) of a W x H bake lies at OpenGL uv
    ``((c + 0.5) / W, 1 - (r + 0.5) / H)`` (glTF's TEXCOORD_0 is ``(u, 1 - v)``: row 0 at
    v_gltf = 0). Within the renderer parity tolerance at every texel (the two paths form the
    same noise points in float64 in a different order; measured: equal to ~1e-7). The
    material's ``scale`` (object size) does not change the uv mapping, as it does not change
    the baked textures; ``uv_scale`` = 2 repeats the bake twice per UV unit."""
    spec = preset(name)
    width, height = 48, 40
    baked = bake_maps(spec, (width, height), backend="cpu").height
    columns = (np.arange(width) + 0.5) / width
    rows = 1.0 - (np.arange(height) + 0.5) / height
    u, v = np.meshgrid(columns, rows)
    uvs = np.column_stack([u.ravel(), v.ravel()])
    shown = uv_values(spec, uvs).reshape(height, width)
    assert float(np.max(np.abs(shown - baked))) <= PARITY_TOLERANCE
    # the bake's own sample points are the mapping's noise points
    xs, ys = pixel_centers(spec.view.window, width, height)
    grid = np.column_stack([np.tile(xs, height), np.repeat(ys, width)])
    setup = mapping_setup(spec, builtin_mesh("sphere"), "uv")
    np.testing.assert_allclose(noise_points(setup, np.zeros((len(uvs), 3)), uvs), grid, atol=1e-12)
    bigger = with_material(spec, scale=3.5)
    np.testing.assert_array_equal(uv_values(bigger, uvs).reshape(height, width), shown)
    twice = with_material(spec, uv_scale=2.0)
    for i, j in ((0, 0), (1, 0), (1, 1)):
        tile = uv_values(twice, (uvs + np.array([i, j])) / 2.0).reshape(height, width)
        assert float(np.max(np.abs(tile - baked))) <= PARITY_TOLERANCE


def test_periodic_uv_mapping_does_not_depend_on_the_mesh() -> None:
    """UVs are the texture's coordinates on every mesh (the bake has no mesh): the torus, the
    sphere, the plane and an OBJ file map the same uv to the same noise point; only the
    bump step follows the mesh's UV extent (object units per UV unit)."""
    spec = preset("tileable-fabric")
    meshes = [builtin_mesh(name) for name in ("torus", "sphere", "plane")]
    meshes.append(load_obj(Path(__file__).parent / "data" / "octahedron.obj"))
    uvs = np.random.default_rng(3).uniform(-1.0, 2.0, (50, 2))
    setups = [mapping_setup(spec, mesh, "uv") for mesh in meshes]
    points = [noise_points(setup, np.zeros((50, 3)), uvs) for setup in setups]
    for other in points[1:]:
        np.testing.assert_array_equal(other, points[0])
    for setup, mesh in zip(setups, meshes, strict=True):
        assert setup.params.periodic and setup.uv_origin == 0.0
        np.testing.assert_array_equal(setup.uv_scale, spec.view.period)
        # the bump step resolves the finest wavelength along the surface: 1/20 of it or less
        top = max(r.frequency[1] for r in spec.regions) + spec.kernel.bandwidth
        per_object = top * np.max(np.asarray(spec.view.period) / np.asarray(mesh.uv_extent))
        assert 0.0 < setup.fd_step <= min(0.01, 0.05 / per_object) * (1 + 1e-12)


def test_non_periodic_and_3d_mappings_are_unchanged() -> None:
    """A non-periodic design keeps the uv mapping of before (the window's centre at uv 0.5,
    ``uv_scale * k * e`` noise units per UV unit, no periodic grid), and a periodic design's
    surface and solid mappings stay the non-periodic noise at ``c + k x`` (3D points have no
    window to repeat)."""
    spec = preset("wood-grain")
    assert not spec.view.periodic
    mesh = builtin_mesh("sphere")
    setup = mapping_setup(spec, mesh, "uv")
    x0, y0, x1, y1 = spec.view.window
    k = spec.material.scale * (x1 - x0) / 2.0
    assert not setup.params.periodic and setup.uv_origin == 0.5
    np.testing.assert_array_equal(setup.center, [(x0 + x1) / 2.0, (y0 + y1) / 2.0])
    np.testing.assert_array_equal(
        setup.uv_scale, spec.material.uv_scale * k * np.asarray(mesh.uv_extent)
    )
    uvs = np.array([[0.5, 0.5], [0.0, 0.25], [1.0, 0.25]])
    np.testing.assert_array_equal(
        noise_points(setup, np.zeros((3, 3)), uvs), setup.center + (uvs - 0.5) * setup.uv_scale
    )
    periodic = preset("tileable-wood-planks")
    for mapping in ("surface", "solid"):
        solid = mapping_setup(periodic, mesh, mapping)
        assert not solid.params.periodic
        assert solid.center.shape == (3,)


@pytest.mark.parametrize("uv_scale", [1.0, 2.0, 0.5])
def test_shader_cells_of_the_periodic_uv_mapping(uv_scale: float) -> None:
    """The GPU's cell-unit uniforms: the window corner's periodic cell (mod k) and fraction,
    and ``uv_scale * k`` periodic cells per UV unit exactly (a whole number for whole
    repeats, so u = 1 lands on the cell and fraction of u = 0)."""
    spec = with_material(
        with_view(preset("tileable-wood-planks"), window=[-1.3, 0.45, 0.7, 2.45]), uv_scale=uv_scale
    )
    setup = mapping_setup(spec, builtin_mesh("torus"), "uv")
    cells, fractions, uv_to_cells = shader_cells(setup)
    period_cells = np.asarray(setup.params.period_cells)
    np.testing.assert_array_equal(uv_to_cells, uv_scale * period_cells)
    assert np.all((cells >= 0) & (cells < period_cells))
    assert np.all((fractions >= 0.0) & (fractions < 1.0))
    sides = np.array([setup.params.axis_cell_size(axis) for axis in (0, 1)])
    corner = (cells + fractions.astype(np.float64)) * sides  # the window's corner mod P
    periods = (corner - setup.center) / np.asarray(spec.view.period)
    np.testing.assert_allclose(periods - np.round(periods), 0.0, atol=1e-6)
