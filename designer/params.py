"""Parameters derived from a noise spec: cell grid, sampling tables, pixel mapping.

Everything the CPU reference and the shaders share is computed here, once, in float64, and
rounded to float32 where the GPU needs the same bits. See ``docs/ALGORITHM.md``.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .animation import Motion, check_time, motion_of
from .fields import VariationTables, local_design, variation_tables
from .normalization import kernel_radius, noise_sigma

if TYPE_CHECKING:
    from .spec import NoiseSpec

__all__ = [
    "CELLS_PER_RADIUS",
    "DRAWS_PER_IMPULSE",
    "MAX_POISSON_TABLE",
    "NoiseParams",
    "PixelFilter",
    "RegionTable",
    "SampleGrid",
    "check_image_size",
    "check_window",
    "kernel_radius",
    "noise_params",
    "periodic_grid",
    "pixel_centers",
    "pixel_filter",
    "poisson_cdf_table",
    "split_axis",
    "split_coordinates",
    "split_periodic",
]

CELLS_PER_RADIUS = 2
"""Kernel radius in cells: the cell side is ``r / CELLS_PER_RADIUS``."""

DRAWS_PER_IMPULSE = {2: 6, 3: 8}
"""Random draws per impulse: 2D ``px, py, w, region, F, theta``; 3D adds ``pz`` and ``phi``."""

MAX_POISSON_TABLE = 128
"""Largest Poisson CDF table (entries); enough for a mean of 40 impulses per cell."""

_INT32_LIMIT = 2**31 - 1


def poisson_cdf_table(mean: float) -> NDArray[np.float32]:
    """Float32 table of the Poisson CDF, ending at the first entry that rounds to 1.0.

    Parameters
    ----------
    mean : float
        Mean impulse count per cell, > 0.

    Returns
    -------
    cdf : ndarray of float32, shape (K,)
        ``cdf[j] = P(N <= j)``; ``cdf[-1] == 1.0``. The impulse count for a uniform draw
        ``u`` in [0, 1) is ``#{j : cdf[j] <= u}``, at most ``K - 1``.
    """
    if not mean > 0 or not math.isfinite(mean):
        raise ValueError(f"mean: {mean} is out of range; allowed: > 0")
    log_term = -mean  # log P(N = 0)
    total = 0.0
    entries: list[float] = []
    for count in range(MAX_POISSON_TABLE):
        if count > 0:
            log_term += math.log(mean) - math.log(count)
        total += math.exp(log_term)
        rounded = float(np.float32(total))
        if rounded >= 1.0 or count == MAX_POISSON_TABLE - 1:
            entries.append(1.0)
            break
        entries.append(rounded)
    return np.asarray(entries, dtype=np.float32)


@dataclass(frozen=True)
class RegionTable:
    """Per-region sampling constants, in cycles per *cell* and radians.

    Attributes
    ----------
    cumulative : ndarray of float32, shape (R,)
        Cumulative normalised weights; the last entry is 2.0 so the last region catches all.
    fc2_min, fc2_span : ndarray of float64, shape (R,)
        ``Fc_min**2`` and ``Fc_max**2 - Fc_min**2`` with ``Fc = F * s`` (cycles per cell).
    theta_min, theta_span : ndarray of float64, shape (R,)
        Orientation start and span, radians.
    sin_phi_min, sin_phi_span : ndarray of float64, shape (R,)
        Elevation band as ``sin(phi)`` start and span (3D only; zeros in 2D).
    probability : ndarray of float64, shape (R,)
        Normalised region weights.
    """

    cumulative: NDArray[np.float32]
    fc2_min: NDArray[np.float64]
    fc2_span: NDArray[np.float64]
    theta_min: NDArray[np.float64]
    theta_span: NDArray[np.float64]
    sin_phi_min: NDArray[np.float64]
    sin_phi_span: NDArray[np.float64]
    probability: NDArray[np.float64]


@dataclass(frozen=True)
class NoiseParams:
    """Everything needed to evaluate a spec, derived once.

    Attributes
    ----------
    dims : int
        2 (plane) or 3 (solid and surface noise).
    surface : bool
        Setup-free surface noise: 3D impulses whose kernels are evaluated in the tangent
        plane of the shaded point (frequency direction projected and renormalised).
    seed : int
        uint32 seed.
    bandwidth : float
        ``a``, per noise unit.
    radius : float
        Truncation radius ``r = sqrt(-ln t / pi) / a``, noise units.
    cell_size : float
        ``s = r / CELLS_PER_RADIUS``, noise units.
    envelope_rate : float
        ``q`` with envelope ``exp(-q * d2)`` for ``d2`` in cell units: ``-ln(t) / R**2``.
    mean_per_cell : float
        Expected impulses per cell.
    poisson_cdf : ndarray of float32, shape (K,)
    regions : RegionTable
    sigma : float
        Analytic standard deviation of the un-normalised noise (see ``normalization``).
    period_cells : (int, int) or None
        Periodic noise (``view.periodic``): ``k = (k_x, k_y)``, the whole number of cells in
        one period along x and y (cell hashes take the cell coordinates modulo ``k``); None
        when the noise is not periodic.
    period : (float, float) or None
        The period ``P = (x1 - x0, y1 - y0)`` of ``view.window``, noise units (or None).
    cell_scale : (float, float)
        Float32-exact ``c = (P_x / k_x / s, P_y / k_y / s)`` >= 1: the side of a periodic
        cell along x and y in units of the nominal side ``s``. Offsets from an impulse are
        computed in (anisotropic) cell units and multiplied by ``c`` (float32) before the
        truncation test, so that ``d2`` is in units of ``s`` as for non-periodic noise.
        ``(1.0, 1.0)`` when not periodic (then no multiplication is done at all).
    output_profile : str or None
        Mode "phasor" of ``spec.output``: the profile (``"sine"``, ``"square"``,
        ``"triangle"``, ``"sawtooth"``) applied to ``arg Z``, the output value; None for mode
        "gabor" (the value is ``n``). See :mod:`designer.phasor`.
    motion : Motion or None
        The spec's ``animation`` (version 4; :mod:`designer.animation`), None when still.
    time : float
        The frame evaluated, seconds (0: the still noise, bit for bit); see :meth:`at_time`.
    """

    dims: int
    surface: bool
    seed: int
    bandwidth: float
    truncation: float
    impulses_per_kernel: float
    radius: float
    cell_size: float
    envelope_rate: float
    mean_per_cell: float
    poisson_cdf: NDArray[np.float32]
    regions: RegionTable
    sigma: float
    period_cells: tuple[int, int] | None = None
    period: tuple[float, float] | None = None
    cell_scale: tuple[float, float] = (1.0, 1.0)
    output_profile: str | None = None
    variation: VariationTables | None = None
    motion: Motion | None = None
    time: float = 0.0

    def at_time(self, time: float | None) -> NoiseParams:
        """These parameters at another frame time.

        Parameters
        ----------
        time : float or None
            Seconds (finite); None keeps the current time.

        Returns
        -------
        NoiseParams
            ``self`` when the time is unchanged, else a copy with ``time`` replaced.
        """
        if time is None:
            return self
        value = check_time(time)
        return self if value == self.time else dataclasses.replace(self, time=value)

    @property
    def draws_per_impulse(self) -> int:
        """Random draws consumed by one impulse."""
        return DRAWS_PER_IMPULSE[self.dims]

    @property
    def periodic(self) -> bool:
        """True for periodic (tileable) noise."""
        return self.period_cells is not None

    def axis_cell_size(self, axis: int) -> float:
        """Cell side along ``axis`` (0 = x, 1 = y, 2 = z), noise units: ``P / k`` for a
        periodic axis, else the nominal ``s``.

        Parameters
        ----------
        axis : int
            0, 1 or 2.

        Returns
        -------
        float
        """
        if self.period is not None and self.period_cells is not None and axis < 2:
            return self.period[axis] / self.period_cells[axis]
        return self.cell_size


def _region_table(spec: NoiseSpec, cell_size: float) -> RegionTable:
    weights = np.array([region.weight for region in spec.regions], dtype=np.float64)
    probability = weights / weights.sum()
    cumulative = np.cumsum(probability).astype(np.float32)
    cumulative[-1] = 2.0
    f_min = np.array([region.frequency[0] for region in spec.regions]) * cell_size
    f_max = np.array([region.frequency[1] for region in spec.regions]) * cell_size
    theta = np.radians(np.array([region.orientation for region in spec.regions], dtype=float))
    phi = np.radians(np.array([region.elevation for region in spec.regions], dtype=float))
    return RegionTable(
        cumulative=cumulative,
        fc2_min=f_min**2,
        fc2_span=f_max**2 - f_min**2,
        theta_min=theta[:, 0],
        theta_span=theta[:, 1] - theta[:, 0],
        sin_phi_min=np.sin(phi[:, 0]),
        sin_phi_span=np.sin(phi[:, 1]) - np.sin(phi[:, 0]),
        probability=probability,
    )


def periodic_grid(period: float, cell_size: float) -> tuple[int, float]:
    """Cells per period and their side in units of the nominal side, for one periodic axis.

    Parameters
    ----------
    period : float
        ``P``, noise units; at least two nominal cells (the spec refuses smaller periods).
    cell_size : float
        Nominal cell side ``s`` (``r / CELLS_PER_RADIUS``), noise units.

    Returns
    -------
    cells : int
        ``k = floor(P / s)`` (at least 2), so the periodic side ``P / k`` is >= ``s`` and the
        ``(2 * CELLS_PER_RADIUS + 1)`` neighbourhood still reaches every impulse within ``r``.
    scale : float
        ``float32(P / k / s)``, at least 1.0 (the multiplier of cell-unit offsets).
    """
    if not (math.isfinite(period) and period > 0):
        raise ValueError(f"period: {period} is out of range; allowed: > 0")
    cells = max(2, math.floor(period / cell_size))
    if period / cells < cell_size and cells > 2:  # floor rounded up: keep the side >= s
        cells -= 1
    scale = max(1.0, float(np.float32(period / cells / cell_size)))
    return cells, scale


def noise_params(spec: NoiseSpec, *, periodic: bool | None = None) -> NoiseParams:
    """Derive the evaluation parameters of ``spec``.

    Parameters
    ----------
    spec : NoiseSpec
    periodic : bool, optional
        Override ``spec.view.periodic`` (e.g. False for the material preview, which maps
        noise onto meshes without the periodic grid); default the spec's.

    Returns
    -------
    params : NoiseParams
    """
    dims = 2 if spec.dimension == "2d" else 3
    kernel = spec.kernel
    envelope_rate = -math.log(kernel.truncation) / CELLS_PER_RADIUS**2
    variation = None
    if getattr(spec, "has_variation", False):
        variation = variation_tables(spec, noise_sigma(spec), envelope_rate)
        if variation is None:  # constant fields: the frozen design, exactly
            frozen = local_design(spec, (0.0, 0.0))
            assert frozen is not None
            spec = frozen
    radius = kernel_radius(kernel.bandwidth, kernel.truncation)
    cell_size = radius / CELLS_PER_RADIUS
    if dims == 2:
        mean_per_cell = kernel.impulses_per_kernel / (math.pi * CELLS_PER_RADIUS**2)
    else:
        mean_per_cell = kernel.impulses_per_kernel / (4.0 / 3.0 * math.pi * CELLS_PER_RADIUS**3)
    period_cells: tuple[int, int] | None = None
    period: tuple[float, float] | None = None
    cell_scale = (1.0, 1.0)
    view = getattr(spec, "view", None)  # stand-in specs without a view are not periodic
    if bool(getattr(view, "periodic", False)) if periodic is None else periodic:
        assert view is not None
        period = view.period
        (k_x, c_x), (k_y, c_y) = (periodic_grid(side, cell_size) for side in period)
        period_cells, cell_scale = (k_x, k_y), (c_x, c_y)
        # impulses per cell: lambda times the (larger) cell area, exact ratios of the sides
        mean_per_cell *= (period[0] / k_x / cell_size) * (period[1] / k_y / cell_size)
    return NoiseParams(
        dims=dims,
        surface=spec.dimension == "surface",
        seed=spec.seed,
        bandwidth=kernel.bandwidth,
        truncation=kernel.truncation,
        impulses_per_kernel=kernel.impulses_per_kernel,
        radius=radius,
        cell_size=cell_size,
        envelope_rate=envelope_rate,
        mean_per_cell=mean_per_cell,
        poisson_cdf=poisson_cdf_table(mean_per_cell),
        regions=_region_table(spec, cell_size),
        sigma=noise_sigma(spec),
        period_cells=period_cells,
        period=period,
        cell_scale=cell_scale,
        output_profile=_output_profile(spec),
        variation=variation,
        motion=motion_of(spec, period),
    )


def _output_profile(spec: NoiseSpec) -> str | None:
    """The phasor profile of ``spec.output``, None for mode "gabor" (or a stand-in spec
    without an output)."""
    output = getattr(spec, "output", None)
    if output is None or getattr(output, "mode", "gabor") != "phasor":
        return None
    return str(output.profile)


def split_coordinates(
    coordinates: ArrayLike, cell_size: float
) -> tuple[NDArray[np.int64], NDArray[np.float32]]:
    """Split noise-unit coordinates into integer cells and float32 fractions.

    Parameters
    ----------
    coordinates : array_like of float, any shape
        Coordinates along one or more axes, noise units (float64 precision is kept).
    cell_size : float
        Cell side ``s``, noise units.

    Returns
    -------
    cells : ndarray of int64, same shape
        ``floor(x / s)``, guaranteed to fit in int32.
    fractions : ndarray of float32, same shape
        ``float32(x / s - cell)`` in [0, 1).

    Raises
    ------
    ValueError
        If a coordinate is not finite or its cell index does not fit in int32.
    """
    scaled = np.asarray(coordinates, dtype=np.float64) / cell_size
    if not np.all(np.isfinite(scaled)):
        raise ValueError("coordinates: must be finite")
    cells_float = np.floor(scaled)
    if np.any(np.abs(cells_float) > _INT32_LIMIT - 2 * CELLS_PER_RADIUS - 1):
        limit = (_INT32_LIMIT - 2 * CELLS_PER_RADIUS - 1) * cell_size
        raise ValueError(
            f"coordinates: |x| must stay below {limit:.6g} noise units for this bandwidth"
        )
    cells = cells_float.astype(np.int64)
    fractions = (scaled - cells_float).astype(np.float32)
    wrapped = fractions >= np.float32(1.0)
    fractions[wrapped] = 0.0
    cells[wrapped] += 1
    return cells, fractions


def split_periodic(
    coordinates: ArrayLike, period: float, cells_per_period: int
) -> tuple[NDArray[np.int64], NDArray[np.float32]]:
    """Split coordinates of a periodic axis into integer cells and float32 fractions.

    The coordinate is first reduced exactly to ``x mod P`` in ``[0, P)`` (``fmod`` is exact;
    a negative remainder gets ``P`` added, rounded once), and the fraction is computed from
    that alone. So ``x`` and ``x + i P`` get bit-identical fractions whenever ``x + i P`` is
    itself exactly representable, and precision does not degrade far from the origin.

    Parameters
    ----------
    coordinates : array_like of float, any shape
        Noise-unit coordinates (float64).
    period : float
        ``P``, noise units.
    cells_per_period : int
        ``k``; the cell side is ``P / k``.

    Returns
    -------
    cells : ndarray of int64, same shape
        Unwrapped cell index ``m k + c`` (``m`` the period, ``c`` in ``0 .. k``); consecutive
        samples get consecutive cells across period edges. Hash it modulo ``k``.
    fractions : ndarray of float32, same shape
        Position inside the cell, cell units, in [0, 1).
    """
    values = np.asarray(coordinates, dtype=np.float64)
    if not np.all(np.isfinite(values)):
        raise ValueError("coordinates: must be finite")
    remainder = np.fmod(values, period)
    remainder = np.where(remainder < 0.0, remainder + period, remainder)
    remainder = np.where(remainder >= period, 0.0, remainder)
    period_index = np.round((values - remainder) / period)
    if np.any(np.abs(period_index) * cells_per_period > _INT32_LIMIT - 4 * cells_per_period):
        raise ValueError("coordinates: too many periods from the origin for int32 cells")
    scaled = remainder / (period / cells_per_period)
    cells_float = np.floor(scaled)
    cells = cells_float.astype(np.int64)
    fractions = (scaled - cells_float).astype(np.float32)
    wrapped = fractions >= np.float32(1.0)
    fractions[wrapped] = 0.0
    cells[wrapped] += 1
    return period_index.astype(np.int64) * cells_per_period + cells, fractions


def split_axis(
    params: NoiseParams, axis: int, coordinates: ArrayLike
) -> tuple[NDArray[np.int64], NDArray[np.float32]]:
    """Cells and fractions of coordinates along one axis of ``params``' cell grid.

    :func:`split_periodic` on a periodic axis (x or y of periodic noise), else
    :func:`split_coordinates` with the nominal cell side.

    Parameters
    ----------
    params : NoiseParams
    axis : int
        0 (x), 1 (y) or 2 (z).
    coordinates : array_like of float
        Noise units.

    Returns
    -------
    cells : ndarray of int64
    fractions : ndarray of float32
    """
    if params.period is not None and params.period_cells is not None and axis < 2:
        return split_periodic(coordinates, params.period[axis], params.period_cells[axis])
    return split_coordinates(coordinates, params.cell_size)


def pixel_centers(
    window: tuple[float, float, float, float], width: int, height: int
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Noise-unit coordinates of pixel centres (contract: Images).

    Parameters
    ----------
    window : (x0, y0, x1, y1)
        Region of the plane shown, noise units.
    width, height : int
        Image size W x H in pixels.

    Returns
    -------
    x : ndarray of float64, shape (W,)
        ``x0 + (c + 0.5) (x1 - x0) / W`` for column c.
    y : ndarray of float64, shape (H,)
        ``y1 - (r + 0.5) (y1 - y0) / H`` for row r (row 0 at the top, y up).
    """
    x0, y0, x1, y1 = (float(value) for value in window)
    columns = np.arange(width, dtype=np.float64)
    rows = np.arange(height, dtype=np.float64)
    return x0 + (columns + 0.5) * (x1 - x0) / width, y1 - (rows + 0.5) * (y1 - y0) / height


