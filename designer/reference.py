"""Numpy reference implementation of sparse Gabor noise (the truth the shaders are checked against).

Two evaluation strategies compute the same function (``docs/ALGORITHM.md``):

- :func:`evaluate_points` gathers, for each point, the impulses of its ``5^d`` neighbour cells
  (any point alone, in any order);
- :func:`render_slice` splats every impulse onto the pixels within its radius, using the
  separability of the Gaussian envelope and of ``cos(a + b)`` on a pixel grid.

Both sum the complex ``Z`` (``Re Z = N``) when a phasor output or a phase/intensity channel is
asked for (:mod:`designer.phasor`); otherwise only ``Re Z``, exactly as before.

Both take the in/out truncation decision with the same float32 arithmetic as the shaders, so
the three agree to floating-point rounding of the kernel values (~1e-6), not just
statistically. No GL is imported here.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .animation import drift_shift, time_phases
from .fields import band_oscillation
from .params import CELLS_PER_RADIUS, NoiseParams, PixelFilter, split_axis
from .phasor import check_channels, needs_complex, output_channels, profile_wave
from .prng import cell_seed, lcg_jump, pcg, to_unit_float

__all__ = [
    "Impulses",
    "evaluate_filtered",
    "evaluate_points",
    "generate_impulses",
    "impulse_positions",
    "project_to_tangent_plane",
    "render_slice",
]

_RADIUS2 = np.float32(CELLS_PER_RADIUS**2)
_TWO_PI = 2.0 * math.pi
_PAIRS_PER_BATCH = 1 << 20
_PIXELS_PER_BLOCK = 1 << 20
_MARGIN = 1e-3  # cells; stamps are widened by this so no pixel with exact d2 < R^2 is missed
_REACH_SLACK = 0.1  # cells; shaders/lib/footprint.glsl's GN_REACH_SLACK


@dataclass(frozen=True)
class Impulses:
    """Impulses of a set of cells, flattened (CSR by cell).

    Attributes
    ----------
    cell_start, cell_count : ndarray of int64, shape (M,)
        Impulses of cell m are ``[cell_start[m], cell_start[m] + cell_count[m])``.
    cell : ndarray of int64, shape (K, D)
        Integer cell of each impulse.
    position : ndarray of float32, shape (K, D)
        Position inside its cell, cell units in [0, 1).
    weight : ndarray of float64, shape (K,)
        ``w ~ U[-1, 1)``.
    frequency : ndarray of float64, shape (K, D)
        Frequency vector ``Fc * omega`` in cycles per cell.
    time_phase : ndarray of float32, shape (K,), or None
        Animated specs at ``params.time != 0``: the phase term ``nu_i t mod 1`` in cycles
        (:func:`designer.animation.time_phases`), added to each kernel's phase; None when it
        is zero for every impulse (the still noise).
    """

    cell_start: NDArray[np.int64]
    cell_count: NDArray[np.int64]
    cell: NDArray[np.int64]
    position: NDArray[np.float32]
    weight: NDArray[np.float64]
    frequency: NDArray[np.float64]
    time_phase: NDArray[np.float32] | None = None


def generate_impulses(params: NoiseParams, cells: ArrayLike) -> Impulses:
    """Generate the impulses of the given cells from the counter-based hash.

    Parameters
    ----------
    params : NoiseParams
    cells : array_like of int, shape (M, D)
        Integer cell coordinates (D = ``params.dims``). For periodic noise these are the
        unwrapped cells; the hash takes x and y modulo ``params.period_cells``.

    Returns
    -------
    impulses : Impulses
        ``cell`` holds the cells as given (unwrapped).
    """
    cells = np.asarray(cells, dtype=np.int64).reshape(-1, params.dims)
    seeds = cell_seed(params.seed, _hashed_cells(params, cells))
    count_draw = to_unit_float(pcg(seeds))
    counts = np.searchsorted(params.poisson_cdf, count_draw, side="right").astype(np.int64)
    starts = np.concatenate([[0], np.cumsum(counts)[:-1]]).astype(np.int64)
    owner = np.repeat(np.arange(len(cells)), counts)
    index_in_cell = np.arange(len(owner)) - starts[owner]
    draws_per_impulse = params.draws_per_impulse
    state = lcg_jump(seeds[owner], 1 + index_in_cell * draws_per_impulse)
    time_phase = time_phases(params.motion, params.time, state)
    unit = np.empty((draws_per_impulse, len(owner)), dtype=np.float32)
    for draw in range(draws_per_impulse):
        unit[draw] = to_unit_float(pcg(state))
        state = lcg_jump(state, 1)

    dims = params.dims
    position = unit[:dims].T.copy()
    weight = (np.float32(2.0) * unit[dims] - np.float32(1.0)).astype(np.float64)
    table = params.regions
    f_draw, theta_draw = unit[dims + 2].astype(np.float64), unit[dims + 3].astype(np.float64)
    if params.variation is None:
        region = np.searchsorted(table.cumulative, unit[dims + 1], side="right")
        region = np.minimum(region, len(table.cumulative) - 1)
        magnitude = np.sqrt(table.fc2_min[region] + f_draw * table.fc2_span[region])
        theta = table.theta_min[region] + theta_draw * table.theta_span[region]
    else:
        at = impulse_positions(params, cells[owner], position)
        region, turn, scale, gain = _varied_draws(params, at, unit[dims + 1])
        magnitude = scale * np.sqrt(table.fc2_min[region] + f_draw * table.fc2_span[region])
        theta = turn + (table.theta_min[region] + theta_draw * table.theta_span[region])
        weight = weight * gain
    if dims == 2:
        direction = np.stack([np.cos(theta), np.sin(theta)], axis=1)
    else:
        phi_draw = unit[dims + 4].astype(np.float64)
        sin_phi = table.sin_phi_min[region] + phi_draw * table.sin_phi_span[region]
        cos_phi = np.sqrt(np.maximum(0.0, 1.0 - sin_phi**2))
        direction = np.stack([cos_phi * np.cos(theta), cos_phi * np.sin(theta), sin_phi], axis=1)
    return Impulses(
        cell_start=starts,
        cell_count=counts,
        cell=cells[owner],
        position=position,
        weight=weight,
        frequency=magnitude[:, None] * direction,
        time_phase=time_phase,
    )


def impulse_positions(
    params: NoiseParams, cells: NDArray[np.int64], position: NDArray[np.float32]
) -> NDArray[np.float64]:
    """Noise-unit positions of impulses in the plane, where their fields are read.

    Parameters
    ----------
    params : NoiseParams
    cells : ndarray of int64, shape (K, D)
        Each impulse's (unwrapped) cell.
    position : ndarray of float32, shape (K, D)
        Position inside the cell, cell units.

    Returns
    -------
    xy : ndarray of float64, shape (K, 2)
        ``(cell + position) * side`` along x and y; for periodic noise the cell is taken
        modulo ``k`` first, so the position lies in ``[0, P)`` and the fields (periodic
        ones) are read identically in every period.
    """
    hashed = _hashed_cells(params, cells)
    return np.stack(
        [
            (hashed[:, axis].astype(np.float64) + position[:, axis].astype(np.float64))
            * params.axis_cell_size(axis)
            for axis in (0, 1)
        ],
        axis=1,
    )


def _varied_draws(
    params: NoiseParams, at: NDArray[np.float64], region_draw: NDArray[np.float32]
) -> tuple[NDArray[np.int64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Region, rotation (radians), frequency scale and amplitude factor of impulses at ``at``.

    The region is drawn with probabilities ``w_j m_j / sum_k w_k m_k`` (float32 sums in region
    order, as the shaders: region ``j`` is the number of cumulative sums ``<= u * total``,
    kept to the last region of positive weight); the factor is the frozen design's
    ``sigma / sigma(x_i)`` (:class:`designer.fields.VariationTables`), 0 where every weighted
    mask is 0.
    """
    variation = params.variation
    assert variation is not None
    count = len(at)
    table = params.regions
    turn = np.zeros(count) if variation.rotation is None else variation.rotation.sample(at)
    scale = (
        np.ones(count)
        if variation.frequency_scale is None
        else variation.frequency_scale.sample(at)
    )
    if variation.masks is None:
        region = np.searchsorted(table.cumulative, region_draw, side="right")
        region = np.minimum(region, len(table.cumulative) - 1)
        probability = np.broadcast_to(table.probability, (count, len(table.probability)))
        live = np.ones(count, dtype=bool)
    else:
        masked = np.empty((count, len(variation.masks)), dtype=np.float32)
        for index, mask in enumerate(variation.masks):
            masked[:, index] = 1.0 if mask is None else mask.sample(at)
        masked *= variation.weights.astype(np.float32)[None, :]
        cumulative = np.cumsum(masked, axis=1, dtype=np.float32)
        total = cumulative[:, -1]
        region = np.sum(cumulative <= (region_draw * total)[:, None], axis=1)
        positive = masked > 0
        last = masked.shape[1] - 1 - np.argmax(positive[:, ::-1], axis=1)
        region = np.minimum(region, last)
        live = total > 0
        probability = masked.astype(np.float64) / np.where(live, total, 1.0)[:, None]
    if variation.constant_gain is not None:  # a rotation alone: sigma(x_i) is constant
        return region.astype(np.int64), turn, scale, np.full(count, variation.constant_gain)
    oscillation = np.zeros(count)
    rate = variation.energy_rate * scale * scale
    for index in range(len(table.probability)):
        band = band_oscillation(table.fc2_min[index], table.fc2_span[index], rate)
        oscillation += probability[:, index] * (1.0 + band)
    gain = np.where(live, variation.sigma_ratio / np.sqrt(np.where(live, oscillation, 1.0)), 0.0)
    return region.astype(np.int64), turn, scale, gain


