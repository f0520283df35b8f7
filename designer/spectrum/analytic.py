"""The analytic power spectrum of a spec: frequency grids, the quadrature over the region
mixture and :func:`analytic_spectrum` (see :mod:`designer.spectrum`)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import special

from ..normalization import gauss_legendre, impulse_density, noise_variance

if TYPE_CHECKING:
    from ..spec import NoiseSpec


POINTS_PER_CHUNK_BUDGET = 1 << 21  # (grid points or axis length) x (nodes) per chunk
_NODES_PER_WIDTH = 1.0  # quadrature nodes per spectral peak std a / (2 sqrt(pi)) of extent
_MIN_NODES = 8
_MAX_NODES = 512

FloatArray = NDArray[np.float64]


# --------------------------------------------------------------------------------------------
# Grids


def spacing_pair(spacing: float | Sequence[float]) -> tuple[float, float]:
    if np.ndim(spacing) == 0:
        value = float(spacing)  # type: ignore[arg-type]
        pair = (value, value)
    else:
        values = [float(v) for v in spacing]  # type: ignore[union-attr]
        if len(values) != 2:
            raise ValueError(f"spacing: expected (dx, dy), got {len(values)} values")
        pair = (values[0], values[1])
    if not all(math.isfinite(v) and v > 0 for v in pair):
        raise ValueError(f"spacing: {pair} must be finite and > 0")
    return pair


def frequency_grid(
    shape: tuple[int, int], spacing: float | Sequence[float]
) -> tuple[FloatArray, FloatArray]:
    """Fftshifted frequency axes of an image.

    Parameters
    ----------
    shape : (H, W)
        Image shape, pixels (rows, columns).
    spacing : float or (dx, dy)
        Pixel spacing along x (columns) and y (rows), noise units.

    Returns
    -------
    fx : ndarray of float64, shape (W,)
        ``fftshift(fftfreq(W, dx))``, cycles per noise unit, increasing.
    fy : ndarray of float64, shape (H,)
        ``fftshift(fftfreq(H, dy))``, cycles per noise unit, increasing. A spectrum ``S`` on
        this grid is indexed ``S[i, j]`` at ``(fx[j], fy[i])`` with ``fy`` pointing up (+y of
        the noise, although image rows run down).
    """
    height, width = (int(n) for n in shape)
    dx, dy = spacing_pair(spacing)
    fx = np.fft.fftshift(np.fft.fftfreq(width, dx))
    fy = np.fft.fftshift(np.fft.fftfreq(height, dy))
    return fx, fy


def _grid_period(axis: FloatArray) -> float:
    """Sampling rate ``1 / d`` of an fftfreq axis: ``len(axis) * step``."""
    if len(axis) < 2:
        raise ValueError("cannot infer the sampling rate from an axis with < 2 frequencies")
    step = float(axis[1] - axis[0])
    if not np.allclose(np.diff(axis), step, rtol=1e-6, atol=0.0) or step <= 0:
        raise ValueError("frequency axis is not uniform and increasing; pass spacing")
    return len(axis) * step


# --------------------------------------------------------------------------------------------
# Quadrature of the region mixture


@dataclass(frozen=True)
class _Nodes:
    """Quadrature of the (F, direction) distribution of a spec.

    Directional nodes carry a frequency vector; full-turn (isotropic in theta) regions become
    *ring* nodes, whose average over theta is done in closed form (Bessel functions).

    Attributes
    ----------
    vector : ndarray of float64, shape (Q, 2)
        Frequency vector projected on the image plane, ``F w_perp``, cycles per unit.
    vector_weight : ndarray of float64, shape (Q,)
    ring_radius : ndarray of float64, shape (P,)
        ``|F w_perp|`` of a ring (theta uniform over a full turn), cycles per unit.
    ring_weight : ndarray of float64, shape (P,)
        Quadrature weights; with ``vector_weight`` they sum to 1 (mixture included).
    cross : float
        ``E[exp(-2 pi F^2 / a^2)]`` over all nodes (full magnitude ``F``).
    """

    vector: FloatArray
    vector_weight: FloatArray
    ring_radius: FloatArray
    ring_weight: FloatArray
    cross: float

    @property
    def count(self) -> int:
        """Total number of nodes."""
        return len(self.vector_weight) + len(self.ring_weight)


def _dims(spec: NoiseSpec) -> int:
    # surface noise on the plane z = view.z is solid noise whose directions are projected
    # into the plane and renormalised: the slice spectrum of elevation 0 (see spectrum_quadrature)
    return 2 if spec.dimension == "2d" else 3


def _node_count(extent: float, bandwidth: float) -> int:
    """Nodes to integrate a spectral peak (std ``a / (2 sqrt(pi))``) swept over ``extent``."""
    width = bandwidth / (2.0 * math.sqrt(math.pi))
    return int(min(_MAX_NODES, _MIN_NODES + math.ceil(_NODES_PER_WIDTH * extent / width)))


def _gauss_legendre(lo: float, hi: float, count: int) -> tuple[FloatArray, FloatArray]:
    """Nodes and weights (summing to ``hi - lo``) on [lo, hi]."""
    x, w = gauss_legendre(count)
    return lo + 0.5 * (hi - lo) * (x + 1.0), 0.5 * (hi - lo) * w


def spectrum_quadrature(spec: NoiseSpec) -> _Nodes:
    r"""Quadrature nodes for ``E_{F, theta[, phi]}`` over the region mixture.

    Per region: ``F`` with density ``2F / (F_max^2 - F_min^2)`` on [F_min, F_max] (area
    uniform) by Gauss-Legendre *in F* with that weight (smooth, unlike ``sqrt`` of a node in
    ``F^2`` when F_min = 0); ``theta`` uniform by Gauss-Legendre, or exactly (ring nodes) for a
    full turn; solid noise: ``phi`` with density ``cos(phi)`` (``sin(phi)`` uniform),
    Gauss-Legendre in ``phi``; surface noise (the plane z = view.z, normal +z): ``phi = 0``,
    since every direction is projected into the plane with its full F. Node counts grow with
    the extent of the region (radial width, arc length) in spectral peak widths
    ``a / (2 sqrt(pi))``, one node per width plus 8 (~1e-5 accuracy), capped at 512 per axis
    (regions wider than ~500 peak widths lose accuracy); a degenerate side gets one node.
    """
    dims = _dims(spec)
    a = float(spec.kernel.bandwidth)
    weights = np.array([float(region.weight) for region in spec.regions], dtype=np.float64)
    probabilities = weights / weights.sum()
    vectors: list[FloatArray] = [np.zeros((0, 2))]
    vector_weights: list[FloatArray] = [np.zeros(0)]
    radii: list[FloatArray] = [np.zeros(0)]
    ring_weights: list[FloatArray] = [np.zeros(0)]
    cross = 0.0
    for probability, region in zip(probabilities, spec.regions, strict=True):
        if probability <= 0.0:
            continue
        f_min, f_max = (float(v) for v in region.frequency)
        if f_max > f_min:
            f, wf = _gauss_legendre(f_min, f_max, _node_count(f_max - f_min, a))
            wf = wf * 2.0 * f / (f_max**2 - f_min**2)
        else:
            f, wf = np.array([f_min]), np.array([1.0])
        if dims == 3 and spec.dimension == "solid":
            p_min, p_max = (math.radians(float(v)) for v in region.elevation)
            if p_max > p_min:
                phi, wp = _gauss_legendre(p_min, p_max, _node_count(f_max * (p_max - p_min), a))
                wp = wp * np.cos(phi) / (math.sin(p_max) - math.sin(p_min))
            else:
                phi, wp = np.array([p_min]), np.array([1.0])
        else:
            phi, wp = np.array([0.0]), np.array([1.0])
        radius = (f[:, None] * np.cos(phi)[None, :]).ravel()
        weight = probability * (wf[:, None] * wp[None, :]).ravel()
        magnitude = np.repeat(f, len(phi))
        cross += float(np.sum(weight * np.exp(-2.0 * math.pi * magnitude**2 / (a * a))))
        t_min, t_max = (math.radians(float(v)) for v in region.orientation)
        t_span = t_max - t_min
        if t_span >= 2.0 * math.pi * (1.0 - 1e-12):
            radii.append(radius)
            ring_weights.append(weight)
            continue
        if t_span <= 0.0:
            theta, wt = np.array([t_min]), np.array([1.0])
        else:
            theta, wt = _gauss_legendre(t_min, t_max, _node_count(f_max * t_span, a))
            wt = wt / t_span
        rr, tt = np.meshgrid(radius, theta, indexing="ij")
        vectors.append(np.stack([(rr * np.cos(tt)).ravel(), (rr * np.sin(tt)).ravel()], axis=1))
        vector_weights.append((weight[:, None] * wt[None, :]).ravel())
    return _Nodes(
        vector=np.concatenate(vectors),
        vector_weight=np.concatenate(vector_weights),
        ring_radius=np.concatenate(radii),
        ring_weight=np.concatenate(ring_weights),
        cross=cross,
    )


def spectrum_scale(spec: NoiseSpec, normalised: bool) -> tuple[float, float]:
    """``(lambda / 3) c_D`` (divided by the noise variance if normalised) and ``a``."""
    dims = _dims(spec)
    a = float(spec.kernel.bandwidth)
    constant = impulse_density(spec) / 3.0 * 0.5 * (2.0 * a * a) ** (-dims / 2.0)
    if normalised:
        constant /= noise_variance(spec)
    return constant, a


# --------------------------------------------------------------------------------------------
# Analytic spectrum


def analytic_spectrum(
    spec: NoiseSpec,
    fx: ArrayLike,
    fy: ArrayLike,
    normalised: bool = True,
    alias: bool = True,
    spacing: float | Sequence[float] | None = None,
    pixel_filter: Sequence[float] | None = None,
) -> FloatArray:
    """The contract's analytic power spectrum on a grid.

    Parameters
    ----------
    spec : NoiseSpec
        ``dimension`` "2d", "solid" (the spectrum of a planar slice) or "surface" (the plane
        z = view.z with normal +z).
    fx : array_like of float, shape (W,)
        Frequencies along x, cycles per noise unit.
    fy : array_like of float, shape (H,)
        Frequencies along y (up), cycles per noise unit.
    normalised : bool
        Divide by the (truncated) noise variance ``designer.normalization.noise_variance``:
        the spectrum of the unit-variance output ``n``, whose integral over the plane is
        ``contract_variance / noise_variance`` (1.000-1.003 at t = 0.05). Else the spectrum of
        the raw sum ``N``.
    alias : bool
        Periodise as sampling does: sum ``S(f + (kx / dx, ky / dy))`` for ``kx, ky`` in
        ``{-1, 0, 1}``.
    spacing : float or (dx, dy), optional
        Sample spacing for ``alias``, noise units. Default: inferred from the grid assuming
        it is an fftfreq grid (``1 / dx = len(fx) * (fx[1] - fx[0])``).
    pixel_filter : (sigma_x, sigma_y), optional
        Standard deviations of the anti-aliasing filter, noise units (contract:
        Anti-aliasing, ``h / 2``): the spectrum of the filtered render,
        ``S(f) exp(-4 pi^2 (sigma_x^2 f_x^2 + sigma_y^2 f_y^2))`` (before aliasing).

    Returns
    -------
    S : ndarray of float64, shape (H, W)
        ``S[i, j]`` at ``(fx[j], fy[i])``; noise-unit² per (cycle / unit)².

    Notes
    -----
    Accurate to ~1e-5 of the peak value (quadrature; see the tests). Directional nodes are
    evaluated as separable Gaussians (1-D factors and a matrix product), full-turn regions in
    closed form, in chunks of bounded memory.
    """
    fx = np.asarray(fx, dtype=np.float64).ravel()
    fy = np.asarray(fy, dtype=np.float64).ravel()
    constant, a = spectrum_scale(spec, normalised)
    nodes = spectrum_quadrature(spec)
    period_x = period_y = 0.0
    if alias:
        if spacing is None:
            period_x, period_y = _grid_period(fx), _grid_period(fy)
        else:
            dx, dy = spacing_pair(spacing)
            period_x, period_y = 1.0 / dx, 1.0 / dy
    rate = 2.0 * math.pi / (a * a)
    x_shifts = [k * period_x for k in (-1, 0, 1)] if alias else [0.0]
    y_shifts = [k * period_y for k in (-1, 0, 1)] if alias else [0.0]
    sigma_x, sigma_y = (0.0, 0.0) if pixel_filter is None else filter_pair(pixel_filter)
    beta_x, beta_y = 4.0 * math.pi**2 * sigma_x**2, 4.0 * math.pi**2 * sigma_y**2

    def aliased_gaussians(
        axis: FloatArray, centre: FloatArray, shifts: list[float], beta: float
    ) -> FloatArray:
        """``sum_k exp(-rate (axis + shift_k - centre)^2 - beta (axis + shift_k)^2)``, shape
        (len(centre), len(axis)); the second factor is the pixel filter's transfer."""
        out = np.zeros((len(centre), len(axis)))
        for shift in shifts:
            shifted = axis + shift
            out += np.exp(-rate * (shifted[None, :] - centre[:, None]) ** 2 - beta * shifted**2)
        return out

    # cross term and directional peaks are separable Gaussians in fx and fy: the aliased grid
    # sum is a product of 1-D aliased sums, and the node sum a matrix product
    zero = np.zeros(1)
    total = (2.0 * nodes.cross) * (
        aliased_gaussians(fy, zero, y_shifts, beta_y).T
        @ aliased_gaussians(fx, zero, x_shifts, beta_x)
    )
    vx, vy = nodes.vector[:, 0], nodes.vector[:, 1]
    block = max(1, POINTS_PER_CHUNK_BUDGET // max(len(fx), len(fy), 1))
    for start in range(0, len(nodes.vector_weight), block):
        part = slice(start, start + block)
        weight = nodes.vector_weight[part, None]
        for sign in (1.0, -1.0):
            along_x = aliased_gaussians(fx, sign * vx[part], x_shifts, beta_x)
            along_y = aliased_gaussians(fy, sign * vy[part], y_shifts, beta_y)
            total += along_y.T @ (weight * along_x)
    ring, ring_weight = nodes.ring_radius, nodes.ring_weight
    if len(ring_weight):
        # theta average of both peaks, a function of |f| only:
        # 2 exp(-rate (|f| - rho)^2) I0e(2 rate |f| rho), below exp(-2 pi 2.5^2) ~ 1e-17 of
        # the peak beyond 2.5 a of the largest ring. Tabulated on a radial grid of step
        # sigma / 128 (sigma = a / (2 sqrt pi), the peak width) and interpolated linearly:
        # error <= step^2 / 8 max|g''| ~ 1e-5 of the peak.
        reach = 2.5 * a + float(np.max(ring))
        step = a / (2.0 * math.sqrt(math.pi)) / 128.0
        radii = np.arange(0.0, reach + 2.0 * step, step)
        profile = np.zeros(len(radii))
        chunk = max(1, POINTS_PER_CHUNK_BUDGET // len(ring_weight))
        for start in range(0, len(radii), chunk):
            rho = radii[start : start + chunk, None]
            rings = np.exp(-rate * (rho - ring[None, :]) ** 2) * special.i0e(
                2.0 * rate * rho * ring[None, :]
            )
            profile[start : start + chunk] = 2.0 * (rings @ ring_weight)
        for sx in x_shifts:
            for sy in y_shifts:
                modulus = np.hypot(fx[None, :] + sx, fy[:, None] + sy)
                near = modulus < reach
                transfer = np.exp(
                    -4.0
                    * math.pi**2
                    * (sigma_x**2 * (fx[None, :] + sx) ** 2 + sigma_y**2 * (fy[:, None] + sy) ** 2)
                )
                total[near] += np.interp(modulus[near], radii, profile) * transfer[near]
    return (constant / (a * a)) * total


def filter_pair(pixel_filter: Sequence[float]) -> tuple[float, float]:
    """Validated ``(sigma_x, sigma_y)`` of a pixel filter, noise units (>= 0)."""
    values = tuple(float(value) for value in pixel_filter)
    if len(values) != 2 or not all(math.isfinite(v) and v >= 0.0 for v in values):
        raise ValueError(f"pixel_filter: {pixel_filter!r} must be two finite numbers >= 0")
    return values[0], values[1]