@dataclass(frozen=True)
class PixelFilter:
    """The Gaussian pixel filter of an anti-aliased render, in the terms the kernels need.

    The contract's filter has standard deviation ``h / 2`` along each image axis (``h`` the
    pixel spacing). Convolving a kernel ``exp(-q d^2) cos(2 pi <f, d>)`` (cell units) with it
    gives, per filtered axis, ``sqrt(m) exp(-pi^2 f^2 (1 - m) / q) exp(-q m d^2)
    cos(2 pi m f d)`` with ``m = 1 / (1 + 2 q sigma^2)`` (``docs/ALGORITHM.md``, "Anti-aliasing").
    The filtered kernel is truncated where its own envelope falls to ``t``:
    ``m_x dx^2 + m_y dy^2 (+ dz^2) < R^2``.

    Attributes
    ----------
    sigma : (float, float)
        Filter standard deviation along x and y, nominal cell units (``h / 2 / s``).
    shrink : (float, float)
        Float32-exact ``m = 1 / (1 + 2 q sigma^2)`` along x and y, in (0, 1]: the factor of
        the envelope rate and of the frequency. The CPU and the shaders use these same bits.
    reach : (int, int)
        Cell offsets to visit along x and y (``-reach .. reach``): ``ceil(R / sqrt(m))`` cells
        of the nominal side (2 when unfiltered), enough for every impulse whose filtered
        envelope exceeds ``t`` (periodic cells are at least as wide, so also enough there).
    """

    sigma: tuple[float, float]
    shrink: tuple[float, float]
    reach: tuple[int, int]

    def amplitude(
        self, frequency: NDArray[np.float64], envelope_rate: float
    ) -> NDArray[np.float64]:
        """Amplitude factor of filtered kernels.

        Parameters
        ----------
        frequency : ndarray of float64, shape (K, D)
            Impulse frequency vectors, cycles per nominal cell (only x and y are filtered).
        envelope_rate : float
            ``q`` of :class:`NoiseParams`.

        Returns
        -------
        factor : ndarray of float64, shape (K,)
            ``prod_axis sqrt(m) exp(-pi^2 f_axis^2 (1 - m) / q)`` over x and y.
        """
        m_x, m_y = (float(value) for value in self.shrink)
        exponent = (frequency[:, 0] ** 2 * (1.0 - m_x) + frequency[:, 1] ** 2 * (1.0 - m_y)) * (
            math.pi**2 / envelope_rate
        )
        return math.sqrt(m_x * m_y) * np.exp(-exponent)