def _hashed_cells(params: NoiseParams, cells: NDArray[np.int64]) -> NDArray[np.int64]:
    """The cell coordinates the hash sees: x and y modulo ``k`` for periodic noise."""
    if params.period_cells is None:
        return cells
    hashed = cells.copy()
    hashed[:, 0] %= params.period_cells[0]  # numpy's % of a positive modulus is in [0, k)
    hashed[:, 1] %= params.period_cells[1]
    return hashed


def _offset_scale(params: NoiseParams) -> NDArray[np.float32] | None:
    """Float32 per-axis multipliers of cell-unit offsets (periodic noise), else None."""
    if params.period_cells is None:
        return None
    return np.array([*params.cell_scale, 1.0][: params.dims], dtype=np.float32)


def project_to_tangent_plane(
    frequency: NDArray[np.float64], normal: NDArray[np.float64]
) -> NDArray[np.float64]:
    """Surface noise: project frequency vectors into the tangent plane, keeping their length.

    Parameters
    ----------
    frequency : ndarray of float64, shape (K, 3)
        Impulse frequency vectors ``F * omega``.
    normal : ndarray of float64, shape (K, 3) or (3,)
        Unit surface normals at the shaded points.

    Returns
    -------
    projected : ndarray of float64, shape (K, 3)
        ``F * normalise(omega - <omega, n> n)``; zero where ``omega`` is parallel to ``n``
        (such an impulse has no direction in the tangent plane and contributes nothing).
    """
    along = np.sum(frequency * normal, axis=-1, keepdims=True)
    tangent = frequency - along * normal
    tangent_length = np.sqrt(np.sum(tangent * tangent, axis=-1, keepdims=True))
    magnitude = np.sqrt(np.sum(frequency * frequency, axis=-1, keepdims=True))
    degenerate = tangent_length <= 1e-12 * np.maximum(magnitude, 1e-300)
    scale = np.where(degenerate, 0.0, magnitude / np.where(degenerate, 1.0, tangent_length))
    return tangent * scale


