"""Meshes: procedural sphere, torus, plane; the OBJ loader and its one-line errors."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from designer.material.meshes import (
    BUILTIN_MESHES,
    Mesh,
    MeshError,
    builtin_mesh,
    load_mesh,
    load_obj,
    plane,
    sphere,
    spherical_uv,
    torus,
)

DATA = Path(__file__).parent / "data"


def face_normals(mesh: Mesh) -> np.ndarray:
    p = mesh.positions.astype(np.float64)
    a, b, c = (p[mesh.indices[:, k]] for k in range(3))
    return np.cross(b - a, c - a)


@pytest.mark.parametrize("name", BUILTIN_MESHES)
def test_builtin_mesh_invariants(name: str) -> None:
    mesh = builtin_mesh(name)
    assert mesh.name == name
    assert mesh.positions.dtype == np.float32 and mesh.positions.shape[1] == 3
    assert mesh.indices.dtype == np.uint32 and mesh.indices.shape[1] == 3
    assert mesh.indices.max() < mesh.vertex_count
    radius = np.linalg.norm(mesh.positions, axis=1)
    assert radius.max() <= 1.0 + 1e-6  # fits the unit sphere
    assert np.allclose(np.linalg.norm(mesh.normals, axis=1), 1.0, atol=1e-5)
    assert mesh.uvs.min() >= 0.0 and mesh.uvs.max() <= 1.0
    # Triangles are counter-clockwise seen from outside: face normal agrees with vertex normals.
    faces = face_normals(mesh)
    area = np.linalg.norm(faces, axis=1)
    good = area > 1e-10
    vertex_normal = mesh.normals[mesh.indices[:, 0]].astype(np.float64)
    agreement = np.sum(faces[good] * vertex_normal[good], axis=1) / area[good]
    assert agreement.min() > 0.5
    # Tangents lie (nearly) in the tangent plane.
    for tangent in (mesh.dpdu, mesh.dpdv):
        length = np.linalg.norm(tangent, axis=1)
        ok = length > 1e-3
        cosine = np.abs(np.sum(tangent[ok] * mesh.normals[ok], axis=1)) / length[ok]
        assert cosine.max() < 0.05
    interleaved = mesh.interleaved()
    assert interleaved.shape == (mesh.vertex_count, 14)


def test_sphere_parametrisation() -> None:
    mesh = sphere(16, 8)
    assert np.allclose(mesh.normals, mesh.positions, atol=1e-6)
    assert np.allclose(np.linalg.norm(mesh.positions, axis=1), 1.0, atol=1e-6)
    assert mesh.uv_extent == pytest.approx((2 * math.pi, math.pi))
    # uv (0.5, 0.5) faces +z; spherical_uv inverts the parametrisation away from the seam.
    front = np.argmin(np.linalg.norm(mesh.uvs - 0.5, axis=1))
    assert mesh.positions[front] == pytest.approx([0, 0, 1], abs=1e-6)
    inner = (mesh.uvs[:, 0] > 0.01) & (mesh.uvs[:, 0] < 0.99)
    inner &= (mesh.uvs[:, 1] > 0.01) & (mesh.uvs[:, 1] < 0.99)
    assert np.allclose(spherical_uv(mesh.positions[inner]), mesh.uvs[inner], atol=1e-5)
    # Analytic tangents: |dP/du| = 2 pi cos(phi) along the equator.
    equator = np.abs(mesh.positions[:, 1]) < 1e-6
    assert np.allclose(np.linalg.norm(mesh.dpdu[equator], axis=1), 2 * math.pi, rtol=1e-5)


def test_torus_and_plane_geometry() -> None:
    ring = torus(0.7, 0.3, 32, 16)
    distance = np.hypot(ring.positions[:, 0], ring.positions[:, 2])
    tube = np.hypot(distance - 0.7, ring.positions[:, 1])
    assert np.allclose(tube, 0.3, atol=1e-6)
    assert ring.uv_extent == pytest.approx((2 * math.pi * 0.7, 2 * math.pi * 0.3))
    square = plane()
    assert np.all(square.positions[:, 2] == 0.0)
    assert np.all(square.normals == np.array([0, 0, 1], dtype=np.float32))
    assert np.allclose(square.dpdu, [2 / math.sqrt(2), 0, 0], atol=1e-6)
    with pytest.raises(ValueError, match="minor"):
        torus(0.5, 0.6)
    with pytest.raises(ValueError, match="segments"):
        sphere(2, 2)


def test_builtin_names() -> None:
    assert load_mesh("torus").name == "torus"
    with pytest.raises(ValueError, match="'cube' is not allowed"):
        builtin_mesh("cube")
    with pytest.raises(MeshError, match=r"^cube: not a mesh; expected sphere, torus, plane"):
        load_mesh("cube")


# --------------------------------------------------------------------------------------------
# OBJ files


def test_obj_quad_fan_uv_and_computed_normals() -> None:
    mesh = load_obj(DATA / "quad.obj")
    assert mesh.name == "quad.obj"
    assert mesh.triangle_count == 2  # one quad, fan-triangulated
    assert mesh.vertex_count == 4
    assert np.allclose(mesh.normals, [0, 0, 1])  # computed: the file has none
    assert np.abs(mesh.positions).max() == pytest.approx(1 / math.sqrt(2))  # fitted
    assert sorted(map(tuple, mesh.uvs.tolist())) == [(0, 0), (0, 1), (1, 0), (1, 1)]
    assert mesh.uv_extent == pytest.approx((math.sqrt(2), math.sqrt(2)))
    assert np.allclose(mesh.dpdu, [math.sqrt(2), 0, 0], atol=1e-6)


def test_obj_negative_indices_and_file_normals() -> None:
    mesh = load_obj(DATA / "octahedron.obj")
    assert mesh.triangle_count == 8
    assert mesh.vertex_count == 24  # each corner has its own face normal
    assert np.allclose(np.abs(mesh.normals), 1 / math.sqrt(3), atol=1e-5)
    faces = face_normals(mesh)
    assert np.all(np.sum(faces * mesh.normals[mesh.indices[:, 0]], axis=1) > 0)
    # No texture coordinates: spherical UVs, the sphere's extent.
    assert mesh.uv_extent == pytest.approx((2 * math.pi, math.pi))
    assert np.allclose(mesh.uvs, spherical_uv(mesh.positions), atol=1e-6)


def test_obj_polygon_and_relative_faces(tmp_path: Path) -> None:
    path = tmp_path / "hexagon.obj"
    corners = [(math.cos(k * math.pi / 3), math.sin(k * math.pi / 3), 0.0) for k in range(6)]
    lines = [f"v {x} {y} {z}" for x, y, z in corners]
    lines.append("f -6 -5 -4 -3 -2 -1")
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    mesh = load_obj(path)
    assert mesh.triangle_count == 4
    assert np.allclose(mesh.normals, [0, 0, 1])


OBJ_ERRORS = {
    "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 40\n": "face index 40 out of range (3 vertices)",
    "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -4\n": "face index -4 out of range (3 vertices)",
    "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n": (
        "face index 0 is not allowed (OBJ indices start at 1)"
    ),
    "v 0 0 0\nv 1 0 0\n\nf 1 2\n": "face has 2 vertices; need at least 3",
    "v 0 0\n": "vertex has 2 numbers; expected 3 to 7",
    "v 0 zero 0\n": "vertex: 'zero' is not a number",
    "v 0 nan 0\n": "vertex: 'nan' is not a finite number",
    "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/2 2/1 3/1\n": (
        "texture coordinate index 2 out of range (1 texture coordinates)"
    ),
    "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//3\n": (
        "normal index 3 out of range (1 normals)"
    ),
    "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/1/1/1 2 3\n": (
        "bad face vertex '1/1/1/1'; expected v, v/t, v//n or v/t/n"
    ),
    "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x\n": "face index 'x' is not an integer",
    "vn 0 1\n": "normal has 2 numbers; expected 3",
    "v 0 0 0\nbogus 1 2\n": "unknown statement 'bogus'",
}


@pytest.mark.parametrize(("text", "message"), list(OBJ_ERRORS.items()))
def test_obj_errors_name_file_and_line(
    text: str, message: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    Path("model.obj").write_text(text, encoding="utf-8")
    line = text.rstrip("\n").count("\n") + 1  # every case fails on its last line
    with pytest.raises(MeshError) as caught:
        load_obj("model.obj")
    assert str(caught.value) == f"model.obj:{line}: {message}"
    assert "\n" not in str(caught.value)


def test_obj_error_example_from_the_docs(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    lines = ["# ten vertices, then a face with a bad index on line 12"]
    lines += [f"v {k} {k % 3} {k % 5}" for k in range(10)]
    lines.append("f 1 2 40")
    Path("model.obj").write_text("\n".join(lines) + "\n", encoding="utf-8")
    with pytest.raises(MeshError) as caught:
        load_obj("model.obj")
    assert str(caught.value) == "model.obj:12: face index 40 out of range (10 vertices)"


@pytest.mark.parametrize(
    ("content", "message"),
    [
        (b"# only a comment\nv 0 0 0\n", "model.obj: no faces"),
        (
            b"v 1 1 1\nv 1 1 1\nv 1 1 1\nf 1 2 3\n",
            "model.obj: degenerate mesh (all vertices coincide)",
        ),
        (b"v 0 0 0 \xff\n", "model.obj: not UTF-8 text: byte 0xff at offset 8"),
    ],
)
def test_obj_whole_file_errors(
    content: bytes, message: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    Path("model.obj").write_bytes(content)
    with pytest.raises(MeshError) as caught:
        load_obj("model.obj")
    assert str(caught.value) == message


def test_obj_missing_file(tmp_path: Path) -> None:
    path = tmp_path / "none.obj"
    with pytest.raises(MeshError) as caught:
        load_mesh(path)
    assert str(caught.value) == f"{path}: cannot read file: No such file or directory"