def pixel_filter(params: NoiseParams, spacing: tuple[float, float]) -> PixelFilter:
    """The contract's anti-aliasing filter for pixels of the given spacing.

    Parameters
    ----------
    params : NoiseParams
    spacing : (float, float)
        Pixel spacing ``(h_x, h_y)`` along x and y, noise units (> 0).

    Returns
    -------
    filter : PixelFilter
        Standard deviation ``h / 2`` per axis.
    """
    sigmas = []
    for label, value in zip(("x", "y"), spacing, strict=True):
        if not (math.isfinite(value) and value > 0):
            raise ValueError(f"spacing {label}: {value} is out of range; allowed: > 0")
        sigmas.append(0.5 * value / params.cell_size)
    shrinks = tuple(
        float(np.float32(1.0 / (1.0 + 2.0 * params.envelope_rate * sigma * sigma)))
        for sigma in sigmas
    )
    # ceil(R / sqrt(m)); exactly R = CELLS_PER_RADIUS for m = 1, as unfiltered
    reach = tuple(
        max(CELLS_PER_RADIUS, math.ceil(CELLS_PER_RADIUS / math.sqrt(shrink))) for shrink in shrinks
    )
    return PixelFilter(
        sigma=(sigmas[0], sigmas[1]),
        shrink=(shrinks[0], shrinks[1]),
        reach=(reach[0], reach[1]),
    )


