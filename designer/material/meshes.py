"""Triangle meshes for the material preview: procedural sphere, torus, plane, and OBJ files.

Every mesh is in *object units* and fits the unit sphere (radius 1 around the origin), the
size the preview's noise mapping assumes (see :class:`designer.spec.Material`). The world is
y-up; the default camera looks at the origin from +z.

A mesh carries per-vertex positions, unit normals, texture coordinates and the tangent
vectors ``dP/du`` and ``dP/dv`` (object units per UV unit) that the ``"uv"`` mapping needs
for bump mapping, plus its *UV extent*: the object length of one UV unit along u and v, so
that UV-mapped noise gets about the feature size of solid noise (``(2 pi, pi)`` on the unit
sphere).

OBJ files (:func:`load_obj`) may use ``v``, ``vt``, ``vn`` and ``f`` with triangles or larger
polygons (fan-triangulated), ``v/t``, ``v//n`` and ``v/t/n`` corners and negative (relative)
indices. Texture coordinates are used when every face corner has one, else spherical UVs
are computed (with a seam at the back, -z); normals likewise, else smooth area-weighted
normals are computed. The mesh is then centred on its bounding box and scaled to fit the
unit sphere. Malformed files raise :class:`MeshError` with one line naming the file, the line
and the problem, e.g. ``model.obj:12: face index 40 out of range (30 vertices)``.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "BUILTIN_MESHES",
    "Mesh",
    "MeshError",
    "area_weighted_normals",
    "builtin_mesh",
    "load_mesh",
    "load_obj",
    "plane",
    "recomputed_normals",
    "sphere",
    "spherical_uv",
    "torus",
]

BUILTIN_MESHES = ("sphere", "torus", "plane")
"""Names accepted by :func:`builtin_mesh` (and ``--mesh``)."""

_IGNORED_STATEMENTS = frozenset(
    {
        "o", "g", "s", "usemtl", "mtllib", "l", "p", "vp", "cstype", "deg", "bmat", "step",
        "curv", "curv2", "surf", "parm", "trim", "hole", "scrv", "sp", "end", "con", "mg",
        "bevel", "c_interp", "d_interp", "lod", "shadow_obj", "trace_obj", "ctech", "stech",
    }
)  # fmt: skip


class MeshError(ValueError):
    """A mesh file that cannot be read; ``str()`` is one line ``file:line: problem``."""


@dataclass(frozen=True, eq=False)
class Mesh:
    """An indexed triangle mesh in object units.

    Attributes
    ----------
    name : str
        ``"sphere"``, ``"torus"``, ``"plane"`` or the OBJ file's name.
    positions : ndarray of float32, shape (V, 3)
        Object units, within the unit sphere.
    normals : ndarray of float32, shape (V, 3)
        Unit normals.
    uvs : ndarray of float32, shape (V, 2)
        Texture coordinates.
    dpdu, dpdv : ndarray of float32, shape (V, 3)
        Tangents ``dP/du``, ``dP/dv``, object units per UV unit (zero where undefined).
    indices : ndarray of uint32, shape (T, 3)
        Counter-clockwise triangles (seen from outside).
    uv_extent : (float, float)
        Object units spanned by one UV unit along u and along v.
    """

    name: str
    positions: NDArray[np.float32]
    normals: NDArray[np.float32]
    uvs: NDArray[np.float32]
    dpdu: NDArray[np.float32]
    dpdv: NDArray[np.float32]
    indices: NDArray[np.uint32]
    uv_extent: tuple[float, float]

    @property
    def vertex_count(self) -> int:
        """Number of vertices V."""
        return len(self.positions)

    @property
    def triangle_count(self) -> int:
        """Number of triangles T."""
        return len(self.indices)

    def interleaved(self) -> NDArray[np.float32]:
        """Vertex data for a GL buffer, shape (V, 14): position, normal, uv, dpdu, dpdv.

        Returns
        -------
        ndarray of float32, shape (V, 14)
        """
        return np.ascontiguousarray(
            np.hstack([self.positions, self.normals, self.uvs, self.dpdu, self.dpdv]),
            dtype=np.float32,
        )


# --------------------------------------------------------------------------------------------
# Geometry helpers


def _normalise_rows(
    vectors: NDArray[np.float64], fallback: NDArray[np.float64]
) -> NDArray[np.float64]:
    length = np.linalg.norm(vectors, axis=1, keepdims=True)
    safe = np.where(length > 1e-20, length, 1.0)
    return np.where(length > 1e-20, vectors / safe, fallback)


def area_weighted_normals(
    positions: NDArray[np.float64], triangles: NDArray[np.int64]
) -> NDArray[np.float64]:
    """Area-weighted vertex normals of a triangle mesh.

    Parameters
    ----------
    positions : ndarray of float64, shape (V, 3)
    triangles : ndarray of int64, shape (T, 3)
        Counter-clockwise vertex indices.

    Returns
    -------
    normals : ndarray of float64, shape (V, 3)
        Unit normals: the sum of the faces' cross products (twice their areas) at each vertex,
        normalised; +z where a vertex has no non-degenerate triangle.
    """
    a, b, c = (positions[triangles[:, k]] for k in range(3))
    face = np.cross(b - a, c - a)  # length = 2 * area: area weighting
    accumulated = np.zeros_like(positions)
    for k in range(3):
        np.add.at(accumulated, triangles[:, k], face)
    return _normalise_rows(accumulated, np.array([0.0, 0.0, 1.0]))


def recomputed_normals(
    positions: NDArray[np.float32], indices: NDArray[np.uint32]
) -> NDArray[np.float32]:
    """Area-weighted vertex normals of a triangle mesh, shared by vertices at one position.

    Parameters
    ----------
    positions : ndarray of float32, shape (V, 3)
    indices : ndarray of uint32, shape (T, 3)
        Counter-clockwise triangles.

    Returns
    -------
    normals : ndarray of float32, shape (V, 3)
        Unit normals; vertices with the same position (a UV seam's copies) get the same one;
        +z where no triangle with area touches a vertex.
    """
    unique, welded = np.unique(positions, axis=0, return_inverse=True)
    welded = welded.ravel()
    shared = area_weighted_normals(unique.astype(np.float64), welded[indices.astype(np.int64)])
    return shared[welded].astype(np.float32)


def _tangents(
    positions: NDArray[np.float64], uvs: NDArray[np.float64], triangles: NDArray[np.int64]
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Per-vertex ``dP/du`` and ``dP/dv``: area-weighted average of the triangles' Jacobians."""
    p0, p1, p2 = (positions[triangles[:, k]] for k in range(3))
    t0, t1, t2 = (uvs[triangles[:, k]] for k in range(3))
    e1, e2 = p1 - p0, p2 - p0
    d1, d2 = t1 - t0, t2 - t0
    det = d1[:, 0] * d2[:, 1] - d2[:, 0] * d1[:, 1]
    valid = np.abs(det) > 1e-12
    inverse = np.where(valid, 1.0 / np.where(valid, det, 1.0), 0.0)[:, None]
    dpdu = (e1 * d2[:, 1:2] - e2 * d1[:, 1:2]) * inverse
    dpdv = (e2 * d1[:, 0:1] - e1 * d2[:, 0:1]) * inverse
    area = 0.5 * np.linalg.norm(np.cross(e1, e2), axis=1)[:, None] * valid[:, None]
    sum_u = np.zeros_like(positions)
    sum_v = np.zeros_like(positions)
    weight = np.zeros((len(positions), 1))
    for k in range(3):
        np.add.at(sum_u, triangles[:, k], dpdu * area)
        np.add.at(sum_v, triangles[:, k], dpdv * area)
        np.add.at(weight, triangles[:, k], area)
    safe = np.where(weight > 0, weight, 1.0)
    return sum_u / safe, sum_v / safe


def spherical_uv(positions: ArrayLike) -> NDArray[np.float64]:
    """Spherical texture coordinates of points around the origin (y up).

    Parameters
    ----------
    positions : ndarray of float, shape (V, 3)

    Returns
    -------
    uv : ndarray of float64, shape (V, 2)
        ``u = 0.5 + atan2(x, z) / (2 pi)`` (longitude; 0.5 faces +z, the seam is at -z),
        ``v = 0.5 + asin(y / |p|) / pi`` (latitude, 0 at the south pole). The same
        parametrisation as :func:`sphere`.
    """
    p = np.asarray(positions, dtype=np.float64)
    radius = np.maximum(np.linalg.norm(p, axis=1), 1e-30)
    u = 0.5 + np.arctan2(p[:, 0], p[:, 2]) / (2.0 * math.pi)
    v = 0.5 + np.arcsin(np.clip(p[:, 1] / radius, -1.0, 1.0)) / math.pi
    return np.stack([u, v], axis=1)


def _make_mesh(
    name: str,
    positions: NDArray[np.float64],
    normals: NDArray[np.float64],
    uvs: NDArray[np.float64],
    triangles: NDArray[np.int64],
    uv_extent: tuple[float, float],
) -> Mesh:
    dpdu, dpdv = _tangents(positions, uvs, triangles)
    unit_normals = _normalise_rows(normals, np.array([0.0, 0.0, 1.0]))
    # Averaged secants tilt out of the tangent plane on curved meshes: project them back.
    dpdu -= np.sum(dpdu * unit_normals, axis=1, keepdims=True) * unit_normals
    dpdv -= np.sum(dpdv * unit_normals, axis=1, keepdims=True) * unit_normals
    f32 = np.float32
    return Mesh(
        name=name,
        positions=positions.astype(f32),
        normals=unit_normals.astype(f32),
        uvs=uvs.astype(f32),
        dpdu=dpdu.astype(f32),
        dpdv=dpdv.astype(f32),
        indices=triangles.astype(np.uint32),
        uv_extent=(float(uv_extent[0]), float(uv_extent[1])),
    )


def _grid_triangles(columns: int, rows: int) -> NDArray[np.int64]:
    """Triangles of a (rows + 1) x (columns + 1) vertex grid, row-major, CCW for +u x +v."""
    i, j = np.meshgrid(np.arange(columns), np.arange(rows), indexing="xy")
    a = (j * (columns + 1) + i).ravel()
    b, c, d = a + 1, a + columns + 1, a + columns + 2
    return np.concatenate([np.stack([a, b, d], 1), np.stack([a, d, c], 1)]).astype(np.int64)


# --------------------------------------------------------------------------------------------
# Procedural meshes


def sphere(segments: int = 96, rings: int = 48) -> Mesh:
    """The unit sphere, with :func:`spherical_uv` texture coordinates.

    Parameters
    ----------
    segments, rings : int
        Subdivisions in longitude (>= 3) and latitude (>= 2).

    Returns
    -------
    mesh : Mesh
        ``p = (cos phi sin lam, sin phi, cos phi cos lam)``, ``lam = 2 pi (u - 0.5)``,
        ``phi = pi (v - 0.5)``; UV extent ``(2 pi, pi)``; the seam column is duplicated.
    """
    if segments < 3 or rings < 2:
        raise ValueError(f"segments, rings: {segments}, {rings}; need >= 3 and >= 2")
    u, v = np.meshgrid(np.linspace(0, 1, segments + 1), np.linspace(0, 1, rings + 1))
    lam, phi = 2 * math.pi * (u.ravel() - 0.5), math.pi * (v.ravel() - 0.5)
    positions = np.stack([np.cos(phi) * np.sin(lam), np.sin(phi), np.cos(phi) * np.cos(lam)], 1)
    uvs = np.stack([u.ravel(), v.ravel()], 1)
    mesh = _make_mesh(
        "sphere", positions, positions.copy(), uvs, _grid_triangles(segments, rings),
        (2 * math.pi, math.pi),
    )  # fmt: skip
    # Analytic tangents (the averaged ones are poor next to the poles).
    dpdu = (
        2 * math.pi * np.stack([np.cos(phi) * np.cos(lam), 0 * phi, -np.cos(phi) * np.sin(lam)], 1)
    )
    dpdv = math.pi * np.stack(
        [-np.sin(phi) * np.sin(lam), np.cos(phi), -np.sin(phi) * np.cos(lam)], 1
    )
    return _replace_tangents(mesh, dpdu, dpdv)


def _replace_tangents(mesh: Mesh, dpdu: NDArray[np.float64], dpdv: NDArray[np.float64]) -> Mesh:
    return Mesh(
        name=mesh.name,
        positions=mesh.positions,
        normals=mesh.normals,
        uvs=mesh.uvs,
        dpdu=dpdu.astype(np.float32),
        dpdv=dpdv.astype(np.float32),
        indices=mesh.indices,
        uv_extent=mesh.uv_extent,
    )


def torus(major: float = 0.7, minor: float = 0.3, segments: int = 128, rings: int = 48) -> Mesh:
    """A torus around the y axis (``major + minor <= 1`` keeps it in the unit sphere).

    Parameters
    ----------
    major, minor : float
        Radii of the centre circle and of the tube, object units.
    segments, rings : int
        Subdivisions around the y axis and around the tube.

    Returns
    -------
    mesh : Mesh
        u runs around the y axis (from +z), v around the tube (from the outside equator);
        UV extent ``(2 pi major, 2 pi minor)``.
    """
    if not 0 < minor < major or major + minor > 1.0 + 1e-9:
        raise ValueError(f"major, minor: {major}, {minor}; need 0 < minor < major, sum <= 1")
    u, v = np.meshgrid(np.linspace(0, 1, segments + 1), np.linspace(0, 1, rings + 1))
    lam, psi = 2 * math.pi * u.ravel(), 2 * math.pi * v.ravel()
    ring = major + minor * np.cos(psi)
    positions = np.stack([ring * np.sin(lam), minor * np.sin(psi), ring * np.cos(lam)], 1)
    normals = np.stack([np.cos(psi) * np.sin(lam), np.sin(psi), np.cos(psi) * np.cos(lam)], 1)
    uvs = np.stack([u.ravel(), v.ravel()], 1)
    mesh = _make_mesh(
        "torus", positions, normals, uvs, _grid_triangles(segments, rings),
        (2 * math.pi * major, 2 * math.pi * minor),
    )  # fmt: skip
    dpdu = 2 * math.pi * np.stack([ring * np.cos(lam), 0 * lam, -ring * np.sin(lam)], 1)
    dpdv = (
        2
        * math.pi
        * minor
        * np.stack([-np.sin(psi) * np.sin(lam), np.cos(psi), -np.sin(psi) * np.cos(lam)], 1)
    )
    return _replace_tangents(mesh, dpdu, dpdv)


def plane(half_size: float = 0.7071067811865476, subdivisions: int = 8) -> Mesh:
    """A square in the plane z = 0 facing +z (the designer's 2D slice, seen from the camera).

    Parameters
    ----------
    half_size : float
        Half the side, object units (default ``1 / sqrt(2)``: the corners touch the unit
        sphere).
    subdivisions : int
        Quads per side.

    Returns
    -------
    mesh : Mesh
        ``uv = (x, y) / (2 half_size) + 0.5``; UV extent ``(2 half_size, 2 half_size)``.
    """
    u, v = np.meshgrid(np.linspace(0, 1, subdivisions + 1), np.linspace(0, 1, subdivisions + 1))
    x, y = (2 * u.ravel() - 1) * half_size, (2 * v.ravel() - 1) * half_size
    positions = np.stack([x, y, np.zeros_like(x)], 1)
    normals = np.tile([0.0, 0.0, 1.0], (len(x), 1))
    uvs = np.stack([u.ravel(), v.ravel()], 1)
    side = 2 * half_size
    return _make_mesh(
        "plane", positions, normals, uvs, _grid_triangles(subdivisions, subdivisions),
        (side, side),
    )  # fmt: skip


def builtin_mesh(name: str) -> Mesh:
    """One of :data:`BUILTIN_MESHES` with its default subdivision.

    Raises
    ------
    ValueError
        For an unknown name.
    """
    makers: dict[str, Callable[[], Mesh]] = {"sphere": sphere, "torus": torus, "plane": plane}
    if name not in makers:
        raise ValueError(f"mesh: {name!r} is not allowed; expected {', '.join(BUILTIN_MESHES)}")
    return makers[name]()


def load_mesh(name_or_path: str | os.PathLike[str]) -> Mesh:
    """A built-in mesh by name, else an OBJ file.

    Parameters
    ----------
    name_or_path : str or path-like
        ``"sphere"``, ``"torus"``, ``"plane"`` or a path ending in ``.obj``.

    Returns
    -------
    Mesh

    Raises
    ------
    MeshError
        For a malformed or unreadable OBJ file, or a name that is neither.
    """
    text = os.fspath(name_or_path)
    if text in BUILTIN_MESHES:
        return builtin_mesh(text)
    if not text.lower().endswith(".obj"):
        raise MeshError(f"{text}: not a mesh; expected {', '.join(BUILTIN_MESHES)} or a .obj file")
    return load_obj(text)


# --------------------------------------------------------------------------------------------
# OBJ


class _ObjProblem(Exception):
    pass


_LARGEST_COORDINATE = float(np.finfo(np.float32).max)
"""Largest magnitude of an OBJ number: the mesh is float32 (about 3.4e38)."""


def _floats(fields: list[str], least: int, most: int, what: str) -> list[float]:
    if not least <= len(fields) <= most:
        expected = str(least) if least == most else f"{least} to {most}"
        raise _ObjProblem(f"{what} has {len(fields)} numbers; expected {expected}")
    values: list[float] = []
    for field in fields:
        try:
            value = float(field)
        except ValueError:
            raise _ObjProblem(f"{what}: {field!r} is not a number") from None
        if not math.isfinite(value):
            raise _ObjProblem(f"{what}: {field!r} is not a finite number")
        if abs(value) > _LARGEST_COORDINATE:
            raise _ObjProblem(
                f"{what}: {field!r} is out of range; allowed: -{_LARGEST_COORDINATE:.7g} to "
                f"{_LARGEST_COORDINATE:.7g} (float32)"
            )
        values.append(value)
    return values


_INDEX_NAMES = (
    ("face index", "vertices"),
    ("texture coordinate index", "texture coordinates"),
    ("normal index", "normals"),
)


def _resolve(field: str, kind: int, count: int) -> int:
    """0-based index of one OBJ index field (1-based, or negative = relative to the end)."""
    what, plural = _INDEX_NAMES[kind]
    try:
        index = int(field)
    except ValueError:
        raise _ObjProblem(f"{what} {field!r} is not an integer") from None
    if index == 0:
        raise _ObjProblem(f"{what} 0 is not allowed (OBJ indices start at 1)")
    resolved = index - 1 if index > 0 else count + index
    if not 0 <= resolved < count:
        raise _ObjProblem(f"{what} {index} out of range ({count} {plural})")
    return resolved


def _corner(token: str, counts: tuple[int, int, int]) -> tuple[int, int, int]:
    parts = token.split("/")
    if len(parts) > 3 or parts[0] == "":
        raise _ObjProblem(f"bad face vertex {token!r}; expected v, v/t, v//n or v/t/n")
    vertex = _resolve(parts[0], 0, counts[0])
    texture = _resolve(parts[1], 1, counts[1]) if len(parts) > 1 and parts[1] else -1
    normal = _resolve(parts[2], 2, counts[2]) if len(parts) > 2 and parts[2] else -1
    if len(parts) == 3 and not parts[2]:
        raise _ObjProblem(f"bad face vertex {token!r}; expected v, v/t, v//n or v/t/n")
    return vertex, texture, normal


def load_obj(path: str | os.PathLike[str]) -> Mesh:
    """Read a Wavefront OBJ file (see the module docstring for what is supported).

    Parameters
    ----------
    path : str or path-like
        The file; error messages name it as given.

    Returns
    -------
    mesh : Mesh
        Centred on its bounding box and scaled to fit the unit sphere.

    Raises
    ------
    MeshError
        One line: ``{path}:{line}: {problem}`` (or ``{path}: {problem}`` for the whole file),
        e.g. ``model.obj:12: face index 40 out of range (30 vertices)``.
    """
    source = os.fspath(path)
    try:
        data = Path(path).read_bytes()
    except OSError as error:
        raise MeshError(f"{source}: cannot read file: {error.strerror or error}") from error
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as error:
        raise MeshError(
            f"{source}: not UTF-8 text: byte 0x{data[error.start]:02x} at offset {error.start}"
        ) from error
    vertices: list[list[float]] = []
    textures: list[list[float]] = []
    normals: list[list[float]] = []
    corners: list[tuple[int, int, int]] = []
    faces: list[tuple[int, int]] = []  # (first corner, corner count)
    line_number = 0
    try:
        for line_number, raw_line in enumerate(text.splitlines(), start=1):  # noqa: B007
            line = raw_line.split("#", 1)[0].strip()
            if not line:
                continue
            keyword, *fields = line.split()
            if keyword == "v":
                # x y z, then an optional w or r g b [a] (vertex colours); only xyz is used
                vertices.append(_floats(fields, 3, 7, "vertex")[:3])
            elif keyword == "vt":
                values = _floats(fields, 1, 3, "texture coordinate")
                textures.append([*values, 0.0][:2])
            elif keyword == "vn":
                normals.append(_floats(fields, 3, 3, "normal"))
            elif keyword == "f":
                if len(fields) < 3:
                    raise _ObjProblem(
                        f"face has {len(fields)} {'vertex' if len(fields) == 1 else 'vertices'}; "
                        "need at least 3"
                    )
                counts = (len(vertices), len(textures), len(normals))
                face = [_corner(token, counts) for token in fields]
                faces.append((len(corners), len(face)))
                corners.extend(face)
            elif keyword not in _IGNORED_STATEMENTS:
                raise _ObjProblem(f"unknown statement {keyword!r}")
    except _ObjProblem as problem:
        raise MeshError(f"{source}:{line_number}: {problem}") from None
    if not faces:
        raise MeshError(f"{source}: no faces")
    return _build_obj_mesh(source, vertices, textures, normals, corners, faces)


def _build_obj_mesh(
    source: str,
    vertices: list[list[float]],
    textures: list[list[float]],
    normals: list[list[float]],
    corners: list[tuple[int, int, int]],
    faces: list[tuple[int, int]],
) -> Mesh:
    corner_array = np.asarray(corners, dtype=np.int64).reshape(-1, 3)
    has_uv = bool(np.all(corner_array[:, 1] >= 0))
    has_normal = bool(np.all(corner_array[:, 2] >= 0))
    if not has_uv:
        corner_array[:, 1] = -1
    if not has_normal:
        corner_array[:, 2] = -1
    # Fan triangulation, in corner indices.
    triangles_c: list[tuple[int, int, int]] = []
    for first, count in faces:
        triangles_c.extend((first, first + k, first + k + 1) for k in range(1, count - 1))
    unique, inverse = np.unique(corner_array, axis=0, return_inverse=True)
    triangles = inverse.reshape(-1)[np.asarray(triangles_c, dtype=np.int64)]
    positions = np.asarray(vertices, dtype=np.float64)[unique[:, 0]]
    low, high = positions.min(axis=0), positions.max(axis=0)
    centre = 0.5 * (low + high)
    offsets = positions - centre
    largest = float(np.max(np.abs(offsets)))  # scaled first: no underflow for tiny meshes
    radius = largest * float(np.max(np.linalg.norm(offsets / largest, axis=1))) if largest else 0.0
    if not radius > 0:
        raise MeshError(f"{source}: degenerate mesh (all vertices coincide)")
    positions = (positions - centre) / radius
    if has_normal:
        vertex_normals = np.asarray(normals, dtype=np.float64)[unique[:, 2]]
    else:  # smooth normals shared by every corner of the same position
        shared = area_weighted_normals(
            (np.asarray(vertices, dtype=np.float64) - centre) / radius,
            np.asarray(corner_array[:, 0], dtype=np.int64)[np.asarray(triangles_c)],
        )
        vertex_normals = shared[unique[:, 0]]
    if has_uv:
        uvs = np.asarray(textures, dtype=np.float64)[unique[:, 1]]
        area_3d = (
            0.5
            * np.linalg.norm(
                np.cross(
                    positions[triangles[:, 1]] - positions[triangles[:, 0]],
                    positions[triangles[:, 2]] - positions[triangles[:, 0]],
                ),
                axis=1,
            ).sum()
        )
        d1 = uvs[triangles[:, 1]] - uvs[triangles[:, 0]]
        d2 = uvs[triangles[:, 2]] - uvs[triangles[:, 0]]
        area_uv = 0.5 * np.abs(d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]).sum()
        ratio = float(area_3d) / float(area_uv) if area_uv > 0 else 0.0
        extent = math.sqrt(ratio) if 0.0 < ratio < math.inf else 1.0
        uv_extent = (extent, extent)
    else:
        uvs = spherical_uv(positions)
        uv_extent = (2 * math.pi, math.pi)
    return _make_mesh(Path(source).name, positions, vertex_normals, uvs, triangles, uv_extent)
