"""Displaced meshes: a mesh subdivided, moved along its normals by the noise, normals recomputed.

The seed report's future work ("GPU based displacement maps per pixel on a rough mesh"), on the
CPU side: a mesh point ``p`` with unit normal ``nu`` moves to

    p' = p + A (n(p) - midlevel) nu

(``material.displacement``; contract, *Displacement*), ``n`` the unit-variance noise evaluated in
the material's mapping exactly as the material preview evaluates it
(:func:`designer.material.preview.mapping_setup`, :func:`~designer.material.preview.noise_points`).

Subdivision (:func:`subdivided_mesh`):

- the built-in meshes are regenerated with ``2**levels`` times their default segments and rings
  (exact surfaces, analytic normals and UVs);
- an OBJ mesh is split ``levels`` times into four triangles per triangle (edge midpoints shared
  between neighbouring triangles: no cracks), positions, normals and UVs interpolated linearly.

Both give the same vertices in the same order for any amplitude (the displacement is the last
step), so ``A = 0`` returns the subdivided mesh itself. Normals are recomputed from the displaced
faces (area-weighted), accumulated over vertices that share a position, so UV seams (where a
position is duplicated with two UVs) shade without a line. With the ``"uv"`` mapping the two
copies of a seam vertex may move apart unless the noise repeats across the seam (a periodic
spec with a whole ``uv_scale``); the sphere's poles always part in that mapping (every copy of a
pole has its own ``u``). The 3D mappings evaluate the noise at the position (and normal), so
copies move together.

No GL is imported here (a GPU context is passed in: :mod:`designer.material.gpu_values`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from ..reference import unique_rows
from ..spec import NoiseSpec, spec_to_dict
from .meshes import BUILTIN_MESHES, Mesh, load_mesh, plane, recomputed_normals, sphere, torus
from .preview import MappingSetup, mapping_setup, noise_points

if TYPE_CHECKING:
    import moderngl

__all__ = [
    "DEFAULT_LEVELS",
    "MAX_DISPLACED_VERTICES",
    "DisplacedMesh",
    "MeshSize",
    "SubdivisionTooLarge",
    "displace_mesh",
    "displaced_size",
    "mesh_values",
    "recomputed_normals",
    "subdivided_mesh",
]

DEFAULT_LEVELS = 2
"""Subdivision levels of ``gabor-designer displace`` when ``--subdivide`` is not given."""

MAX_DISPLACED_VERTICES = 1 << 24
"""Most vertices a displaced mesh may have (16 777 216: 0.5 GiB of float32 vertex data as GLB)."""

MAX_LEVELS = 12
"""Most subdivision levels asked for at all (``4**12`` triangles per input triangle)."""

_BUILTIN_GRID = {"sphere": (96, 48), "torus": (128, 48), "plane": (8, 8)}
"""Default (segments, rings) of the built-in meshes (:mod:`designer.material.meshes`)."""

_BYTES_PER_VERTEX = 32  # position, normal (float32 x 3 each), uv (float32 x 2)
_BYTES_PER_TRIANGLE = 12  # three uint32 indices
_EVALUATE_BATCH = 1 << 15  # points per call of the noise (a progress step)


class SubdivisionTooLarge(ValueError):
    """A subdivision that would exceed :data:`MAX_DISPLACED_VERTICES`; ``str()`` says its size."""


@dataclass(frozen=True)
class MeshSize:
    """The size of a subdivided mesh, known before it is built.

    Attributes
    ----------
    vertices, triangles : int
    """

    vertices: int
    triangles: int

    @property
    def glb_bytes(self) -> int:
        """Bytes of its vertex and index data (positions, normals, uvs, uint32 indices)."""
        return self.vertices * _BYTES_PER_VERTEX + self.triangles * _BYTES_PER_TRIANGLE


def _grid_size(columns: int, rows: int) -> MeshSize:
    return MeshSize((columns + 1) * (rows + 1), 2 * columns * rows)


def _edge_count(indices: NDArray[np.uint32]) -> int:
    edges = np.sort(np.concatenate([indices[:, [0, 1]], indices[:, [1, 2]], indices[:, [2, 0]]]), 1)
    return len(unique_rows(edges.astype(np.int64))[0])


def displaced_size(base: Mesh | str, levels: int) -> MeshSize:
    """Vertices and triangles of :func:`subdivided_mesh` of ``base`` at ``levels``, exactly.

    Parameters
    ----------
    base : Mesh or str
        A built-in mesh name (``"sphere"``, ``"torus"``, ``"plane"``) or a loaded OBJ mesh.
    levels : int
        Subdivision levels, >= 0.

    Returns
    -------
    MeshSize
    """
    if isinstance(base, str):
        columns, rows = _BUILTIN_GRID[base]
        return _grid_size(columns << levels, rows << levels)
    vertices, triangles, edges = base.vertex_count, base.triangle_count, _edge_count(base.indices)
    for _ in range(levels):  # each level: a vertex per edge; 4 triangles; 2 + 3 edges
        vertices, edges, triangles = vertices + edges, 2 * edges + 3 * triangles, 4 * triangles
    return MeshSize(vertices, triangles)


def _check_size(name: str, size: MeshSize, levels: int) -> None:
    if size.vertices > MAX_DISPLACED_VERTICES:
        raise SubdivisionTooLarge(
            f"subdivide: {levels} levels of {name} would make {size.vertices:,} vertices and "
            f"{size.triangles:,} triangles (about {size.glb_bytes / 2**30:.1f} GiB of mesh data); "
            f"allowed: at most {MAX_DISPLACED_VERTICES:,} vertices"
        )


def _split_triangles(mesh: Mesh) -> Mesh:
    """One level of midpoint subdivision (4 triangles per triangle, shared edge midpoints)."""
    indices = mesh.indices.astype(np.int64)
    a, b, c = indices[:, 0], indices[:, 1], indices[:, 2]
    corners = np.concatenate([np.stack([a, b], 1), np.stack([b, c], 1), np.stack([c, a], 1)])
    edges, edge_of = unique_rows(np.sort(corners, axis=1))
    edge_of = edge_of.reshape(3, len(indices))
    base = mesh.vertex_count
    ab, bc, ca = (base + edge_of[k] for k in range(3))

    def extended(values: NDArray[np.float32]) -> NDArray[np.float32]:
        middle = 0.5 * (values[edges[:, 0]].astype(np.float64) + values[edges[:, 1]])
        return np.concatenate([values, middle.astype(np.float32)])

    normals = extended(mesh.normals).astype(np.float64)
    normals /= np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-20)
    triangles = np.concatenate(
        [np.stack(t, 1) for t in ((a, ab, ca), (ab, b, bc), (ca, bc, c), (ab, bc, ca))]
    )
    return Mesh(
        name=mesh.name,
        positions=extended(mesh.positions),
        normals=normals.astype(np.float32),
        uvs=extended(mesh.uvs),
        dpdu=extended(mesh.dpdu),
        dpdv=extended(mesh.dpdv),
        indices=triangles.astype(np.uint32),
        uv_extent=mesh.uv_extent,
    )


def subdivided_mesh(mesh: str, levels: int = DEFAULT_LEVELS) -> Mesh:
    """The mesh to displace: a built-in regenerated finer, or an OBJ split ``levels`` times.

    Parameters
    ----------
    mesh : str
        ``"sphere"``, ``"torus"``, ``"plane"`` or a path to a ``.obj`` file.
    levels : int
        Subdivision levels, 0 to :data:`MAX_LEVELS`: built-ins get ``2**levels`` times their
        default segments and rings, OBJ triangles are split into ``4**levels``.

    Returns
    -------
    Mesh

    Raises
    ------
    ValueError
        For ``levels`` outside 0 to :data:`MAX_LEVELS`.
    SubdivisionTooLarge
        When the result would have more than :data:`MAX_DISPLACED_VERTICES` vertices (checked
        before anything is built; the message gives the size it would take).
    MeshError
        For an OBJ file that cannot be read.
    """
    if not 0 <= levels <= MAX_LEVELS:
        raise ValueError(f"subdivide: {levels} is out of range; allowed: 0 to {MAX_LEVELS}")
    if mesh in BUILTIN_MESHES:
        _check_size(mesh, displaced_size(mesh, levels), levels)
        columns, rows = _BUILTIN_GRID[mesh]
        columns, rows = columns << levels, rows << levels
        makers: dict[str, Callable[[], Mesh]] = {
            "sphere": lambda: sphere(columns, rows),
            "torus": lambda: torus(segments=columns, rings=rows),
            "plane": lambda: plane(subdivisions=columns),
        }
        return makers[mesh]()
    base = load_mesh(mesh)
    _check_size(base.name, displaced_size(base, levels), levels)
    for _ in range(levels):
        base = _split_triangles(base)
    return base


def mesh_values(
    spec: NoiseSpec,
    mesh: Mesh,
    on_progress: Callable[[int], None] | None = None,
    ctx: moderngl.Context | None = None,
) -> NDArray[np.float32]:
    """The noise ``n`` at every vertex, in the material's mapping (numpy reference or GPU).

    Parameters
    ----------
    spec : NoiseSpec
        Its ``material.mapping`` (``"uv"``, ``"surface"``, ``"solid"``) places the noise.
    mesh : Mesh
    on_progress : callable, optional
        Called with the number of vertices done after each batch.
    ctx : moderngl.Context, optional
        Evaluate on the GPU in this OpenGL 4.3 context (:func:`designer.material.gpu_values.
        gpu_evaluate`, the exported GLSL's cell form: the reference's impulses, float32
        arithmetic); default the numpy reference.

    Returns
    -------
    values : ndarray of float32, shape (V,)
        ``n`` (unit variance; a phasor output's ``profile(arg Z)``), as
        :func:`designer.material.preview.reference_values` gives it.
    """
    from ..reference import evaluate_points

    setup = mapping_setup(spec, mesh, spec.material.mapping)
    if ctx is not None:
        return _gpu_mesh_values(ctx, setup, mesh, on_progress)
    values = np.empty(mesh.vertex_count, dtype=np.float32)
    for start in range(0, mesh.vertex_count, _EVALUATE_BATCH):
        stop = min(start + _EVALUATE_BATCH, mesh.vertex_count)
        points = noise_points(setup, mesh.positions[start:stop], mesh.uvs[start:stop])
        normals = mesh.normals[start:stop] if setup.params.surface else None
        values[start:stop] = evaluate_points(setup.params, points, normals)
        if on_progress is not None:
            on_progress(stop)
    return values


def _gpu_mesh_values(
    ctx: moderngl.Context,
    setup: MappingSetup,
    mesh: Mesh,
    on_progress: Callable[[int], None] | None,
) -> NDArray[np.float32]:
    """:func:`mesh_values` on the GPU: the mapping's noise spec exported and run per vertex."""
    from ..params import noise_params
    from ..spec import replace
    from .gpu_values import gpu_evaluate

    evaluated = setup.spec
    if noise_params(evaluated).periodic != setup.params.periodic:  # 3D mapping of a tile
        view = {**spec_to_dict(evaluated)["view"], "periodic": setup.params.periodic}
        evaluated = replace(evaluated, view=view)
    values = np.empty(mesh.vertex_count, dtype=np.float32)
    batch = 8 * _EVALUATE_BATCH
    for start in range(0, mesh.vertex_count, batch):
        stop = min(start + batch, mesh.vertex_count)
        points = noise_points(setup, mesh.positions[start:stop], mesh.uvs[start:stop])
        normals = mesh.normals[start:stop] if setup.params.surface else None
        values[start:stop] = gpu_evaluate(ctx, evaluated, points, normals)[:, 0]
        if on_progress is not None:
            on_progress(stop)
    return values


@dataclass(frozen=True, eq=False)
class DisplacedMesh:
    """A displaced mesh and what it was made from.

    Attributes
    ----------
    mesh : Mesh
        Displaced positions, recomputed normals, the subdivided mesh's UVs and triangles
        (tangents: the undisplaced ones, projected onto the new tangent planes).
    source : Mesh
        The subdivided mesh before displacement.
    values : ndarray of float32, shape (V,)
        ``n`` at each source vertex.
    amplitude, midlevel : float
        The displacement applied.
    """

    mesh: Mesh
    source: Mesh
    values: NDArray[np.float32]
    amplitude: float
    midlevel: float


def displace_mesh(
    spec: NoiseSpec,
    source: Mesh,
    amplitude: float | None = None,
    on_progress: Callable[[int], None] | None = None,
    ctx: moderngl.Context | None = None,
) -> DisplacedMesh:
    """Move every vertex along its normal by ``A (n - midlevel)`` and recompute the normals.

    Parameters
    ----------
    spec : NoiseSpec
        The noise, its mapping and ``material.displacement``.
    source : Mesh
        The (subdivided) mesh; its normals are the directions ``nu``.
    amplitude : float, optional
        ``A`` in object units per sigma; default ``spec.material.displacement.amplitude``.
    on_progress : callable, optional
        As for :func:`mesh_values`.
    ctx : moderngl.Context, optional
        As for :func:`mesh_values`: evaluate the noise on the GPU.

    Returns
    -------
    DisplacedMesh
        ``positions = p + A (n - midlevel) nu`` computed in float64, stored as float32.
    """
    displacement = spec.material.displacement
    gain = displacement.amplitude if amplitude is None else float(amplitude)
    if not math.isfinite(gain):
        raise ValueError(f"amplitude: {gain} is not finite")
    values = mesh_values(spec, source, on_progress, ctx)
    offset = gain * (values.astype(np.float64) - displacement.midlevel)
    moved = source.positions.astype(np.float64) + offset[:, None] * source.normals
    positions = moved.astype(np.float32)
    normals = recomputed_normals(positions, source.indices) if gain != 0.0 else source.normals
    normal64 = normals.astype(np.float64)

    def tangent(vectors: NDArray[np.float32]) -> NDArray[np.float32]:
        v = vectors.astype(np.float64)
        return (v - np.sum(v * normal64, axis=1, keepdims=True) * normal64).astype(np.float32)

    mesh = Mesh(
        name=source.name,
        positions=positions,
        normals=normals,
        uvs=source.uvs,
        dpdu=tangent(source.dpdu),
        dpdv=tangent(source.dpdv),
        indices=source.indices,
        uv_extent=source.uv_extent,
    )
    return DisplacedMesh(mesh, source, values, gain, float(displacement.midlevel))