def unique_rows(rows: NDArray[np.int64]) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """``np.unique(rows, axis=0, return_inverse=True)``, fast: rows packed into one int64 key.

    ``np.unique`` along an axis sorts a structured view (about 30 times slower than sorting
    integers); integer cell rows within a bounded box pack exactly into one key per row, sorted
    in the same (lexicographic) order. Rows spanning a box too large to pack fall back to
    ``np.unique``.

    Parameters
    ----------
    rows : ndarray of int64, shape (M, D)

    Returns
    -------
    unique : ndarray of int64, shape (U, D)
        The distinct rows, in lexicographic order.
    inverse : ndarray of int64, shape (M,)
        ``unique[inverse] == rows``.
    """
    if len(rows) == 0:
        return rows.reshape(0, rows.shape[1]), np.zeros(0, dtype=np.int64)
    low = rows.min(axis=0)
    extent = rows.max(axis=0) - low + 1
    if float(np.prod(extent.astype(np.float64))) >= 2.0**62:
        unique, inverse = np.unique(rows, axis=0, return_inverse=True)
        return unique, inverse.reshape(-1)
    shifted = rows - low
    key = shifted[:, 0].copy()
    for axis in range(1, rows.shape[1]):
        key = key * extent[axis] + shifted[:, axis]
    unique_keys, inverse = np.unique(key, return_inverse=True)
    unique = np.empty((len(unique_keys), rows.shape[1]), dtype=np.int64)
    remainder = unique_keys
    for axis in range(rows.shape[1] - 1, 0, -1):
        remainder, unique[:, axis] = np.divmod(remainder, extent[axis])
    unique[:, 0] = remainder
    return unique + low, inverse.reshape(-1)


def _neighbour_offsets(dims: int) -> NDArray[np.int64]:
    span = range(-CELLS_PER_RADIUS, CELLS_PER_RADIUS + 1)
    return np.array(list(itertools.product(span, repeat=dims)), dtype=np.int64)


def evaluate_points(
    params: NoiseParams,
    points: ArrayLike,
    normals: ArrayLike | None = None,
    channels: Sequence[str] | None = None,
    gradient: bool = False,
) -> NDArray[np.float32]:
    """Evaluate the normalised noise at arbitrary points.

    Parameters
    ----------
    params : NoiseParams
    points : array_like of float, shape (N, D)
        Noise-unit coordinates (float64 precision is used).
    normals : array_like of float, shape (N, 3) or (3,), optional
        Surface noise only: surface normals at the points (normalised here); default +z.
    channels : sequence of str, optional
        Names from :data:`designer.phasor.CHANNELS` (``"value"``, ``"phase"``,
        ``"intensity"``); default only the value.
    gradient : bool, optional
        Also return the value's gradient with respect to the point, analytic (each kernel's
        derivative in closed form, ``docs/displacement.md``); not with ``channels``.

    Returns
    -------
    values : ndarray of float32, shape (N,), (N, C) when ``channels`` is given, or (N, 1 + D)
        The value: ``n = N / sigma``, or ``profile(arg Z)`` for a phasor output
        (``params.output_profile``); then the channels asked for, or with ``gradient`` its
        gradient, per noise unit (surface noise: with the normals held fixed).
    """
    if gradient and channels is not None:
        raise ValueError("gradient: only the value has a gradient; leave channels out")
    names = ("value",) if channels is None else check_channels(channels)
    profile = params.output_profile
    points = np.asarray(points, dtype=np.float64)
    if points.ndim != 2 or points.shape[1] != params.dims:
        raise ValueError(
            f"points: expected shape (N, {params.dims}) for {params.dims}D noise, "
            f"got {points.shape}"
        )
    point_normals = None
    if params.surface:
        point_normals = _unit_normals(normals, len(points))
    points = _drifted(params, points)
    splits = [split_axis(params, axis, points[:, axis]) for axis in range(params.dims)]
    point_cells = np.stack([cells for cells, _ in splits], axis=1)
    fractions = np.stack([fracs for _, fracs in splits], axis=1)
    scale = _offset_scale(params)
    offsets = _neighbour_offsets(params.dims)
    neighbours = (point_cells[:, None, :] + offsets[None, :, :]).reshape(-1, params.dims)
    unique_cells, inverse = unique_rows(neighbours)
    inverse = inverse.reshape(len(points), len(offsets))
    impulses = generate_impulses(params, unique_cells)
    total = np.zeros(len(points), dtype=np.float64)
    imag = np.zeros(len(points), dtype=np.float64) if needs_complex(profile, names) else None
    slope = np.zeros((len(points), params.dims)) if gradient else None
    slope_imag = np.zeros((len(points), params.dims)) if gradient and imag is not None else None
    max_count = int(impulses.cell_count.max(initial=0))
    for offset_index, offset in enumerate(offsets):
        cell_index = inverse[:, offset_index]
        start, count = impulses.cell_start[cell_index], impulses.cell_count[cell_index]
        shifted = fractions - offset.astype(np.float32)  # float32, as in the shader
        for slot in range(max_count):
            live = np.nonzero(slot < count)[0]
            if live.size == 0:
                break
            impulse = start[live] + slot
            delta = shifted[live] - impulses.position[impulse]
            if scale is not None:  # periodic: cell units -> units of the nominal side s
                delta = delta * scale
            squared = delta * delta
            distance2 = squared[:, 0] + squared[:, 1]
            for axis in range(2, params.dims):
                distance2 = distance2 + squared[:, axis]
            inside = distance2 < _RADIUS2
            live, impulse, delta = live[inside], impulse[inside], delta[inside]
            delta64 = delta.astype(np.float64)
            envelope = np.exp(-params.envelope_rate * np.sum(delta64 * delta64, axis=1))
            frequency = impulses.frequency[impulse]
            if point_normals is not None:
                frequency = project_to_tangent_plane(frequency, point_normals[live])
            phase = _TWO_PI * np.sum(frequency * delta64, axis=1)
            if impulses.time_phase is not None:
                phase = phase + _TWO_PI * impulses.time_phase[impulse].astype(np.float64)
            amplitude = impulses.weight[impulse] * envelope
            cosine, sine = np.cos(phase), np.sin(phase)
            total[live] += amplitude * cosine
            if imag is not None:
                imag[live] += amplitude * sine
            if slope is not None:  # d/d delta of w exp(-a |d|^2) e^(2 pi i <f, d>)
                radial = (-2.0 * params.envelope_rate) * delta64
                wave = _TWO_PI * frequency
                slope[live] += amplitude[:, None] * (
                    radial * cosine[:, None] - wave * sine[:, None]
                )
                if slope_imag is not None:
                    slope_imag[live] += amplitude[:, None] * (
                        radial * sine[:, None] + wave * cosine[:, None]
                    )
    if slope is not None:
        return _value_and_gradient(params, total, imag, slope, slope_imag)
    if channels is None and profile is None:
        return (total / params.sigma).astype(np.float32)
    out = output_channels(total, imag, params.sigma, profile, names)
    return out[:, 0] if channels is None else out