Window = tuple[float, float, float, float]
"""A region of the plane ``(x0, y0, x1, y1)``, noise units."""


def check_image_size(width: int, height: int) -> tuple[int, int]:
    """An image size, checked.

    Parameters
    ----------
    width, height : int
        Pixels, each an integer >= 1.

    Returns
    -------
    (int, int)
        ``(width, height)`` as Python ints.

    Raises
    ------
    ValueError
        Naming the bad one and the allowed range, e.g. ``width: 0 is out of range; allowed:
        integer >= 1``.
    """
    for label, value in (("width", width), ("height", height)):
        if not isinstance(value, int | np.integer) or value < 1:
            raise ValueError(f"{label}: {value!r} is out of range; allowed: integer >= 1")
    return int(width), int(height)


def check_window(spec: NoiseSpec, window: ArrayLike | None) -> Window:
    """The window of a render: ``window``, else ``spec.view.window``; checked.

    Parameters
    ----------
    spec : NoiseSpec
        Its ``view.window`` is the default.
    window : array_like of 4 float, optional
        ``(x0, y0, x1, y1)``, noise units.

    Returns
    -------
    Window
        ``(x0, y0, x1, y1)`` as floats.

    Raises
    ------
    ValueError
        Not 4 numbers, not finite, or ``x0 >= x1`` or ``y0 >= y1``.
    """
    values = spec.view.window if window is None else tuple(float(v) for v in np.ravel(window))
    if len(values) != 4:
        raise ValueError(f"window: expected 4 numbers (x0, y0, x1, y1), got {len(values)}")
    x0, y0, x1, y1 = (float(value) for value in values)
    if not (all(math.isfinite(v) for v in (x0, y0, x1, y1)) and x0 < x1 and y0 < y1):
        raise ValueError(f"window: {[x0, y0, x1, y1]} must be finite with x0 < x1 and y0 < y1")
    return (x0, y0, x1, y1)


