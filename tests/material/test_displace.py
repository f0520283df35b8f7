"""Displaced meshes (issue 27, the CPU side): ``p + A (n(p) - midlevel) nu`` exactly, subdivision
sizes known in advance, recomputed normals, glTF the Khronos validator accepts, OBJ that reads
back, uv maps that land where the noise is, and bad input refused in one line with nothing
written."""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Any

import numpy as np
import pygltflib
import pytest
from test_bake import validate
from typer.testing import CliRunner

from designer.api import evaluate
from designer.cli import app
from designer.colormap import apply_colormap
from designer.imageio import read_image
from designer.material.displace import (
    MAX_DISPLACED_VERTICES,
    SubdivisionTooLarge,
    displace_mesh,
    displaced_size,
    recomputed_normals,
    subdivided_mesh,
)
from designer.material.mesh_files import mesh_material, write_mesh
from designer.material.meshes import load_obj
from designer.material.preview import mapping_setup, mapping_spec, noise_points
from designer.spec import NoiseSpec, load_spec, parse_spec, replace

DATA = Path(__file__).parent / "data"
PRESETS = Path(__file__).resolve().parents[2] / "presets"

SPEC: dict[str, Any] = {
    "format": "gabor-noise-spec",
    "version": 4,
    "name": "displace test",
    "seed": 11,
    "kernel": {"bandwidth": 6, "impulses_per_kernel": 16},
    "regions": [{"frequency": [3, 5], "orientation": [0, 360]}],
    "view": {"window": [0, 0, 2, 2]},
    "material": {"mapping": "surface", "displacement": {"amplitude": 0.05, "midlevel": 0.25}},
}


def the_spec(**material: Any) -> NoiseSpec:
    spec = parse_spec(SPEC)
    if material:
        spec = replace(spec, material={**spec.material.model_dump(mode="json"), **material})
    return spec


def expected_values(spec: NoiseSpec, mesh: Any) -> np.ndarray:
    """``n`` at the mesh's vertices through the public ``designer.evaluate``."""
    mapping = spec.material.mapping
    setup = mapping_setup(spec, mesh, mapping)
    points = noise_points(setup, mesh.positions, mesh.uvs)
    normals = mesh.normals if mapping == "surface" else None
    return evaluate(mapping_spec(spec, mapping), points, normals)


# --------------------------------------------------------------------------------------------
# Geometry


@pytest.mark.parametrize("mapping", ["surface", "solid", "uv"])
def test_vertices_move_by_the_noise_along_the_normal(mapping: str) -> None:
    spec = the_spec(mapping=mapping)
    source = subdivided_mesh("torus", 0)
    displaced = displace_mesh(spec, source)
    n = expected_values(spec, source).astype(np.float64)
    expected = source.positions + 0.05 * (n - 0.25)[:, None] * source.normals
    assert np.abs(displaced.mesh.positions - expected).max() < 1e-4
    assert np.array_equal(displaced.values, n.astype(np.float32))
    assert np.std(displaced.values) > 0.5  # the noise is not flat: the check has teeth
    assert np.array_equal(displaced.mesh.indices, source.indices)
    assert np.array_equal(displaced.mesh.uvs, source.uvs)


def test_the_same_vertices_in_the_same_order_for_any_amplitude() -> None:
    spec = the_spec()
    source = subdivided_mesh("sphere", 0)
    still = displace_mesh(spec, source, amplitude=0.0)
    assert np.array_equal(still.mesh.positions, source.positions)  # A = 0: the mesh itself
    assert np.array_equal(still.mesh.normals, source.normals)
    small, large = (displace_mesh(spec, source, amplitude=a) for a in (0.02, -0.08))
    offset_small = (small.mesh.positions - source.positions).astype(np.float64)
    offset_large = (large.mesh.positions - source.positions).astype(np.float64)
    assert np.abs(offset_large + 4.0 * offset_small).max() < 1e-5  # same points, scaled offsets