def _cell_unit_rates(params: NoiseParams) -> NDArray[np.float64]:
    """``d delta / d x`` per axis: kernel offsets (nominal cell units) per noise unit."""
    rates = np.array([1.0 / params.axis_cell_size(axis) for axis in range(params.dims)])
    scale = _offset_scale(params)
    if scale is not None:
        rates = rates * scale.astype(np.float64)
    return rates


def _value_and_gradient(
    params: NoiseParams,
    real: NDArray[np.float64],
    imag: NDArray[np.float64] | None,
    slope: NDArray[np.float64],
    slope_imag: NDArray[np.float64] | None,
) -> NDArray[np.float32]:
    """The value and its gradient per noise unit, shape (N, 1 + D), from the sums.

    ``slope`` (and ``slope_imag``) are the gradients of ``Re Z`` (``Im Z``) with respect to
    the kernel offsets in nominal cell units. For a phasor output the profile's derivative is
    taken through ``arg Z``: ``grad arg Z = (Re grad Im - Im grad Re) / |Z|^2`` (0 where
    ``Z = 0``; the square profile's gradient is 0 away from its jumps).
    """
    rates = _cell_unit_rates(params)
    profile = params.output_profile
    out = np.empty((len(real), 1 + params.dims), dtype=np.float64)
    if profile is None:
        out[:, 0] = real / params.sigma
        out[:, 1:] = slope * (rates / params.sigma)[None, :]
        return out.astype(np.float32)
    assert imag is not None and slope_imag is not None
    modulus2 = real * real + imag * imag
    safe = np.where(modulus2 > 0.0, modulus2, 1.0)[:, None]
    live = (modulus2 > 0.0)[:, None]
    out[:, 0] = profile_wave(real, imag, profile)
    if profile == "square":
        derivative = np.zeros_like(slope)
    elif profile == "sine":  # sin(arg Z): cos(arg Z) grad arg Z
        turn = (real[:, None] * slope_imag - imag[:, None] * slope) / safe
        derivative = real[:, None] / np.sqrt(safe) * turn
    elif profile == "sawtooth":  # arg Z / pi
        derivative = (real[:, None] * slope_imag - imag[:, None] * slope) / safe / math.pi
    else:  # triangle: atan2(Im, |Re|) 2 / pi
        sign = np.where(real < 0.0, -1.0, 1.0)[:, None]
        turn = (np.abs(real)[:, None] * slope_imag - imag[:, None] * sign * slope) / safe
        derivative = turn * (2.0 / math.pi)
    out[:, 1:] = np.where(live, derivative, 0.0) * rates[None, :]
    return out.astype(np.float32)


def _drifted(params: NoiseParams, points: NDArray[np.float64]) -> NDArray[np.float64]:
    """Points moved to where the noise was at time 0: ``x - drift t`` (x and y only)."""
    shift = drift_shift(params.motion, params.time)
    if shift is None:
        return points
    moved = points.copy()
    moved[:, 0] -= shift[0]
    moved[:, 1] -= shift[1]
    return moved


