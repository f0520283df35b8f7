"""Geometry of the displaced material previews (pure numpy, no GL).

The preview draws ``material.displacement`` two ways (``shaders/material_displaced.glsl``):
by GPU tessellation, and per pixel by relief mapping on the undivided mesh. Relief mapping
measures heights from a local model of the base surface: at each pixel the sphere through
the surface point with its normal and the mesh's normal curvature there along the ray's
direction (the plane where it is 0). :func:`vertex_shape_tensors` estimates the curvature
per vertex as a tensor (the curvature along any tangent direction), :func:`vertex_curvatures`
its mean; :func:`relief_layer` gives the layer of heights the relief search walks through.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ..reference import unique_rows
from ..spec import Displacement

__all__ = ["RELIEF_SIGMAS", "relief_layer", "vertex_curvatures", "vertex_shape_tensors"]

RELIEF_SIGMAS = 4.0
"""Per-pixel displacement clamps ``n`` to this many standard deviations (the noise has unit
variance: beyond 4 sigma lie about 6e-5 of its values), which bounds the relief layer."""


def vertex_curvatures(
    positions: NDArray[np.floating], normals: NDArray[np.floating], indices: NDArray[np.integer]
) -> NDArray[np.float32]:
    """Mean normal curvature of a triangle mesh at each vertex, from its edges.

    For an edge from vertex ``i`` to ``j`` the normal curvature along it is estimated as
    ``<n_j - n_i, p_j - p_i> / |p_j - p_i|^2`` (exact on a sphere of radius ``R``: ``1 / R``;
    0 on a plane; negative where the surface is concave); each vertex averages its edges.

    Parameters
    ----------
    positions : ndarray of float, shape (V, 3)
        Object units.
    normals : ndarray of float, shape (V, 3)
        Unit normals.
    indices : ndarray of int, shape (T, 3)
        Triangles.

    Returns
    -------
    curvatures : ndarray of float32, shape (V,)
        Per object unit; 0 for a vertex on no edge of positive length.
    """
    points = np.asarray(positions, dtype=np.float64)
    unit = np.asarray(normals, dtype=np.float64)
    triangles = np.asarray(indices, dtype=np.int64).reshape(-1, 3)
    start, end, curvature, usable = _edge_curvatures(points, unit, triangles)
    total = np.zeros(len(points))
    count = np.zeros(len(points))
    for ends in (start, end):
        np.add.at(total, ends[usable], curvature[usable])
        np.add.at(count, ends[usable], 1.0)
    result = np.where(count > 0, total / np.maximum(count, 1.0), 0.0)
    return result.astype(np.float32)


def _edge_curvatures(
    points: NDArray[np.float64], unit: NDArray[np.float64], triangles: NDArray[np.int64]
) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.float64], NDArray[np.bool_]]:
    pairs = np.concatenate([triangles[:, [0, 1]], triangles[:, [1, 2]], triangles[:, [2, 0]]])
    edges = unique_rows(np.sort(pairs, axis=1))[0]
    start, end = edges[:, 0], edges[:, 1]
    offset = points[end] - points[start]
    length2 = np.einsum("ij,ij->i", offset, offset)
    usable = length2 > 1e-24
    curvature = np.zeros(len(edges))
    turn = np.einsum("ij,ij->i", unit[end] - unit[start], offset)
    curvature[usable] = turn[usable] / length2[usable]
    return start, end, curvature, usable


def vertex_shape_tensors(
    positions: NDArray[np.floating], normals: NDArray[np.floating], indices: NDArray[np.integer]
) -> NDArray[np.float32]:
    """The normal curvature of a mesh at each vertex as a symmetric tensor of the tangent plane.

    Each edge ``i``-``j`` gives the normal curvature ``<n_j - n_i, e> / |e|^2`` along its
    direction projected into vertex ``i``'s tangent plane, ``u``; the tensor ``S`` (3 x 3,
    in the tangent plane) is the least-squares fit of ``u^T S u`` to a vertex's edges, so the
    curvature along a unit tangent ``t`` is ``t^T S t`` (on a sphere of radius R: ``I / R``
    in the plane; on a cylinder ``1 / R`` across and 0 along). A vertex with fewer than
    three independent edge directions gets the isotropic mean (:func:`vertex_curvatures`).

    Parameters
    ----------
    positions : ndarray of float, shape (V, 3)
        Object units.
    normals : ndarray of float, shape (V, 3)
        Unit normals.
    indices : ndarray of int, shape (T, 3)
        Triangles.

    Returns
    -------
    tensors : ndarray of float32, shape (V, 6)
        ``S_xx, S_yy, S_zz, S_xy, S_xz, S_yz`` per object unit.
    """
    points = np.asarray(positions, dtype=np.float64)
    unit = np.asarray(normals, dtype=np.float64)
    triangles = np.asarray(indices, dtype=np.int64).reshape(-1, 3)
    start, end, curvature, usable = _edge_curvatures(points, unit, triangles)
    count = len(points)
    helper = np.where(np.abs(unit[:, 1:2]) < 0.9, [[0.0, 1.0, 0.0]], [[1.0, 0.0, 0.0]])
    first = np.cross(helper, unit)
    first /= np.maximum(np.linalg.norm(first, axis=1, keepdims=True), 1e-20)
    second = np.cross(unit, first)
    normal_matrix = np.zeros((count, 3, 3))
    right = np.zeros((count, 3))
    for vertex, other in ((start, end), (end, start)):
        v, o, k = vertex[usable], other[usable], curvature[usable]
        offset = points[o] - points[v]
        a = np.einsum("ij,ij->i", offset, first[v])
        b = np.einsum("ij,ij->i", offset, second[v])
        norm2 = a * a + b * b
        keep = norm2 > 1e-24
        v, k, a, b, norm2 = v[keep], k[keep], a[keep], b[keep], norm2[keep]
        row = np.stack([a * a, 2.0 * a * b, b * b], axis=1) / norm2[:, None]
        np.add.at(normal_matrix, v, row[:, :, None] * row[:, None, :])
        np.add.at(right, v, row * k[:, None])
    mean = vertex_curvatures(points, unit, triangles).astype(np.float64)
    coefficients = np.repeat(np.array([[1.0, 0.0, 1.0]]), count, axis=0) * mean[:, None]
    solvable = np.linalg.det(normal_matrix) > 1e-9
    if np.any(solvable):
        coefficients[solvable] = np.linalg.solve(
            normal_matrix[solvable], right[solvable][:, :, None]
        )[:, :, 0]
    c11, c12, c22 = coefficients[:, 0:1], coefficients[:, 1:2], coefficients[:, 2:3]
    tensor = (
        c11[:, :, None] * first[:, :, None] * first[:, None, :]
        + c12[:, :, None]
        * (first[:, :, None] * second[:, None, :] + second[:, :, None] * first[:, None, :])
        + c22[:, :, None] * second[:, :, None] * second[:, None, :]
    )
    packed = np.stack(
        [tensor[:, 0, 0], tensor[:, 1, 1], tensor[:, 2, 2], tensor[:, 0, 1], tensor[:, 0, 2],
         tensor[:, 1, 2]],
        axis=1,
    )  # fmt: skip
    return packed.astype(np.float32)


def relief_layer(displacement: Displacement) -> tuple[float, float]:
    """The heights a displaced surface spans, with ``n`` within :data:`RELIEF_SIGMAS`.

    Parameters
    ----------
    displacement : Displacement
        ``material.displacement`` (``amplitude`` A, ``midlevel`` m).

    Returns
    -------
    low, high : float
        ``A (n - m)`` at its least and greatest for ``|n| <= RELIEF_SIGMAS``, object units
        (``high`` is where the relief's shell is drawn).
    """
    amplitude = float(displacement.amplitude)
    midlevel = float(displacement.midlevel)
    ends = (amplitude * (-RELIEF_SIGMAS - midlevel), amplitude * (RELIEF_SIGMAS - midlevel))
    return min(ends), max(ends)