def test_recomputed_normals_follow_the_displaced_faces() -> None:
    spec = the_spec()
    displaced = displace_mesh(spec, subdivided_mesh("sphere", 1), amplitude=0.01).mesh
    positions = displaced.positions.astype(np.float64)
    a, b, c = (positions[displaced.indices[:, k]] for k in range(3))
    face = np.cross(b - a, c - a)
    area = np.linalg.norm(face, axis=1)
    face = face[area > 1e-12] / area[area > 1e-12, None]
    corners = displaced.indices[area > 1e-12]
    # each vertex normal leans the way its faces face: cos > 0.5 (60 degrees) for every corner,
    # and the median corner within 10 degrees
    cosines = np.concatenate(
        [np.sum(displaced.normals[corners[:, k]] * face, axis=1) for k in range(3)]
    )
    assert cosines.min() > 0.5
    assert np.median(cosines) > math.cos(math.radians(10))
    # the normals changed (the undisplaced sphere's are the positions)
    source = subdivided_mesh("sphere", 1)
    tilt = np.degrees(np.arccos(np.clip(np.sum(displaced.normals * source.normals, 1), -1, 1)))
    assert np.percentile(tilt, 90) > 5.0


def analytic_normals(spec: NoiseSpec, mesh: Any, amplitude: float) -> np.ndarray:
    """``normalize(nu - A grad_s n)``: the displaced surface's normal from the analytic gradient
    (``designer.evaluate(..., gradient=True)``), as the preview shades it
    (docs/displacement.md), exact on a flat base; ``grad_s`` the gradient along the tangent
    plane, chained through the mapping (``c + k x``; uv through ``[dP/du dP/dv]``)."""
    mapping = spec.material.mapping
    setup = mapping_setup(spec, mesh, mapping)
    base = mesh.positions.astype(np.float64)
    nu = mesh.normals.astype(np.float64)
    uvs = mesh.uvs.astype(np.float64)
    points = noise_points(setup, base, uvs)
    normals = nu if mapping == "surface" else None
    grad_x = evaluate(mapping_spec(spec, mapping), points, normals, gradient=True)[:, 1:]
    step = 1e-3  # the mappings are affine: central differences give their Jacobians exactly
    if mapping == "uv":
        d_du, d_dv = (
            (noise_points(setup, base, uvs + e) - noise_points(setup, base, uvs - e)) / (2 * step)
            for e in (np.array([step, 0.0]), np.array([0.0, step]))
        )
        n_u, n_v = np.sum(grad_x * d_du, 1), np.sum(grad_x * d_dv, 1)
        dpdu, dpdv = mesh.dpdu.astype(np.float64), mesh.dpdv.astype(np.float64)
        a, b, c = np.sum(dpdu * dpdu, 1), np.sum(dpdu * dpdv, 1), np.sum(dpdv * dpdv, 1)
        det = a * c - b * b
        gradient = ((c * n_u - b * n_v) / det)[:, None] * dpdu + ((a * n_v - b * n_u) / det)[
            :, None
        ] * dpdv
    else:
        jacobian = np.stack(
            [
                (noise_points(setup, base + e) - noise_points(setup, base - e)) / (2 * step)
                for e in np.eye(3) * step
            ],
            axis=2,
        )
        gradient = np.einsum("nij,ni->nj", jacobian, grad_x[:, :3])
    along = gradient - np.sum(gradient * nu, 1, keepdims=True) * nu
    normal = nu - amplitude * along
    return normal / np.linalg.norm(normal, axis=1, keepdims=True)