def _unit_normals(normals: ArrayLike | None, count: int) -> NDArray[np.float64]:
    """Normals as unit vectors of shape (count, 3); default +z."""
    if normals is None:
        return np.tile(np.array([0.0, 0.0, 1.0]), (count, 1))
    array = np.broadcast_to(np.asarray(normals, dtype=np.float64), (count, 3))
    length = np.sqrt(np.sum(array * array, axis=1, keepdims=True))
    if not np.all(np.isfinite(length)) or np.any(length == 0.0):
        raise ValueError("normals: every normal must be finite and non-zero")
    return array / length


def _stamp_ranges(
    centers: NDArray[np.float64],
    impulse_coordinate: NDArray[np.float64],
    decreasing: bool,
    reach: float = float(CELLS_PER_RADIUS),
) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """Index range of sample centres within ``reach + margin`` cells of each impulse."""
    reach = reach + _MARGIN
    if decreasing:
        keys = -centers
        low = np.searchsorted(keys, -(impulse_coordinate + reach), side="left")
        high = np.searchsorted(keys, -(impulse_coordinate - reach), side="right")
    else:
        low = np.searchsorted(centers, impulse_coordinate - reach, side="left")
        high = np.searchsorted(centers, impulse_coordinate + reach, side="right")
    return low.astype(np.int64), high.astype(np.int64)


def _axis_terms(
    sample_cells: NDArray[np.int64],
    sample_fractions: NDArray[np.float32],
    index: NDArray[np.int64],
    valid: NDArray[np.bool_],
    impulse_cell: NDArray[np.int64],
    impulse_position: NDArray[np.float32],
) -> NDArray[np.float32]:
    """Float32 per-axis offsets ``(frac - float(o)) - p`` for a batch, shape (B, S)."""
    safe = np.where(valid, index, 0)
    offset = (impulse_cell[:, None] - sample_cells[safe]).astype(np.float32)
    return (sample_fractions[safe] - offset) - impulse_position[:, None]


