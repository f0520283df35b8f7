"""Geometry of the displaced material previews (pure numpy, no GL).

The preview draws ``material.displacement`` two ways (``shaders/material_displaced.glsl``):
by GPU tessellation, and per pixel by relief mapping on the undivided mesh. Relief mapping
measures heights from a local model of the base surface: at each pixel the sphere through
the surface point with its normal and the mesh's curvature there (the plane where it is 0).
:func:`vertex_curvatures` estimates that curvature per vertex; :func:`relief_layer` gives
the layer of heights the relief search walks through.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ..spec import Displacement

__all__ = ["RELIEF_SIGMAS", "relief_layer", "vertex_curvatures"]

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
    pairs = np.concatenate([triangles[:, [0, 1]], triangles[:, [1, 2]], triangles[:, [2, 0]]])
    edges = np.unique(np.sort(pairs, axis=1), axis=0)
    start, end = edges[:, 0], edges[:, 1]
    offset = points[end] - points[start]
    length2 = np.einsum("ij,ij->i", offset, offset)
    usable = length2 > 1e-24
    curvature = np.zeros(len(edges))
    turn = np.einsum("ij,ij->i", unit[end] - unit[start], offset)
    curvature[usable] = turn[usable] / length2[usable]
    total = np.zeros(len(points))
    count = np.zeros(len(points))
    for ends in (start, end):
        np.add.at(total, ends[usable], curvature[usable])
        np.add.at(count, ends[usable], 1.0)
    result = np.where(count > 0, total / np.maximum(count, 1.0), 0.0)
    return result.astype(np.float32)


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