@pytest.mark.parametrize(
    ("mesh_name", "levels", "mapping", "ratio"),
    [
        ("plane", 4, "uv", 0.25),
        ("plane", 4, "surface", 0.25),
        ("plane", 4, "solid", 0.25),
        ("sphere", 2, "solid", 0.35),
    ],
)
def test_analytic_normals_match_the_displaced_faces(
    mesh_name: str, levels: int, mapping: str, ratio: float
) -> None:
    """The normals from the analytic gradient against the face normals of the displaced mesh
    (``recomputed_normals``, area-weighted). The faces only approximate the surface (their
    error grows with the edge length over the noise's wavelength), so the check is relative:
    the median angle between the two is under ``ratio`` of the median tilt the displacement
    gives the faces (measured 0.14-0.17 on the plane at 16 641 vertices, 0.22 on the sphere,
    whose curving normal the formula leaves out: an |H| kappa term, A = 0.001 here). Normals
    left at ``nu`` would score 1, a wrong sign about 2."""
    spec = load_spec(PRESETS / "solid-isotropic.json")
    spec = replace(spec, material={**spec.material.model_dump(mode="json"), "mapping": mapping})
    amplitude = 0.001
    source = subdivided_mesh(mesh_name, levels)
    faces = displace_mesh(spec, source, amplitude=amplitude).mesh.normals.astype(np.float64)
    analytic = analytic_normals(spec, source, amplitude)
    error = np.degrees(np.arccos(np.clip(np.sum(analytic * faces, 1), -1.0, 1.0)))
    tilt = np.degrees(
        np.arccos(np.clip(np.sum(source.normals.astype(np.float64) * faces, 1), -1.0, 1.0))
    )
    assert np.median(tilt) > 2.0  # the displacement tilts the faces measurably
    assert np.median(error) < ratio * np.median(tilt)
    if mesh_name == "plane":
        assert np.percentile(error, 99) < 0.6 * np.median(tilt)


def test_copies_of_a_seam_vertex_share_their_normal() -> None:
    positions = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 0, 0], [1, 1, 0]], np.float32)
    indices = np.array([[0, 1, 2], [3, 4, 2]], np.uint32)  # vertex 1 and 3 are one point
    tilted = positions.copy()
    tilted[4, 2] = 1.0
    normals = recomputed_normals(tilted, indices)
    assert np.array_equal(normals[1], normals[3])
    assert np.allclose(np.linalg.norm(normals, axis=1), 1.0, atol=1e-6)
    assert np.allclose(normals[0], [0, 0, 1])


@pytest.mark.parametrize("name", ["sphere", "torus", "plane", "octahedron.obj", "quad.obj"])
@pytest.mark.parametrize("levels", [0, 1, 2])
def test_the_size_is_known_before_the_mesh_is_built(name: str, levels: int) -> None:
    source = name if not name.endswith(".obj") else str(DATA / name)
    built = subdivided_mesh(source, levels)
    base = name if not name.endswith(".obj") else load_obj(DATA / name)
    size = displaced_size(base, levels)
    assert (size.vertices, size.triangles) == (built.vertex_count, built.triangle_count)


def test_an_obj_split_into_four_stays_on_its_faces_and_closed() -> None:
    base = load_obj(DATA / "octahedron.obj")
    split = subdivided_mesh(str(DATA / "octahedron.obj"), 2)
    assert split.triangle_count == 16 * base.triangle_count
    # every new vertex lies on a face of the octahedron: |x| + |y| + |z| is the base's constant
    radius = np.abs(base.positions).sum(axis=1)
    assert np.allclose(np.abs(split.positions).sum(axis=1), radius[0], atol=1e-6)
    # closed: each edge, as a pair of points, is used by exactly two triangles (neighbours
    # split their shared edge at the same midpoint, even where the file gives each face its own
    # copies of a vertex)
    _, point = np.unique(split.positions.round(6), axis=0, return_inverse=True)
    tri = point.reshape(-1)[split.indices.astype(np.int64)]
    edges = np.sort(np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]]), axis=1)
    _, uses = np.unique(edges, axis=0, return_counts=True)
    assert set(uses.tolist()) == {2}


def test_a_huge_subdivision_is_refused_with_its_size_before_it_is_built() -> None:
    with pytest.raises(SubdivisionTooLarge) as caught:
        subdivided_mesh("sphere", 7)
    message = str(caught.value)
    size = displaced_size("sphere", 7)
    assert size.vertices > MAX_DISPLACED_VERTICES
    assert f"{size.vertices:,} vertices" in message and "GiB" in message
    assert f"at most {MAX_DISPLACED_VERTICES:,} vertices" in message


# --------------------------------------------------------------------------------------------
# Files