def _splat_block(
    params: NoiseParams,
    column_cells: NDArray[np.int64],
    column_fractions: NDArray[np.float32],
    column_centers: NDArray[np.float64],
    row_cells: NDArray[np.int64],
    row_fractions: NDArray[np.float32],
    row_centers: NDArray[np.float64],
    depth: tuple[int, np.float32] | None,
    antialias: PixelFilter | None = None,
    imaginary: bool = False,
) -> tuple[NDArray[np.float64], NDArray[np.float64] | None]:
    """Sum of all impulse contributions over one block of rows (un-normalised): ``Re Z``, and
    ``Im Z`` when ``imaginary`` (else None); each kernel filtered by ``antialias`` if given."""
    width, height = len(column_cells), len(row_cells)
    reach_x, reach_y = (CELLS_PER_RADIUS,) * 2 if antialias is None else antialias.reach
    x_range = np.arange(column_cells.min() - reach_x, column_cells.max() + reach_x + 1)
    y_range = np.arange(row_cells.min() - reach_y, row_cells.max() + reach_y + 1)
    axes = [x_range, y_range]
    if depth is not None:
        axes.append(np.arange(depth[0] - CELLS_PER_RADIUS, depth[0] + CELLS_PER_RADIUS + 1))
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, len(axes))
    impulses = generate_impulses(params, grid)
    frequencies = impulses.frequency
    if params.surface:  # the plane z = const with normal +z
        frequencies = project_to_tangent_plane(frequencies, np.array([0.0, 0.0, 1.0]))
    weight = impulses.weight.copy()
    if antialias is not None:  # the filtered kernel's amplitude, then its frequency
        weight *= antialias.amplitude(frequencies, params.envelope_rate)
        shrink = np.ones(frequencies.shape[1])
        shrink[:2] = antialias.shrink
        frequencies = frequencies * shrink
    phase_const = np.zeros(len(weight))
    if depth is not None:
        depth_cell, depth_fraction = depth
        dz = (depth_fraction - (impulses.cell[:, 2] - depth_cell).astype(np.float32)) - (
            impulses.position[:, 2]
        )
        dz2 = dz * dz
        dz64 = dz.astype(np.float64)
        weight *= np.exp(-params.envelope_rate * dz64 * dz64)
        phase_const = _TWO_PI * frequencies[:, 2] * dz64
    else:
        dz2 = np.zeros(len(weight), dtype=np.float32)
    if impulses.time_phase is not None:
        phase_const = phase_const + _TWO_PI * impulses.time_phase.astype(np.float64)
    impulse_x = impulses.cell[:, 0].astype(np.float64) + impulses.position[:, 0].astype(np.float64)
    impulse_y = impulses.cell[:, 1].astype(np.float64) + impulses.position[:, 1].astype(np.float64)
    # reach of the (filtered) kernel in nominal cells; periodic cells are no smaller
    stamp_x, stamp_y = (
        (float(CELLS_PER_RADIUS),) * 2
        if antialias is None
        else tuple(CELLS_PER_RADIUS / math.sqrt(m) for m in antialias.shrink)
    )
    col_lo, col_hi = _stamp_ranges(column_centers, impulse_x, False, stamp_x)
    row_lo, row_hi = _stamp_ranges(row_centers, impulse_y, True, stamp_y)
    keep = (col_hi > col_lo) & (row_hi > row_lo) & (np.abs(dz2) < _RADIUS2)
    order = np.nonzero(keep)[0]
    accumulator = np.zeros(height * width + 1, dtype=np.float64)  # last slot: discarded pairs
    imag_accumulator = np.zeros_like(accumulator) if imaginary else None

    def result() -> tuple[NDArray[np.float64], NDArray[np.float64] | None]:
        real = accumulator[:-1].reshape(height, width)
        if imag_accumulator is None:
            return real, None
        return real, imag_accumulator[:-1].reshape(height, width)

    if len(order) == 0:
        return result()
    max_cols = int((col_hi - col_lo)[order].max())
    max_rows = int((row_hi - row_lo)[order].max())
    batch_size = max(1, _PAIRS_PER_BATCH // (max_cols * max_rows))
    for batch_start in range(0, len(order), batch_size):
        batch = order[batch_start : batch_start + batch_size]
        col_index = col_lo[batch, None] + np.arange(max_cols)[None, :]
        row_index = row_lo[batch, None] + np.arange(max_rows)[None, :]
        col_valid = col_index < col_hi[batch, None]
        row_valid = row_index < row_hi[batch, None]
        dx = _axis_terms(
            column_cells,
            column_fractions,
            col_index,
            col_valid,
            impulses.cell[batch, 0],
            impulses.position[batch, 0],
        )
        dy = _axis_terms(
            row_cells,
            row_fractions,
            row_index,
            row_valid,
            impulses.cell[batch, 1],
            impulses.position[batch, 1],
        )
        if params.period_cells is not None:  # periodic: to units of the nominal side s
            dx = dx * np.float32(params.cell_scale[0])
            dy = dy * np.float32(params.cell_scale[1])
        dx2, dy2 = dx * dx, dy * dy
        if antialias is not None:  # float32, as the shader: (dx * dx) * m_x
            dx2 = dx2 * np.float32(antialias.shrink[0])
            dy2 = dy2 * np.float32(antialias.shrink[1])
        distance2 = dx2[:, None, :] + dy2[:, :, None]
        if depth is not None:
            distance2 = distance2 + dz2[batch, None, None]
        inside = (distance2 < _RADIUS2) & col_valid[:, None, :] & row_valid[:, :, None]

        dx64, dy64 = dx.astype(np.float64), dy.astype(np.float64)
        frequency = frequencies[batch]
        rate_x = rate_y = params.envelope_rate
        if antialias is not None:
            rate_x *= antialias.shrink[0]
            rate_y *= antialias.shrink[1]
        column_term = np.exp(-rate_x * dx64 * dx64 + 1j * _TWO_PI * frequency[:, 0, None] * dx64)
        row_term = weight[batch, None] * np.exp(
            -rate_y * dy64 * dy64
            + 1j * (_TWO_PI * frequency[:, 1, None] * dy64 + phase_const[batch, None])
        )
        values = (
            row_term.real[:, :, None] * column_term.real[:, None, :]
            - row_term.imag[:, :, None] * column_term.imag[:, None, :]
        )
        flat = np.where(
            inside,
            np.where(row_valid, row_index, 0)[:, :, None] * width
            + np.where(col_valid, col_index, 0)[:, None, :],
            height * width,
        )
        accumulator += np.bincount(
            flat.ravel(), weights=values.ravel(), minlength=height * width + 1
        )
        if imag_accumulator is not None:
            imag_values = (
                row_term.real[:, :, None] * column_term.imag[:, None, :]
                + row_term.imag[:, :, None] * column_term.real[:, None, :]
            )
            imag_accumulator += np.bincount(
                flat.ravel(), weights=imag_values.ravel(), minlength=height * width + 1
            )
    return result()


def render_slice(
    params: NoiseParams,
    x_centers: ArrayLike,
    y_centers: ArrayLike,
    z: float | None = None,
    antialias: PixelFilter | None = None,
    channels: Sequence[str] | None = None,
) -> NDArray[np.float32]:
    """Render the normalised noise on a grid of sample centres.

    Parameters
    ----------
    params : NoiseParams
    x_centers : array_like of float, shape (W,)
        Column centres, noise units, increasing.
    y_centers : array_like of float, shape (H,)
        Row centres, noise units, decreasing (row 0 at the top).
    z : float, optional
        Slice depth for 3D noise; required when ``params.dims == 3``. Surface noise renders
        the plane ``z`` with normal +z.
    antialias : PixelFilter, optional
        Render the noise convolved with this Gaussian pixel filter (contract: Anti-aliasing;
        :func:`designer.params.pixel_filter`), each kernel filtered analytically (the complex
        kernel, so phasor outputs filter too). Still divided by the unfiltered sigma.
        Default: exact point samples.
    channels : sequence of str, optional
        Names from :data:`designer.phasor.CHANNELS`; default only the value.

    Returns
    -------
    image : ndarray of float32, shape (H, W), or (H, W, C) when ``channels`` is given
        The value, ``n = N / sigma`` (or ``profile(arg Z)`` for a phasor output), then the
        channels asked for. Large images are processed in row blocks of bounded memory.
    """
    names = ("value",) if channels is None else check_channels(channels)
    profile = params.output_profile
    plain = channels is None and profile is None  # the Gabor noise alone, as ever
    xs = np.asarray(x_centers, dtype=np.float64)
    ys = np.asarray(y_centers, dtype=np.float64)
    shift = drift_shift(params.motion, params.time)
    if shift is not None:  # the noise at time t is the still noise at x - drift t
        xs, ys = xs - shift[0], ys - shift[1]
    if params.dims == 3 and z is None:
        raise ValueError("z: a slice depth is required for 3D noise")
    column_cells, column_fractions = split_axis(params, 0, xs)
    row_cells, row_fractions = split_axis(params, 1, ys)
    depth = None
    if params.dims == 3:
        depth_cells, depth_fractions = split_axis(params, 2, np.array([z]))
        depth = (int(depth_cells[0]), depth_fractions[0])
    if antialias is not None:
        _check_filter_reach(antialias)
    spanned = float(np.ptp(column_cells) + 5) * float(np.ptp(row_cells) + 5)
    if antialias is None and spanned > _SPARSE_CELLS_PER_PIXEL * len(xs) * len(ys):
        # pixels far apart (a window of many cells per pixel): splatting would visit every
        # cell between them; evaluate each pixel's own neighbourhood instead (the same sum)
        return _render_sparse(params, xs, ys, z, channels)
    column_centers = column_cells.astype(np.float64) + column_fractions.astype(np.float64)
    row_centers = row_cells.astype(np.float64) + row_fractions.astype(np.float64)
    shape = (len(ys), len(xs)) if channels is None else (len(ys), len(xs), len(names))
    image = np.empty(shape, dtype=np.float32)
    rows_per_block = max(1, _PIXELS_PER_BLOCK // max(1, len(xs)))
    for first in range(0, len(ys), rows_per_block):
        rows = slice(first, min(len(ys), first + rows_per_block))
        block, imag_block = _splat_block(
            params,
            column_cells,
            column_fractions,
            column_centers,
            row_cells[rows],
            row_fractions[rows],
            row_centers[rows],
            depth,
            antialias,
            imaginary=needs_complex(profile, names),
        )
        if plain:
            image[rows] = (block / params.sigma).astype(np.float32)
        else:
            values = output_channels(block, imag_block, params.sigma, profile, names)
            image[rows] = values if channels is not None else values[:, :, 0]
    return image


_SPARSE_CELLS_PER_PIXEL = 64.0
"""Cells per pixel past which :func:`render_slice` evaluates pixels as points (no splat)."""
_MAX_FILTER_CELLS = 1e6
"""Most cells one anti-aliased pixel may visit (a filter far wider than the kernel)."""


def _check_filter_reach(antialias: PixelFilter) -> None:
    """Refuse a pixel filter so much wider than the kernel that a pixel visits too many cells."""
    visited = (2 * antialias.reach[0] + 1) * (2 * antialias.reach[1] + 1)
    if visited > _MAX_FILTER_CELLS:
        raise ValueError(
            f"antialias: each pixel's filter reaches {visited:.3g} cells (pixels "
            f"{antialias.sigma[0] * 2:.3g} cells apart); allowed: at most "
            f"{_MAX_FILTER_CELLS:.0e}: render a smaller window or more pixels, or without "
            "anti-aliasing"
        )


def _render_sparse(
    params: NoiseParams,
    xs: NDArray[np.float64],
    ys: NDArray[np.float64],
    z: float | None,
    channels: Sequence[str] | None,
) -> NDArray[np.float32]:
    """:func:`render_slice` of already shifted centres by point evaluation, in row blocks."""
    width, height = len(xs), len(ys)
    columns = 1 if channels is None else len(channels)
    out = np.empty((height, width, columns), dtype=np.float32)
    rows_per_block = max(1, (1 << 16) // max(1, width))
    for first in range(0, height, rows_per_block):
        block = ys[first : first + rows_per_block]
        grid_x, grid_y = np.meshgrid(xs, block)
        points = [grid_x.ravel(), grid_y.ravel()]
        if params.dims == 3:
            assert z is not None
            points.append(np.full(grid_x.size, float(z)))
        values = evaluate_points(params, np.stack(points, axis=1), channels=channels)
        out[first : first + len(block)] = values.reshape(len(block), width, columns)
    return out[:, :, 0] if channels is None else out


def evaluate_filtered(
    params: NoiseParams,
    points: ArrayLike,
    covariance: ArrayLike,
    normals: ArrayLike | None = None,
    max_reach: int | None = None,
    gradient: bool = False,
) -> NDArray[np.float32]:
    """The noise at points, each convolved with its own Gaussian footprint (analytically).

    The general form of the anti-aliasing filter (``docs/ALGORITHM.md``, "Anti-aliasing"), for
    footprints that are not axis-aligned, e.g. a pixel projected onto a mesh (the material
    preview): with ``Sigma`` the footprint's covariance in nominal cell units and
    ``M = I + 2 q Sigma``, each kernel becomes ``det(M)^(-1/2) exp(-pi^2 f^T (I - M^-1) f / q)
    exp(-q d^T M^-1 d) cos(2 pi <M^-1 f, d>)``, truncated where ``d^T M^-1 d >= R^2``. For a
    diagonal ``Sigma`` this is :class:`~designer.params.PixelFilter`'s kernel.

    Parameters
    ----------
    params : NoiseParams
    points : array_like of float, shape (N, D)
        Noise-unit coordinates.
    covariance : array_like of float, shape (D, D) or (N, D, D)
        Footprint covariance of each point, noise units squared (symmetric, positive
        semi-definite; rank 2 for a footprint on a surface in 3D).
    normals : array_like of float, shape (N, 3) or (3,), optional
        Surface noise only: normals at the points (default +z).
    max_reach : int, optional
        None: every kernel is cut exactly where its filtered envelope falls to ``t`` (however
        many cells that takes). An int ``K_max``: the material shader's bounded rule
        (``shaders/lib/footprint.glsl``): ``K_i = clip(ceil(R sqrt(M_ii) - 0.1), R, K_max)``
        cells per axis, and the kernel cut at ``d^T M^-1 d < R_eff^2`` with
        ``R_eff = min(R, min_i K_i / sqrt(M_ii))``.
    gradient : bool, optional
        Also return the filtered value's gradient per noise unit (analytic, with the
        footprint held fixed): ``d/dd`` of each kernel is
        ``-(2 q M^-1 d cos(phi) + 2 pi M^-1 f sin(phi))`` times its amplitude.

    Returns
    -------
    values : ndarray of float32, shape (N,), or (N, 1 + D) with ``gradient``
        ``n = N / sigma`` (the unfiltered sigma), then its gradient. The truncation test is
        computed in float64 here, so a kernel right at its edge may be cut differently from
        the shaders' float32 (a rare step of at most ``t / sigma`` times its amplitude).
    """
    points = np.asarray(points, dtype=np.float64)
    dims = params.dims
    if points.ndim != 2 or points.shape[1] != dims:
        raise ValueError(
            f"points: expected shape (N, {dims}) for {dims}D noise, got {points.shape}"
        )
    sigma = np.broadcast_to(np.asarray(covariance, dtype=np.float64), (len(points), dims, dims))
    if not np.all(np.isfinite(sigma)):
        raise ValueError("covariance: must be finite")
    cell2 = params.cell_size**2
    matrix = np.eye(dims)[None] + 2.0 * params.envelope_rate * (sigma / cell2)
    inverse = np.linalg.inv(matrix)
    gain = 1.0 / np.sqrt(np.linalg.det(matrix))
    point_normals = _unit_normals(normals, len(points)) if params.surface else None
    points = _drifted(params, points)
    # reach along each axis: the ellipsoid d^T M^-1 d < R^2 extends R sqrt(M_ii) cells
    spread = np.sqrt(np.diagonal(matrix, axis1=1, axis2=2))  # (N, D)
    radius2 = np.full(len(points), float(CELLS_PER_RADIUS**2))
    if max_reach is None:
        per_point = np.maximum(np.ceil(CELLS_PER_RADIUS * spread - 1e-9), CELLS_PER_RADIUS)
    else:
        per_point = np.clip(
            np.ceil(CELLS_PER_RADIUS * spread - _REACH_SLACK), CELLS_PER_RADIUS, max_reach
        )
        radius = np.minimum(CELLS_PER_RADIUS, np.min(per_point / spread, axis=1))
        radius2 = radius * radius
    reach = per_point.astype(np.int64).max(axis=0)
    splits = [split_axis(params, axis, points[:, axis]) for axis in range(dims)]
    point_cells = np.stack([cells for cells, _ in splits], axis=1)
    fractions = np.stack([fracs for _, fracs in splits], axis=1)
    scale = _offset_scale(params)
    spans = [range(-int(k), int(k) + 1) for k in reach]
    offsets = np.array(list(itertools.product(*spans)), dtype=np.int64)
    total = np.zeros(len(points), dtype=np.float64)
    slope = np.zeros((len(points), dims)) if gradient else None
    for offset in offsets:
        cells = point_cells + offset[None, :]
        unique_cells, inverse_index = unique_rows(cells)
        impulses = generate_impulses(params, unique_cells)
        start = impulses.cell_start[inverse_index.ravel()]
        count = impulses.cell_count[inverse_index.ravel()]
        shifted = fractions - offset.astype(np.float32)
        for slot in range(int(count.max(initial=0))):
            live = np.nonzero(slot < count)[0]
            impulse = start[live] + slot
            delta = shifted[live] - impulses.position[impulse]
            if scale is not None:
                delta = delta * scale
            delta64 = delta.astype(np.float64)
            m_inv = inverse[live]
            quadratic = np.einsum("ni,nij,nj->n", delta64, m_inv, delta64)
            inside = quadratic < radius2[live]
            live, impulse, delta64 = live[inside], impulse[inside], delta64[inside]
            m_inv, quadratic = m_inv[inside], quadratic[inside]
            frequency = impulses.frequency[impulse]
            if point_normals is not None:
                frequency = project_to_tangent_plane(frequency, point_normals[live])
            filtered = np.einsum("nij,nj->ni", m_inv, frequency)
            lost = np.sum(frequency * frequency, axis=1) - np.sum(frequency * filtered, axis=1)
            amplitude = gain[live] * np.exp(-(math.pi**2) * lost / params.envelope_rate)
            phase = _TWO_PI * np.sum(filtered * delta64, axis=1)
            if impulses.time_phase is not None:
                phase = phase + _TWO_PI * impulses.time_phase[impulse].astype(np.float64)
            envelope = np.exp(-params.envelope_rate * quadratic)
            kernel = impulses.weight[impulse] * amplitude * envelope
            total[live] += kernel * np.cos(phase)
            if slope is not None:
                radial = (-2.0 * params.envelope_rate) * np.einsum("nij,nj->ni", m_inv, delta64)
                slope[live] += kernel[:, None] * (
                    radial * np.cos(phase)[:, None] - _TWO_PI * filtered * np.sin(phase)[:, None]
                )
    if slope is not None:
        out = np.empty((len(points), 1 + dims), dtype=np.float64)
        out[:, 0] = total / params.sigma
        out[:, 1:] = slope * (_cell_unit_rates(params) / params.sigma)[None, :]
        return out.astype(np.float32)
    return (total / params.sigma).astype(np.float32)
