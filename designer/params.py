"""Parameters derived from a noise spec: cell grid, sampling tables, pixel mapping.

Everything the CPU reference and the shaders share is computed here, once, in float64, and
rounded to float32 where the GPU needs the same bits. See ``docs/ALGORITHM.md``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .normalization import kernel_radius, noise_sigma

if TYPE_CHECKING:
    from .spec import NoiseSpec

__all__ = [
    "CELLS_PER_RADIUS",
    "DRAWS_PER_IMPULSE",
    "MAX_POISSON_TABLE",
    "NoiseParams",
    "RegionTable",
    "kernel_radius",
    "noise_params",
    "pixel_centers",
    "poisson_cdf_table",
    "split_coordinates",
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

    @property
    def draws_per_impulse(self) -> int:
        """Random draws consumed by one impulse."""
        return DRAWS_PER_IMPULSE[self.dims]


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


def noise_params(spec: NoiseSpec) -> NoiseParams:
    """Derive the evaluation parameters of ``spec``.

    Parameters
    ----------
    spec : NoiseSpec

    Returns
    -------
    params : NoiseParams
    """
    dims = 2 if spec.dimension == "2d" else 3
    kernel = spec.kernel
    radius = kernel_radius(kernel.bandwidth, kernel.truncation)
    cell_size = radius / CELLS_PER_RADIUS
    if dims == 2:
        mean_per_cell = kernel.impulses_per_kernel / (math.pi * CELLS_PER_RADIUS**2)
    else:
        mean_per_cell = kernel.impulses_per_kernel / (4.0 / 3.0 * math.pi * CELLS_PER_RADIUS**3)
    return NoiseParams(
        dims=dims,
        surface=spec.dimension == "surface",
        seed=spec.seed,
        bandwidth=kernel.bandwidth,
        truncation=kernel.truncation,
        impulses_per_kernel=kernel.impulses_per_kernel,
        radius=radius,
        cell_size=cell_size,
        envelope_rate=-math.log(kernel.truncation) / CELLS_PER_RADIUS**2,
        mean_per_cell=mean_per_cell,
        poisson_cdf=poisson_cdf_table(mean_per_cell),
        regions=_region_table(spec, cell_size),
        sigma=noise_sigma(spec),
    )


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