def test_glb_with_vertex_colours_passes_the_khronos_validator(tmp_path: Path) -> None:
    spec = the_spec()
    displaced = displace_mesh(spec, subdivided_mesh("torus", 0))
    (path,) = write_mesh(tmp_path / "torus.glb", spec, displaced.mesh, displaced.values)
    report = validate(path)
    assert report["issues"]["numErrors"] == 0, report["issues"]["messages"]
    assert report["issues"]["numWarnings"] == 0, report["issues"]["messages"]
    document = pygltflib.GLTF2.load(str(path))
    primitive = document.meshes[0].primitives[0]
    assert primitive.attributes.COLOR_0 is not None
    assert document.accessors[primitive.attributes.POSITION].count == displaced.mesh.vertex_count
    assert document.accessors[primitive.indices].count == 3 * displaced.mesh.triangle_count
    blob = document.binary_blob()
    view = document.bufferViews[document.accessors[primitive.attributes.POSITION].bufferView]
    stored = np.frombuffer(blob[view.byteOffset : view.byteOffset + view.byteLength], np.float32)
    assert np.array_equal(stored.reshape(-1, 3), displaced.mesh.positions)


def _bilinear(image: np.ndarray, texcoords: np.ndarray, repeat: bool) -> np.ndarray:
    """Sample an (H, W, C) image at glTF texture coordinates (origin top left), GL style."""
    height, width = image.shape[:2]
    x = texcoords[:, 0] * width - 0.5
    y = texcoords[:, 1] * height - 0.5
    x0, y0 = np.floor(x).astype(int), np.floor(y).astype(int)
    fx, fy = (x - x0)[:, None], (y - y0)[:, None]

    def at(ix: np.ndarray, iy: np.ndarray) -> np.ndarray:
        if repeat:
            return image[np.mod(iy, height), np.mod(ix, width)]
        return image[np.clip(iy, 0, height - 1), np.clip(ix, 0, width - 1)]

    top = at(x0, y0) * (1 - fx) + at(x0 + 1, y0) * fx
    bottom = at(x0, y0 + 1) * (1 - fx) + at(x0 + 1, y0 + 1) * fx
    return top * (1 - fy) + bottom * fy


@pytest.mark.parametrize("periodic", [False, True])
def test_uv_maps_land_where_the_noise_is(periodic: bool) -> None:
    """The albedo texture sampled at each vertex's written texture coordinate is the colormap of
    the noise there (the marked check: sampling with v flipped instead is far off)."""
    spec = the_spec(mapping="uv", uv_scale=2.0 if periodic else 1.0)
    spec = replace(spec, view={"window": [0, 0, 2, 2], "periodic": periodic})
    mesh = subdivided_mesh("plane", 3)
    values = expected_values(spec, mesh)
    look = mesh_material(spec, mesh, values, texture_size=512, backend="cpu")
    assert look.albedo_map is not None and look.repeat is periodic
    albedo = look.albedo_map.astype(np.float64) / 255.0
    expected = apply_colormap(values[None, :], spec.colormap.resolved_stops())[0]
    error = np.abs(_bilinear(albedo, look.texcoords.astype(np.float64), periodic) - expected)
    flipped = look.texcoords.astype(np.float64) * [1, -1] + [0, 1]
    wrong = np.abs(_bilinear(albedo, flipped, periodic) - expected)
    # 512 px over the UV window, features of ~1/4 of it: bilinear error well under 3 %
    assert np.median(error) < 0.01 and np.percentile(error, 99) < 0.03
    assert np.median(wrong) > 5 * np.median(error) + 0.02