@dataclass(frozen=True)
class SampleGrid:
    """Where a render samples the noise: the one spec-to-samples step of every backend.

    The CPU reference (:func:`designer.render_cpu`), the GPU renderer
    (:meth:`designer.gpu.GpuRenderer.render`) and the tiled renders
    (:mod:`designer.scaleout.tiles`) all sample through this, so the same spec, size, window
    and filter give the same sample points everywhere, and a tile of a large render
    (:meth:`crop`) samples exactly the points of the whole image it covers.

    Attributes
    ----------
    params : NoiseParams
        The spec's derived parameters.
    x_centers : ndarray of float64, shape (W,)
        Column centres, noise units (:func:`pixel_centers`).
    y_centers : ndarray of float64, shape (H,)
        Row centres, noise units, row 0 at the top.
    depth : float or None
        The slice ``z = spec.view.z`` of 3D (solid and surface) noise; None in 2D.
    pixel_filter : PixelFilter or None
        The anti-aliasing filter of the whole image's pixel spacing; None for point samples.
    """

    params: NoiseParams
    x_centers: NDArray[np.float64]
    y_centers: NDArray[np.float64]
    depth: float | None
    pixel_filter: PixelFilter | None

    @classmethod
    def of(
        cls,
        spec: NoiseSpec,
        width: int,
        height: int,
        window: ArrayLike | None = None,
        antialias: bool = False,
        params: NoiseParams | None = None,
        time: float | None = None,
    ) -> SampleGrid:
        """The grid of a W x H render of ``spec`` over ``window``.

        Parameters
        ----------
        spec : NoiseSpec
        width, height : int
            Image size in pixels (>= 1).
        window : (x0, y0, x1, y1), optional
            Region shown, noise units; default ``spec.view.window``.
        antialias : bool
            Give the grid the contract's pixel filter (standard deviation half the spacing).
        params : NoiseParams, optional
            ``noise_params(spec)`` when the caller has it cached.
        time : float, optional
            The frame of an animated spec, seconds (:meth:`NoiseParams.at_time`); default
            the params' own (0 for ``noise_params``).

        Returns
        -------
        SampleGrid

        Raises
        ------
        ValueError
            A size or window out of range (the message names it and the allowed range).
        """
        columns, rows = check_image_size(width, height)
        x0, y0, x1, y1 = check_window(spec, window)
        params = (noise_params(spec) if params is None else params).at_time(time)
        x_centers, y_centers = pixel_centers((x0, y0, x1, y1), columns, rows)
        depth = float(spec.view.z) if params.dims == 3 else None
        spacing = ((x1 - x0) / columns, (y1 - y0) / rows)
        filtered = pixel_filter(params, spacing) if antialias else None
        return cls(params, x_centers, y_centers, depth, filtered)

    @property
    def size(self) -> tuple[int, int]:
        """``(W, H)``, pixels."""
        return len(self.x_centers), len(self.y_centers)

    def crop(self, x: int, y: int, columns: int, rows: int) -> SampleGrid:
        """The tile of ``columns x rows`` pixels whose top-left pixel is (column x, row y).

        The tile keeps the whole grid's pixel filter, so tiles put together equal the whole.

        Parameters
        ----------
        x, y : int
            The tile's first column and row in this grid, pixels.
        columns, rows : int
            The tile's size, pixels (cut at the grid's edge).

        Returns
        -------
        SampleGrid
        """
        return SampleGrid(
            self.params,
            self.x_centers[x : x + columns],
            self.y_centers[y : y + rows],
            self.depth,
            self.pixel_filter,
        )
