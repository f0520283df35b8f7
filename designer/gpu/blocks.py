"""Byte layouts of the shader library's uniform blocks and pixel tables (no OpenGL needed).

Each function returns exactly the bytes a block declared in ``shaders/lib/*.glsl`` expects
(std140), built from :class:`designer.params.NoiseParams`, so the packing is testable
without a context.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..params import (
    CELLS_PER_RADIUS,
    MAX_POISSON_TABLE,
    NoiseParams,
    PixelFilter,
    split_axis,
    split_coordinates,
)
from ..prng import pcg

__all__ = [
    "MAX_REGIONS",
    "POISSON_BLOCK_BYTES",
    "POISSON_GUIDE",
    "REGIONS_BLOCK_BYTES",
    "axis_table",
    "filter_uniforms",
    "pixel_table",
    "poisson_block",
    "program_switches",
    "regions_block",
    "scalar_uniforms",
]


MAX_REGIONS = 16
"""Regions the ``GnRegions`` block holds (``GN_MAX_REGIONS``; the spec allows 1 to 16)."""

POISSON_GUIDE = 64
"""Entries of the Poisson guide table (``GN_POISSON_GUIDE`` in ``lib/poisson.glsl``)."""

POISSON_BLOCK_BYTES = 16 + 16 * MAX_POISSON_TABLE + 4 * POISSON_GUIDE
"""Size of the ``GnPoisson`` block, bytes."""

REGIONS_BLOCK_BYTES = 16 + 4 * MAX_REGIONS + 2 * 16 * MAX_REGIONS
"""Size of the ``GnRegions`` block, bytes."""

_POISSON_PADDING = 2.0  # > any unit draw


def poisson_block(params: NoiseParams) -> bytes:
    """The ``GnPoisson`` block (std140, :data:`POISSON_BLOCK_BYTES` bytes).

    Layout: ``ivec4 info`` (x = table size K), ``float cdf[GN_MAX_POISSON]`` with the std140
    array stride of 16 bytes, padded with 2.0, then ``ivec4 guide[POISSON_GUIDE / 4]`` with
    ``guide[m] = #{j : cdf[j] <= m / POISSON_GUIDE}`` (where the count search starts).

    Parameters
    ----------
    params : NoiseParams

    Returns
    -------
    data : bytes
    """
    table = params.poisson_cdf
    size = len(table)
    if not 1 <= size <= MAX_POISSON_TABLE:
        raise ValueError(f"poisson_cdf: {size} entries; allowed: 1 to {MAX_POISSON_TABLE}")
    info = np.array([size, 0, 0, 0], dtype=np.int32)
    cdf = np.zeros((MAX_POISSON_TABLE, 4), dtype=np.float32)
    cdf[:, 0] = _POISSON_PADDING
    cdf[:size, 0] = table
    levels = np.arange(POISSON_GUIDE, dtype=np.float32) / np.float32(POISSON_GUIDE)
    guide = np.searchsorted(table, levels, side="right").astype(np.int32)
    return info.tobytes() + cdf.tobytes() + guide.tobytes()


def regions_block(params: NoiseParams) -> bytes:
    """The ``GnRegions`` block (std140, :data:`REGIONS_BLOCK_BYTES` bytes).

    Layout: ``ivec4 info`` (x = region count), ``vec4 cumulative[4]`` (16 cumulative weights,
    4 per vec4, last used entry 2.0), ``vec4 frequency[16]`` = ``(Fc_min^2, Fc span^2,
    theta_min, theta span)`` with the angles in turns (radians / 2 pi), and
    ``vec4 direction[16]`` = ``(cos theta_min, sin theta_min, sin phi_min, sin phi span)``;
    frequencies in cycles per cell.

    Parameters
    ----------
    params : NoiseParams

    Returns
    -------
    data : bytes
    """
    table = params.regions
    count = len(table.cumulative)
    if not 1 <= count <= MAX_REGIONS:
        raise ValueError(f"regions: {count} regions; allowed: 1 to {MAX_REGIONS}")
    info = np.array([count, 0, 0, 0], dtype=np.int32)
    cumulative = np.full(MAX_REGIONS, 2.0, dtype=np.float32)
    cumulative[:count] = table.cumulative
    frequency = np.zeros((MAX_REGIONS, 4), dtype=np.float32)
    turn = 2.0 * math.pi
    frequency[:count] = np.stack(
        [table.fc2_min, table.fc2_span, table.theta_min / turn, table.theta_span / turn], axis=1
    )
    direction = np.zeros((MAX_REGIONS, 4), dtype=np.float32)
    direction[:count] = np.stack(
        [np.cos(table.theta_min), np.sin(table.theta_min), table.sin_phi_min, table.sin_phi_span],
        axis=1,
    )
    return info.tobytes() + cumulative.tobytes() + frequency.tobytes() + direction.tobytes()


def program_switches(params: NoiseParams) -> dict[str, None]:
    """Compile-time switches of ``lib/regions.glsl`` that this spec allows.

    Returns
    -------
    defines : dict
        ``GN_SINGLE_REGION`` (one region), ``GN_FIXED_FREQUENCY`` (every region has
        ``F_min == F_max``), ``GN_FIXED_ORIENTATION`` (``theta_min == theta_max``),
        ``GN_FIXED_ELEVATION`` (3D, ``phi_min == phi_max``), each mapped to None (a bare
        ``#define``). The shader then skips the draw's arithmetic, not its place in the stream.
        ``GN_PERIODIC`` for periodic noise (cell hashes modulo ``u_period_cells``, offsets
        scaled by ``u_cell_scale``; absent otherwise, so non-periodic programs are unchanged).
    """
    table = params.regions
    defines: dict[str, None] = {}
    if len(table.cumulative) == 1:
        defines["GN_SINGLE_REGION"] = None
    if np.all(table.fc2_span == 0.0):
        defines["GN_FIXED_FREQUENCY"] = None
    if np.all(table.theta_span == 0.0):
        defines["GN_FIXED_ORIENTATION"] = None
    if params.dims == 3 and np.all(table.sin_phi_span == 0.0):
        defines["GN_FIXED_ELEVATION"] = None
    if params.periodic:
        defines["GN_PERIODIC"] = None
    return defines


def scalar_uniforms(params: NoiseParams) -> dict[str, float | int | tuple[float, ...]]:
    """Plain uniforms of the library: ``u_seed_hash``, ``u_envelope_rate``, ``u_inv_sigma``,
    ``u_inv_cell_size`` (and for periodic noise ``u_period_cells``, ``u_cell_scale``).

    Returns
    -------
    values : dict
        ``u_seed_hash`` = ``pcg(seed)`` (uint), ``u_envelope_rate`` = q (per cell unit^2),
        ``u_inv_sigma`` = 1 / sigma, ``u_inv_cell_size`` = 1 / s (per noise unit);
        periodic: ``u_period_cells`` = ``(k_x, k_y)``, ``u_cell_scale`` = ``(c_x, c_y)``.
    """
    if not (params.sigma > 0 and math.isfinite(params.sigma)):
        raise ValueError(f"sigma: {params.sigma} must be positive and finite")
    values: dict[str, float | int | tuple[float, ...]] = {
        "u_seed_hash": int(pcg(params.seed)[0]),
        "u_envelope_rate": float(params.envelope_rate),
        "u_inv_sigma": 1.0 / float(params.sigma),
        "u_inv_cell_size": 1.0 / float(params.cell_size),
    }
    if params.period_cells is not None:
        values["u_period_cells"] = params.period_cells
        values["u_cell_scale"] = params.cell_scale
    return values


def filter_uniforms(
    params: NoiseParams, pixel_filter: PixelFilter
) -> dict[str, float | tuple[float, ...] | tuple[int, ...]]:
    """Uniforms of ``GN_ANTIALIAS`` (``lib/kernel.glsl``) for an anti-aliased render.

    Returns
    -------
    values : dict
        ``u_filter_shrink`` = m (float32 bits of :class:`designer.params.PixelFilter`),
        ``u_filter_reach`` = cell offsets visited, ``u_filter_damping`` = ``pi^2 (1 - m) / q``,
        ``u_filter_gain`` = ``sqrt(m_x m_y)``.
    """
    m_x, m_y = pixel_filter.shrink
    rate = float(params.envelope_rate)
    return {
        "u_filter_shrink": (m_x, m_y),
        "u_filter_reach": pixel_filter.reach,
        "u_filter_damping": (math.pi**2 * (1.0 - m_x) / rate, math.pi**2 * (1.0 - m_y) / rate),
        "u_filter_gain": math.sqrt(m_x * m_y),
    }


def pixel_table(coordinates: ArrayLike, cell_size: float) -> NDArray[np.int32]:
    """The RG32I table of ``lib/pixel.glsl`` for sample coordinates along one axis.

    Parameters
    ----------
    coordinates : array_like of float, shape (N,)
        Noise-unit coordinates of the columns (or rows), float64.
    cell_size : float
        Cell side ``s``, noise units.

    Returns
    -------
    table : ndarray of int32, shape (N, 2)
        ``(cell, floatBitsToInt(frac))`` from :func:`designer.params.split_coordinates`, so
        the shader sees the CPU's float32 fractions bit for bit.
    """
    cells, fractions = split_coordinates(np.asarray(coordinates, dtype=np.float64), cell_size)
    return np.stack([cells.astype(np.int32), fractions.view(np.int32)], axis=1)


def axis_table(params: NoiseParams, axis: int, coordinates: ArrayLike) -> NDArray[np.int32]:
    """The pixel table of one axis of ``params``' cell grid (periodic axes included).

    Parameters
    ----------
    params : NoiseParams
    axis : int
        0 (columns, x) or 1 (rows, y).
    coordinates : array_like of float, shape (N,)
        Noise-unit sample coordinates along the axis, float64.

    Returns
    -------
    table : ndarray of int32, shape (N, 2)
        ``(cell, floatBitsToInt(frac))`` from :func:`designer.params.split_axis`. On a periodic
        axis the (unwrapped) cells are shifted by a multiple of ``k`` so that the smallest is
        at least ``2 * CELLS_PER_RADIUS + 1``: every cell a pixel reaches is then >= 0, as the
        shader's modulo needs, and the hash (cell mod k) is unchanged.
    """
    cells, fractions = split_axis(params, axis, np.asarray(coordinates, dtype=np.float64))
    if params.period_cells is not None and axis < 2 and len(cells):
        period = params.period_cells[axis]
        margin = 2 * CELLS_PER_RADIUS + 1
        cells = cells + period * (-(-(margin - int(cells.min())) // period))
        if int(cells.max()) > 2**31 - 1 - margin:
            raise ValueError("coordinates: the render spans too many periods for int32 cells")
    return np.stack([cells.astype(np.int32), fractions.view(np.int32)], axis=1)