def test_gltf_and_obj_with_uv_maps(tmp_path: Path) -> None:
    spec = the_spec(mapping="uv")
    displaced = displace_mesh(spec, subdivided_mesh("plane", 1))
    (gltf_path,) = write_mesh(tmp_path / "plane.gltf", spec, displaced.mesh, displaced.values, 64)
    report = validate(gltf_path)
    assert report["issues"]["numErrors"] == 0 and report["issues"]["numWarnings"] == 0
    assert sum(1 for item in report["info"]["resources"] if item.get("image")) == 2
    files = write_mesh(tmp_path / "plane.obj", spec, displaced.mesh, displaced.values, 64)
    assert sorted(p.name for p in files) == [
        "plane.mtl",
        "plane.obj",
        "plane_albedo.png",
        "plane_metalness.png",
        "plane_roughness.png",
    ]
    back = load_obj(tmp_path / "plane.obj")
    # load_obj fits the mesh into the unit sphere: compare shapes up to that scale and shift
    ours = displaced.mesh.positions.astype(np.float64)
    scale = np.ptp(back.positions, axis=0).max() / np.ptp(ours, axis=0).max()
    centred = (ours - ours.mean(axis=0)) * scale
    assert np.abs(back.positions - back.positions.mean(axis=0) - centred).max() < 1e-5
    assert np.abs(back.uvs - displaced.mesh.uvs).max() < 1e-6
    assert "map_Kd plane_albedo.png" in (tmp_path / "plane.mtl").read_text()
    pixels, _ = read_image(tmp_path / "plane_albedo.png")
    assert pixels.shape == (64, 64, 3)


# --------------------------------------------------------------------------------------------
# The command


@pytest.fixture
def spec_file(tmp_path: Path) -> Path:
    path = tmp_path / "spec.json"
    path.write_text(json.dumps(SPEC))
    return path


def invoke(*args: str | os.PathLike[str]) -> Any:
    return CliRunner().invoke(app, [os.fspath(arg) for arg in args])


def test_displace_command_writes_a_valid_glb(spec_file: Path, tmp_path: Path) -> None:
    out = tmp_path / "out" / "torus.glb"
    result = invoke("displace", spec_file, "--mesh", "torus", "--subdivide", "0", "-o", out)
    assert result.exit_code == 0, result.output
    assert "A = 0.05 around midlevel 0.25" in result.stdout
    report = validate(out)
    assert report["issues"]["numErrors"] == 0
    override = tmp_path / "flat.glb"
    result = invoke("displace", spec_file, "--mesh", "plane", "--amplitude", "0", "-o", override)
    assert result.exit_code == 0, result.output
    document = pygltflib.GLTF2.load(str(override))
    accessor = document.accessors[document.meshes[0].primitives[0].attributes.POSITION]
    assert accessor.min[2] == accessor.max[2] == 0.0  # the flat plane, undisplaced


def _bad_obj(tmp_path: Path, name: str, text: str) -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


@pytest.mark.parametrize(
    ("args", "expected"),
    [
        (["--subdivide", "8"], "'--subdivide': 8 levels of sphere would make"),
        (["--subdivide", "13"], "'--subdivide': 13 is out of range; allowed: 0 to 12"),
        (["--amplitude", "2"], "'--amplitude': 2.0 is out of range; allowed: -1 to 1"),
        (["--amplitude", "nan"], "'--amplitude': nan is out of range; allowed: -1 to 1"),
        (["--mesh", "cube"], "cube: not a mesh; expected sphere, torus, plane or a .obj file"),
        (["--texture-size", "1"], "'--texture-size': 1 is out of range; allowed: 2 to 16384"),
    ],
)
def test_bad_options_are_one_line_and_write_nothing(
    spec_file: Path, tmp_path: Path, args: list[str], expected: str
) -> None:
    out = tmp_path / "out"
    result = invoke("displace", spec_file, *args, "-o", out / "mesh.glb")
    assert result.exit_code == 2, result.output
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and expected in lines[0], lines
    assert not out.exists()


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("v 0 0 0\nv 1 0 0\nf 1 2 3\n", "bad.obj:3: face index 3"),
        ("v 0 0 0\nv 1 0 0\nv 0 nan 0\nf 1 2 3\n", "bad.obj:3:"),
        ("f 1 2 3\n", "bad.obj:1:"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -9\n", "bad.obj:4:"),
    ],
)
def test_a_malformed_obj_is_one_line_exit_2_nothing_written(
    spec_file: Path, tmp_path: Path, text: str, expected: str
) -> None:
    mesh = _bad_obj(tmp_path, "bad.obj", text)
    out = tmp_path / "out"
    result = invoke("displace", spec_file, "--mesh", mesh, "-o", out / "mesh.obj")
    assert result.exit_code == 2, result.output
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and expected in lines[0], lines
    assert not out.exists()
