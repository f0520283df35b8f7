r"""Power spectra of Gabor noise: analytic (from a spec) and measured (from an image).

Conventions
-----------
- Frequencies are in **cycles per noise unit**. An image of shape ``(H, W)`` sampled with pixel
  spacing ``(dx, dy)`` noise units has the fftshifted axes ``fx = fftfreq(W, dx)`` and
  ``fy = fftfreq(H, dy)`` (:func:`frequency_grid`), both increasing.
- A spectrum array ``S`` has shape ``(len(fy), len(fx))`` and ``S[i, j]`` is the power at
  ``(fx[j], fy[i])``: **fy increases with the row index** (show it with ``origin="lower"``).
  Image rows run *down* (contract: row 0 is the top, ``y = y1 - (r + 0.5) dy``), so
  :func:`measured_spectrum` flips the rows before transforming; a noise whose impulses all have
  orientation ``theta`` (counter-clockwise from +x) then peaks at ``(F cos theta, F sin theta)``
  and ``-(F cos theta, F sin theta)``.
- Spectra are power spectral *densities*: noise-unit² per (cycle/unit)², so that
  ``S.sum() * dfx * dfy`` is the variance (~1 for the normalised noise).

Analytic spectrum
-----------------
For the contract's kernel (K = 1) and a Poisson process of density ``lambda`` with weights
``w ~ U[-1, 1]``, the spectrum is ``S(f) = lambda (1/3) E[|G(f)|^2]`` with
``G(f) = (exp(-pi |f - F w|^2 / a^2) + exp(-pi |f + F w|^2 / a^2)) / (2 a^2)``, i.e.

.. math:: S(f) = \frac{\lambda}{3} \frac{c_D}{a^2}
          E\left[e^{-2\pi|f - v|^2/a^2} + e^{-2\pi|f + v|^2/a^2}
          + 2 e^{-2\pi(|f|^2 + F^2)/a^2}\right],
          \qquad c_D = \tfrac12 (2a^2)^{-D/2},

where ``v = F w`` (2D). For a 2D slice of solid noise (D = 3) the slice spectrum is the
projection of the 3D spectrum along ``f_z``, which has the same form with ``v = F w_perp``, the
direction projected onto the slice plane (``w_perp = cos(phi) (cos theta, sin theta)``), while
the cross term keeps the full ``F``. The expectation runs over the region mixture, ``(F, theta
[, phi])`` area-uniform in each region, by quadrature (:func:`_quadrature`). The matching
autocorrelation (the inverse transform) is

.. math:: R(d) = \frac{\lambda}{3} c_D e^{-\pi a^2 |d|^2 / 2}
          E\left[\cos(2\pi \langle v, d\rangle) + e^{-2\pi F^2/a^2}\right].

Both use the untruncated kernel; truncation at ``t = 0.05`` changes the spectrum by well under
1 % of its mass (the ``t^2`` envelope tail).

Measured spectrum and the fidelity score
----------------------------------------
:func:`measured_spectrum` is a Welch estimate: Hann-windowed segments (default 64 x 64 pixels,
50 % overlap on both axes, mean removed per segment), averaged periodograms. Its *expectation*
is not the analytic spectrum itself but the spectrum smoothed by the window's spectral kernel
(leakage), periodised by sampling (aliasing) and depressed at DC by the mean removal.
:func:`expected_welch_spectrum` computes that expectation exactly (up to the kernel
truncation) in the lag domain, from the analytic autocorrelation: the sampled autocorrelation
carries the aliasing, the window's autocorrelation the leakage, and the mean removal is a
linear operator whose effect on the second moments is computed in closed form. A correct noise
therefore differs from it only by the estimator's random error.

:func:`fidelity` is the total-variation distance between two spectra, each normalised to sum 1
over the grid: ``0.5 * sum |p - q|``, 0 for identical shapes, 1 for disjoint supports. It
compares shape only (not scale). :func:`spectrum_report` scores a render against its own spec;
read the score as follows (default 64-pixel segments; measured over 20 seeds of each of 7
specs, see :data:`FIDELITY_THRESHOLD`):

- a *correct* noise scores about 0.06 at 256 x 256 (range 0.03 - 0.09), 0.03 at 512 x 512
  (0.016 - 0.052), 0.015 - 0.03 at 1024 x 1024: the Welch estimate's relative error per bin is
  ~``1 / sqrt(K)`` for ``K`` segments, and the score is a power-weighted mean of it, so it
  depends on the image size much more than on the spec;
- a *wrong* theory scores far higher: 0.36 - 0.81 for frequencies off by a factor 1.3, 0.26 -
  0.97 for an orientation off by 30 degrees, 0.10 - 0.46 for a bandwidth off by a factor 2;
  small errors (F x 1.1, 10 degrees, a x 1.3) give 0.03 - 0.56, i.e. are caught only where they
  move the spectrum by more than its width;
- below :data:`FIDELITY_THRESHOLD` (0.15) the spectrum "matches theory".

The verdict needs at least 256 x 256 pixels with 64-pixel segments: at 128 x 128 a correct
noise scores 0.09 - 0.19 (pass ``segment=32`` there: 0.02 - 0.08). Changes that barely alter the
spectrum's shape cannot be seen: scaling the frequencies of a low-pass band ``[0, F]`` with
``F < a`` (0.08 - 0.14), or the bandwidth of an isotropic solid slice, whose spectrum is already
a broad disc (0.10 - 0.12 for a x 2).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import signal, special

from .normalization import gauss_legendre, impulse_density, noise_variance

if TYPE_CHECKING:
    from .spec import NoiseSpec

__all__ = [
    "DEFAULT_SEGMENT",
    "FIDELITY_THRESHOLD",
    "PHASOR_NOTE",
    "SpectrumReport",
    "analytic_autocorrelation",
    "analytic_spectrum",
    "angular_profile",
    "display_extent",
    "display_limits",
    "dominant_orientation",
    "expected_welch_spectrum",
    "fidelity",
    "filtered_variance",
    "frequency_grid",
    "mean_radial_frequency",
    "measured_spectrum",
    "radial_profile",
    "spectral_anisotropy",
    "spectrum_report",
]

PHASOR_NOTE = "phasor output: no verdict (the analytic spectrum is the Gabor noise's, Re Z)"
"""What a spectrum report of a phasor output says instead of a verdict."""

FIDELITY_THRESHOLD = 0.15
"""Largest :func:`fidelity` score (TV distance) for which a measured spectrum "matches theory".

Calibration (``python tests/test_statistics.py`` reproduces it): Welch spectra with 64-pixel
segments of renders of 7 specs (isotropic band, one direction, two-region mixture, low-pass
band, isotropic solid slice, solid slice of a sector and elevation band, Lagae's 2009 demo),
20 seeds each, scored against :func:`expected_welch_spectrum` of the right and of wrong specs:

==================  ======================  ======================
theory              256 x 256               512 x 512
==================  ======================  ======================
correct             0.032 - 0.086           0.016 - 0.052
frequency x 1.3     0.36 - 0.81 (a)         0.36 - 0.80 (a)
rotated 30 degrees  0.27 - 0.97 (b)         0.26 - 0.97 (b)
bandwidth x 2       0.11 - 0.46             0.10 - 0.46
==================  ======================  ======================

(a) except the low-pass band [0, 4] with a = 8, whose shape hardly changes: 0.08 - 0.14.
(b) anisotropic specs only.

The worst correct score at 256 x 256 (0.086, Lagae's demo, whose seed-to-seed spread is 0.017;
the other specs spread by <= 0.008) is ~4 of its standard deviations below 0.15, and the gross
mismatches score >= 0.26, so 0.15 separates them for images of 256 x 256 or more.
"""

DEFAULT_SEGMENT = 64
"""Default Welch segment side, pixels."""

_POINTS_PER_CHUNK_BUDGET = 1 << 21  # (grid points or axis length) x (nodes) per chunk
_NODES_PER_WIDTH = 1.0  # quadrature nodes per spectral peak std a / (2 sqrt(pi)) of extent
_MIN_NODES = 8
_MAX_NODES = 512

FloatArray = NDArray[np.float64]


# --------------------------------------------------------------------------------------------
# Grids


def _spacing_pair(spacing: float | Sequence[float]) -> tuple[float, float]:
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
    dx, dy = _spacing_pair(spacing)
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
    # into the plane and renormalised: the slice spectrum of elevation 0 (see _quadrature)
    return 2 if spec.dimension == "2d" else 3


def _node_count(extent: float, bandwidth: float) -> int:
    """Nodes to integrate a spectral peak (std ``a / (2 sqrt(pi))``) swept over ``extent``."""
    width = bandwidth / (2.0 * math.sqrt(math.pi))
    return int(min(_MAX_NODES, _MIN_NODES + math.ceil(_NODES_PER_WIDTH * extent / width)))


def _gauss_legendre(lo: float, hi: float, count: int) -> tuple[FloatArray, FloatArray]:
    """Nodes and weights (summing to ``hi - lo``) on [lo, hi]."""
    x, w = gauss_legendre(count)
    return lo + 0.5 * (hi - lo) * (x + 1.0), 0.5 * (hi - lo) * w


def _quadrature(spec: NoiseSpec) -> _Nodes:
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


def _scale(spec: NoiseSpec, normalised: bool) -> tuple[float, float]:
    """``(lambda / 3) c_D`` (divided by the noise variance if normalised) and ``a``."""
    dims = _dims(spec)
    a = float(spec.kernel.bandwidth)
    constant = impulse_density(spec) / 3.0 * 0.5 * (2.0 * a * a) ** (-dims / 2.0)
    if normalised:
        constant /= noise_variance(spec)
    return constant, a


# --------------------------------------------------------------------------------------------
# Analytic spectrum and autocorrelation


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
    constant, a = _scale(spec, normalised)
    nodes = _quadrature(spec)
    period_x = period_y = 0.0
    if alias:
        if spacing is None:
            period_x, period_y = _grid_period(fx), _grid_period(fy)
        else:
            dx, dy = _spacing_pair(spacing)
            period_x, period_y = 1.0 / dx, 1.0 / dy
    rate = 2.0 * math.pi / (a * a)
    x_shifts = [k * period_x for k in (-1, 0, 1)] if alias else [0.0]
    y_shifts = [k * period_y for k in (-1, 0, 1)] if alias else [0.0]
    sigma_x, sigma_y = (0.0, 0.0) if pixel_filter is None else _filter_pair(pixel_filter)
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
    block = max(1, _POINTS_PER_CHUNK_BUDGET // max(len(fx), len(fy), 1))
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
        chunk = max(1, _POINTS_PER_CHUNK_BUDGET // len(ring_weight))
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


def _filter_pair(pixel_filter: Sequence[float]) -> tuple[float, float]:
    """Validated ``(sigma_x, sigma_y)`` of a pixel filter, noise units (>= 0)."""
    values = tuple(float(value) for value in pixel_filter)
    if len(values) != 2 or not all(math.isfinite(v) and v >= 0.0 for v in values):
        raise ValueError(f"pixel_filter: {pixel_filter!r} must be two finite numbers >= 0")
    return values[0], values[1]


_RING_EXPANSION = 128
"""Theta nodes (trapezoid over a full turn, spectrally exact for smooth periodic integrands)
replacing a ring node when an anisotropic pixel filter breaks its rotational symmetry."""


def analytic_autocorrelation(
    spec: NoiseSpec,
    dx: ArrayLike,
    dy: ArrayLike,
    normalised: bool = True,
    pixel_filter: Sequence[float] | None = None,
) -> FloatArray:
    """Analytic autocorrelation ``R(d) = E[n(x) n(x + d)]`` on a grid of lags.

    Parameters
    ----------
    spec : NoiseSpec
        "2d", "solid" or "surface" (lags within a planar slice).
    dx : array_like of float, shape (W,)
        Lags along x, noise units.
    dy : array_like of float, shape (H,)
        Lags along y (up), noise units.
    normalised : bool
        As in :func:`analytic_spectrum` (``R(0)`` is then ~1).
    pixel_filter : (sigma_x, sigma_y), optional
        Anti-aliasing filter standard deviations, noise units: the autocorrelation of the
        filtered noise, ``R`` convolved with the filter's autocorrelation (a Gaussian of
        twice its covariance). Per quadrature node that is again a Gaussian times a cosine:
        along an axis with ``m = 1 / (1 + 2 pi sigma^2 a^2)`` the envelope rate is multiplied
        by ``m``, the node frequency ``v`` by ``m``, and the amplitude by
        ``sqrt(m) exp(-2 pi v^2 (1 - m) / a^2)`` (``docs/ALGORITHM.md``, "Anti-aliasing").

    Returns
    -------
    R : ndarray of float64, shape (H, W)
        ``R[i, j]`` at lag ``(dx[j], dy[i])``; the inverse Fourier transform of
        :func:`analytic_spectrum` (unaliased, with the same ``pixel_filter``).
    """
    dx = np.asarray(dx, dtype=np.float64).ravel()
    dy = np.asarray(dy, dtype=np.float64).ravel()
    constant, a = _scale(spec, normalised)
    nodes = _quadrature(spec)
    m_x = m_y = 1.0
    if pixel_filter is not None:
        sigma_x, sigma_y = _filter_pair(pixel_filter)
        m_x = 1.0 / (1.0 + 2.0 * math.pi * sigma_x**2 * a * a)
        m_y = 1.0 / (1.0 + 2.0 * math.pi * sigma_y**2 * a * a)
    vectors, vector_weights = nodes.vector, nodes.vector_weight
    ring_radius, ring_weight = nodes.ring_radius, nodes.ring_weight
    if m_x != m_y and len(ring_weight):  # the filter breaks the rings' symmetry: expand them
        theta = 2.0 * math.pi * np.arange(_RING_EXPANSION) / _RING_EXPANSION
        rr, tt = np.meshgrid(ring_radius, theta, indexing="ij")
        ring_vectors = np.stack([(rr * np.cos(tt)).ravel(), (rr * np.sin(tt)).ravel()], axis=1)
        vectors = np.concatenate([vectors, ring_vectors])
        vector_weights = np.concatenate(
            [vector_weights, np.repeat(ring_weight / _RING_EXPANSION, _RING_EXPANSION)]
        )
        ring_radius, ring_weight = ring_radius[:0], ring_weight[:0]
    damping = 2.0 * math.pi / (a * a)  # amplitude exp(-damping v^2 (1 - m)) per axis
    amplitude = np.sqrt(m_x * m_y) * np.exp(
        -damping * (vectors[:, 0] ** 2 * (1.0 - m_x) + vectors[:, 1] ** 2 * (1.0 - m_y))
    )
    total = np.full((len(dy), len(dx)), nodes.cross * math.sqrt(m_x * m_y))
    # cos(2 pi (vx dx + vy dy)) = Re(exp(2 pi i vx dx) exp(2 pi i vy dy)): a matrix product
    block = max(1, _POINTS_PER_CHUNK_BUDGET // max(len(dx), len(dy), 1))
    for start in range(0, len(vector_weights), block):
        part = slice(start, start + block)
        along_x = np.exp(2j * math.pi * m_x * vectors[part, 0, None] * dx[None, :])
        along_y = np.exp(2j * math.pi * m_y * vectors[part, 1, None] * dy[None, :])
        weight = (vector_weights[part] * amplitude[part])[:, None]
        total += (along_y.T @ (weight * along_x)).real
    distance = np.hypot(dx[None, :], dy[:, None])
    if len(ring_weight):  # m_x == m_y: the filtered rings are rings of radius m rho
        ring_amplitude = ring_weight * m_x * np.exp(-damping * ring_radius**2 * (1.0 - m_x))
        flat_distance, flat = distance.ravel(), total.ravel()
        chunk = max(1, _POINTS_PER_CHUNK_BUDGET // len(ring_weight))
        for start in range(0, len(flat), chunk):
            part = slice(start, start + chunk)
            argument = 2.0 * math.pi * m_x * flat_distance[part, None] * ring_radius[None, :]
            flat[part] += special.j0(argument) @ ring_amplitude
    envelope = np.exp(-0.5 * math.pi * a * a * (m_x * dx[None, :] ** 2 + m_y * dy[:, None] ** 2))
    return constant * envelope * total


def filtered_variance(
    spec: NoiseSpec, pixel_filter: Sequence[float], normalised: bool = True
) -> float:
    """Variance of the anti-aliased noise: the integral of the filtered spectrum.

    Parameters
    ----------
    spec : NoiseSpec
    pixel_filter : (sigma_x, sigma_y)
        Filter standard deviations, noise units (``h / 2`` for pixel spacing ``h``).
    normalised : bool
        Of the output ``n`` (divided by the *unfiltered* noise variance, as renders are),
        else of the raw sum.

    Returns
    -------
    variance : float
        ``R(0)`` of :func:`analytic_autocorrelation` with the filter; 1.000-1.003 for a zero
        filter (the contract's untruncated integral over the truncated variance), falling to
        0 for a noise far above the filter's cut-off.
    """
    return float(analytic_autocorrelation(spec, [0.0], [0.0], normalised, pixel_filter)[0, 0])


_CORRELATION_CUTOFF = math.sqrt(2.0 * math.log(1e12) / math.pi)
"""Lag, in units of 1/a, beyond which the autocorrelation envelope is below 1e-12."""


def _lag_correlation(
    spec: NoiseSpec,
    lags_x: NDArray[np.floating],
    lags_y: NDArray[np.floating],
    normalised: bool,
    pixel_filter: Sequence[float] | None = None,
) -> FloatArray:
    """``R`` on a lag grid, periodised over ``spec.view.period`` when the noise is periodic."""
    if not spec.view.periodic:
        return analytic_autocorrelation(spec, lags_x, lags_y, normalised, pixel_filter)
    period_x, period_y = spec.view.period
    reach = _CORRELATION_CUTOFF / spec.kernel.bandwidth
    total = np.zeros((len(lags_y), len(lags_x)))
    shifts_x = _periodic_shifts(lags_x, period_x, reach)
    shifts_y = _periodic_shifts(lags_y, period_y, reach)
    for shift_y in shifts_y:
        for shift_x in shifts_x:
            total += analytic_autocorrelation(
                spec,
                lags_x + shift_x * period_x,
                lags_y + shift_y * period_y,
                normalised,
                pixel_filter,
            )
    return total


def _periodic_shifts(lags: NDArray[np.floating], period: float, reach: float) -> list[int]:
    """Integers i for which some ``|lag + i P|`` is below ``reach``."""
    low = math.floor((-reach - float(lags.max())) / period)
    high = math.ceil((reach - float(lags.min())) / period)
    return [
        shift
        for shift in range(low, high + 1)
        if float(np.min(np.abs(lags + shift * period))) < reach
    ]


def _hann(length: int) -> FloatArray:
    """Periodic (DFT-even) Hann window; all ones for length 1."""
    if length == 1:
        return np.ones(1)
    return np.asarray(signal.get_window("hann", length, fftbins=True), dtype=np.float64)


def _segment_shape(shape: tuple[int, int], segment: int | None) -> tuple[int, int]:
    height, width = shape
    if segment is None:
        return height, width
    if int(segment) < 2:
        raise ValueError(f"segment: {segment} is out of range; allowed: >= 2 or None")
    return min(int(segment), height), min(int(segment), width)


def expected_welch_spectrum(
    spec: NoiseSpec,
    segment_shape: tuple[int, int],
    spacing: float | Sequence[float],
    normalised: bool = True,
    pixel_filter: Sequence[float] | None = None,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Expectation of :func:`measured_spectrum` for a noise that follows ``spec``.

    Exact for the untruncated kernel: leakage of the Hann window, aliasing of the sampling and
    the per-segment mean removal are all included (see the module docstring), so a correct
    noise differs from it only by the estimator's random error.

    Periodic noise (``spec.view.periodic``, period ``P``): the same impulses wrap around, so
    the autocorrelation is the periodised ``R_P(d) = sum_ij R(d + (i P_x, j P_y))`` and the
    spectrum lives on the lattice ``1/P`` (``S(f)`` sampled at ``(k/P_x, l/P_y)``, divided by
    ``P_x P_y``). The expectation is computed from ``R_P``, so it stays exact for any period
    (for periods of a few kernel radii ``R_P = R`` over a segment's lags anyway).

    Parameters
    ----------
    spec : NoiseSpec
    segment_shape : (My, Mx)
        Welch segment shape, pixels (rows, columns), as used by :func:`measured_spectrum`.
    spacing : float or (dx, dy)
        Pixel spacing, noise units.
    normalised : bool
        As in :func:`analytic_spectrum`.
    pixel_filter : (sigma_x, sigma_y), optional
        Of an anti-aliased render (noise units); see :func:`analytic_autocorrelation`.

    Returns
    -------
    fx : ndarray of float64, shape (Mx,)
    fy : ndarray of float64, shape (My,)
    S : ndarray of float64, shape (My, Mx)
        Expected Welch estimate, fftshifted, ``S[i, j]`` at ``(fx[j], fy[i])``.
    """
    rows, cols = (int(n) for n in segment_shape)
    dx, dy = _spacing_pair(spacing)
    lag_x = np.arange(-(cols - 1), cols)
    lag_y = np.arange(-(rows - 1), rows)
    correlation = _lag_correlation(spec, lag_x * dx, lag_y * dy, normalised, pixel_filter)
    wx, wy = _hann(cols), _hann(rows)
    window = wy[:, None] * wx[None, :]
    # E|X_k|^2 = sum over lags of R(tau) c_w(tau) exp(-2 pi i k tau / M): fold the lags mod M
    window_corr = np.correlate(wy, wy, "full")[:, None] * np.correlate(wx, wx, "full")[None, :]
    folded = np.zeros((rows, cols))
    np.add.at(
        folded,
        (np.mod(lag_y, rows)[:, None], np.mod(lag_x, cols)[None, :]),
        correlation * window_corr,
    )
    power = np.fft.fft2(folded).real
    # mean removal: Y = w (x - m), m the segment mean
    count = rows * cols
    rho = signal.fftconvolve(correlation, np.ones((rows, cols)), mode="valid") / count  # E[x_n m]
    mean_power = float(rho.mean())  # E[m^2]
    cross = np.fft.fft2(window * rho)  # E[X_k m]
    transfer = np.fft.fft2(window)  # H_k
    power = power - 2.0 * (np.conj(transfer) * cross).real + np.abs(transfer) ** 2 * mean_power
    spectrum = np.fft.fftshift(np.maximum(power, 0.0)) * dx * dy / float(np.sum(window**2))
    fx, fy = frequency_grid((rows, cols), (dx, dy))
    return fx, fy, spectrum


# --------------------------------------------------------------------------------------------
# Measured spectrum


def measured_spectrum(
    image: ArrayLike,
    spacing: float | Sequence[float],
    segment: int | None = DEFAULT_SEGMENT,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Welch estimate of the power spectrum of an image.

    Parameters
    ----------
    image : array_like of float, shape (H, W)
        Image as rendered (row 0 at the top).
    spacing : float or (dx, dy)
        Pixel spacing along x (columns) and y (rows), noise units.
    segment : int or None
        Segment side in pixels (clipped to the image size); None: one segment, the whole image
        (a Hann-windowed periodogram). Segments overlap by half on both axes (the last rows or
        columns are left out when the image does not tile exactly).

    Returns
    -------
    fx : ndarray of float64, shape (Mx,)
    fy : ndarray of float64, shape (My,)
        Fftshifted frequency axes of the segment, cycles per noise unit (:func:`frequency_grid`).
    S : ndarray of float64, shape (My, Mx)
        Power spectral density, ``S[i, j]`` at ``(fx[j], fy[i])`` (fy up). Normalised so that
        ``S.sum() * dfx * dfy`` equals the variance for white noise (Parseval with the window's
        power ``sum(w^2)``).
    """
    data = np.asarray(image, dtype=np.float64)
    if data.ndim != 2:
        raise ValueError(f"image: expected a 2-D array, got shape {data.shape}")
    if not np.all(np.isfinite(data)):
        raise ValueError("image: must be finite")
    dx, dy = _spacing_pair(spacing)
    data = data[::-1]  # row index increasing with y
    rows, cols = _segment_shape(data.shape, segment)
    step_y, step_x = max(1, rows // 2), max(1, cols // 2)
    window = _hann(rows)[:, None] * _hann(cols)[None, :]
    starts_y = range(0, data.shape[0] - rows + 1, step_y)
    starts_x = np.arange(0, data.shape[1] - cols + 1, step_x)
    views = np.lib.stride_tricks.sliding_window_view(data, (rows, cols))
    power = np.zeros((rows, cols))
    for start in starts_y:
        segments = views[start, starts_x]  # (nx, rows, cols)
        segments = segments - segments.mean(axis=(1, 2), keepdims=True)
        power += np.sum(np.abs(np.fft.fft2(segments * window)) ** 2, axis=0)
    power /= len(starts_y) * len(starts_x)
    spectrum = np.fft.fftshift(power) * dx * dy / float(np.sum(window**2))
    fx, fy = frequency_grid((rows, cols), (dx, dy))
    return fx, fy, spectrum


# --------------------------------------------------------------------------------------------
# Summaries


def _polar(fx: ArrayLike, fy: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
    gx, gy = np.meshgrid(np.asarray(fx, dtype=np.float64), np.asarray(fy, dtype=np.float64))
    return gx, gy, np.hypot(gx, gy)


def _check_spectrum(fx: ArrayLike, fy: ArrayLike, spectrum: ArrayLike) -> FloatArray:
    values = np.asarray(spectrum, dtype=np.float64)
    expected = (np.size(fy), np.size(fx))
    if values.shape != expected:
        raise ValueError(
            f"spectrum: shape {values.shape} does not match (len(fy), len(fx)) = {expected}"
        )
    return values


def _edges(bins: int | ArrayLike, lo: float, hi: float) -> FloatArray:
    if np.ndim(bins) == 0:
        count = int(bins)  # type: ignore[arg-type]
        if count < 1:
            raise ValueError(f"bins: {count} is out of range; allowed: >= 1")
        return np.linspace(lo, hi, count + 1)
    edges = np.asarray(bins, dtype=np.float64)
    if edges.ndim != 1 or len(edges) < 2 or np.any(np.diff(edges) <= 0):
        raise ValueError("bins: edges must be a strictly increasing 1-D array")
    return edges


def _binned_mean(values: FloatArray, keys: FloatArray, edges: FloatArray) -> FloatArray:
    index = np.searchsorted(edges, keys, side="right") - 1
    inside = (index >= 0) & (index < len(edges) - 1)
    # the last edge is inclusive
    index = np.where(keys == edges[-1], len(edges) - 2, index)
    inside |= keys == edges[-1]
    sums = np.bincount(index[inside], weights=values[inside], minlength=len(edges) - 1)
    counts = np.bincount(index[inside], minlength=len(edges) - 1)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(counts > 0, sums / np.maximum(counts, 1), np.nan)


def radial_profile(
    fx: ArrayLike, fy: ArrayLike, spectrum: ArrayLike, bins: int | ArrayLike = 32
) -> tuple[FloatArray, FloatArray]:
    """Azimuthal average of a spectrum.

    Parameters
    ----------
    fx : array_like, shape (W,)
    fy : array_like, shape (H,)
        Frequency axes, cycles per noise unit.
    spectrum : array_like, shape (H, W)
    bins : int or array_like of float
        Number of equal bins over ``[0, min(max|fx|, max|fy|)]`` (complete annuli only), or
        bin edges in cycles per unit.

    Returns
    -------
    f_centres : ndarray of float64, shape (B,)
        Bin centres, cycles per noise unit.
    profile : ndarray of float64, shape (B,)
        Mean of ``S`` over the grid points with ``|f|`` in each bin (NaN where empty).
    """
    values = _check_spectrum(fx, fy, spectrum)
    _, _, radius = _polar(fx, fy)
    top = min(float(np.max(np.abs(fx))), float(np.max(np.abs(fy))))
    edges = _edges(bins, 0.0, top)
    profile = _binned_mean(values.ravel(), radius.ravel(), edges)
    return 0.5 * (edges[1:] + edges[:-1]), profile


def angular_profile(
    fx: ArrayLike,
    fy: ArrayLike,
    spectrum: ArrayLike,
    bins: int | ArrayLike = 36,
    f_range: tuple[float, float] | None = None,
) -> tuple[FloatArray, FloatArray]:
    """Average of a spectrum per orientation, folded to [0, 180) degrees.

    Parameters
    ----------
    fx, fy, spectrum : as in :func:`radial_profile`
    bins : int or array_like of float
        Number of equal bins over [0, 180), or edges in degrees.
    f_range : (f_min, f_max), optional
        Only grid points with ``f_min <= |f| <= f_max`` (cycles per unit). Default: all but DC,
        up to ``min(max|fx|, max|fy|)`` (so that every orientation has the same support).

    Returns
    -------
    theta_centres : ndarray of float64, shape (B,)
        Bin centres, degrees counter-clockwise from +fx.
    profile : ndarray of float64, shape (B,)
        Mean of ``S`` over the grid points in each orientation bin (NaN where empty).
    """
    values = _check_spectrum(fx, fy, spectrum)
    gx, gy, radius = _polar(fx, fy)
    if f_range is None:
        lo, hi = 0.0, min(float(np.max(np.abs(fx))), float(np.max(np.abs(fy))))
    else:
        lo, hi = float(f_range[0]), float(f_range[1])
    keep = (radius > 0) & (radius >= lo) & (radius <= hi)
    theta = np.mod(np.degrees(np.arctan2(gy, gx)), 180.0)
    theta = np.where(theta >= 180.0, 0.0, theta)
    edges = _edges(bins, 0.0, 180.0)
    profile = _binned_mean(values[keep], theta[keep], edges)
    return 0.5 * (edges[1:] + edges[:-1]), profile


def mean_radial_frequency(fx: ArrayLike, fy: ArrayLike, spectrum: ArrayLike) -> float:
    """Power-weighted mean ``|f|`` of a spectrum, cycles per noise unit.

    Parameters
    ----------
    fx, fy : array_like, shape (W,) and (H,)
        The grid's frequencies, cycles per noise unit.
    spectrum : array_like, shape (H, W)
        Power on that grid (``spectrum[i, j]`` at ``(fx[j], fy[i])``).

    Returns
    -------
    float
        Cycles per noise unit.
    """
    values = _check_spectrum(fx, fy, spectrum)
    _, _, radius = _polar(fx, fy)
    return float(np.sum(radius * values) / np.sum(values))


def _moments(fx: ArrayLike, fy: ArrayLike, spectrum: ArrayLike) -> tuple[float, float, float]:
    values = _check_spectrum(fx, fy, spectrum)
    gx, gy, _ = _polar(fx, fy)
    total = float(np.sum(values))
    return (
        float(np.sum(values * gx * gx)) / total,
        float(np.sum(values * gx * gy)) / total,
        float(np.sum(values * gy * gy)) / total,
    )


def dominant_orientation(fx: ArrayLike, fy: ArrayLike, spectrum: ArrayLike) -> float:
    """Dominant orientation of a spectrum, degrees in [0, 180).

    The principal axis of the power-weighted second-moment tensor ``T = sum S f f^T``, i.e.
    ``0.5 * atan2(2 T_xy, T_xx - T_yy)``: the doubled-angle average of the orientations,
    weighted by ``S |f|^2``. Equal to the structure-tensor orientation of the image's
    gradients (the direction of the wave vectors, across the stripes). Meaningless for an
    isotropic spectrum (see :func:`spectral_anisotropy`).

    Parameters
    ----------
    fx, fy : array_like, shape (W,) and (H,)
        The grid's frequencies, cycles per noise unit.
    spectrum : array_like, shape (H, W)
        Power on that grid (``spectrum[i, j]`` at ``(fx[j], fy[i])``).

    Returns
    -------
    float
        Degrees in [0, 180).
    """
    txx, txy, tyy = _moments(fx, fy, spectrum)
    angle = 0.5 * math.degrees(math.atan2(2.0 * txy, txx - tyy))
    angle = angle % 180.0
    return 0.0 if angle >= 180.0 else angle


def spectral_anisotropy(fx: ArrayLike, fy: ArrayLike, spectrum: ArrayLike) -> float:
    """Coherence of the second-moment tensor: ``(l1 - l2) / (l1 + l2)`` in [0, 1].

    0 for an isotropic spectrum, 1 for one concentrated on a line through the origin.

    Parameters
    ----------
    fx, fy : array_like, shape (W,) and (H,)
        The grid's frequencies, cycles per noise unit.
    spectrum : array_like, shape (H, W)
        Power on that grid (``spectrum[i, j]`` at ``(fx[j], fy[i])``).

    Returns
    -------
    float
        In [0, 1].
    """
    txx, txy, tyy = _moments(fx, fy, spectrum)
    return float(math.hypot(txx - tyy, 2.0 * txy) / (txx + tyy))


def fidelity(measured: ArrayLike, analytic: ArrayLike) -> float:
    """Total-variation distance between two spectra on the same grid.

    Parameters
    ----------
    measured, analytic : array_like of float, same shape
        Non-negative spectra (any scale); each is normalised to sum 1.

    Returns
    -------
    distance : float
        ``0.5 * sum |p - q|`` in [0, 1]: 0 for identical shapes, 1 for disjoint supports.
        Compare with :data:`FIDELITY_THRESHOLD`.
    """
    p = np.asarray(measured, dtype=np.float64)
    q = np.asarray(analytic, dtype=np.float64)
    if p.shape != q.shape:
        raise ValueError(f"spectra have different shapes: {p.shape} and {q.shape}")
    if np.any(p < 0) or np.any(q < 0) or not (np.all(np.isfinite(p)) and np.all(np.isfinite(q))):
        raise ValueError("spectra must be finite and non-negative")
    sum_p, sum_q = float(p.sum()), float(q.sum())
    if sum_p <= 0 or sum_q <= 0:
        raise ValueError("spectra must have positive total power")
    return float(0.5 * np.sum(np.abs(p / sum_p - q / sum_q)))


@dataclass(frozen=True)
class SpectrumReport:
    """Measured vs analytic spectrum of one image (see :func:`spectrum_report`).

    Attributes
    ----------
    fx : ndarray of float64, shape (Mx,)
    fy : ndarray of float64, shape (My,)
        Frequency axes of the Welch segment, cycles per noise unit.
    measured : ndarray of float64, shape (My, Mx)
        Welch estimate of the image's spectrum.
    analytic : ndarray of float64, shape (My, Mx)
        Its expectation under the spec (:func:`expected_welch_spectrum`).
    fidelity : float
        TV distance between the two (:func:`fidelity`).
    measured_mean_frequency, analytic_mean_frequency : float
        Power-weighted mean ``|f|``, cycles per noise unit.
    measured_orientation, analytic_orientation : float
        Dominant orientations, degrees in [0, 180).
    measured_anisotropy, analytic_anisotropy : float
        Second-moment coherence in [0, 1]; orientations mean little below ~0.1.
    segment : (My, Mx)
        Welch segment shape used, pixels.
    comparable : bool
        Whether the analytic spectrum is the image's theory: False for a phasor output
        (``spec.output.mode == "phasor"``), whose spectrum is not the Gabor noise's; the
        analytic spectrum is then that of ``Re Z``, shown for reference, and there is no
        verdict (:attr:`matches` is False, :attr:`verdict` says so).
    """

    fx: FloatArray
    fy: FloatArray
    measured: FloatArray
    analytic: FloatArray
    fidelity: float
    measured_mean_frequency: float
    analytic_mean_frequency: float
    measured_orientation: float
    analytic_orientation: float
    measured_anisotropy: float
    analytic_anisotropy: float
    segment: tuple[int, int]
    comparable: bool = True

    @property
    def matches(self) -> bool:
        """Whether the measured spectrum matches theory (``fidelity < FIDELITY_THRESHOLD``);
        always False when the theory does not apply (:attr:`comparable`)."""
        return self.comparable and self.fidelity < FIDELITY_THRESHOLD

    @property
    def verdict(self) -> str:
        """``"matches theory"``, ``"does not match theory"`` or, for a phasor output,
        :data:`PHASOR_NOTE`."""
        if not self.comparable:
            return PHASOR_NOTE
        return "matches theory" if self.matches else "does not match theory"


def spectrum_report(
    spec: NoiseSpec,
    image: ArrayLike,
    spacing: float | Sequence[float],
    segment: int | None = DEFAULT_SEGMENT,
    pixel_filter: Sequence[float] | None = None,
) -> SpectrumReport:
    """Compare the measured spectrum of ``image`` with the theory of ``spec``.

    Parameters
    ----------
    spec : NoiseSpec
        "2d", "solid" or "surface" (the image is then a planar slice).
    image : array_like of float, shape (H, W)
        A render of ``spec`` (row 0 at the top), e.g. ``designer.render(spec, W, H)``.
    spacing : float or (dx, dy)
        Pixel spacing, noise units: ``((x1 - x0) / W, (y1 - y0) / H)`` for the window.
    segment : int or None
        Welch segment side, pixels (see :func:`measured_spectrum`).
    pixel_filter : (sigma_x, sigma_y), optional
        The image is an anti-aliased render with this filter (noise units): compare with the
        filtered theory.

    Returns
    -------
    report : SpectrumReport
    """
    fx, fy, measured = measured_spectrum(image, spacing, segment)
    _, _, expected = expected_welch_spectrum(
        spec, (len(fy), len(fx)), spacing, pixel_filter=pixel_filter
    )
    return SpectrumReport(
        fx=fx,
        fy=fy,
        measured=measured,
        analytic=expected,
        fidelity=fidelity(measured, expected),
        measured_mean_frequency=mean_radial_frequency(fx, fy, measured),
        analytic_mean_frequency=mean_radial_frequency(fx, fy, expected),
        measured_orientation=dominant_orientation(fx, fy, measured),
        analytic_orientation=dominant_orientation(fx, fy, expected),
        measured_anisotropy=spectral_anisotropy(fx, fy, measured),
        analytic_anisotropy=spectral_anisotropy(fx, fy, expected),
        segment=(len(fy), len(fx)),
        comparable=not _phasor_output(spec),
    )


def _phasor_output(spec: NoiseSpec) -> bool:
    output = getattr(spec, "output", None)
    return bool(output is not None and getattr(output, "phasor", False))


def display_extent(
    fx: NDArray[np.float64], fy: NDArray[np.float64]
) -> tuple[float, float, float, float]:
    """``imshow`` extent (left, right, bottom, top) of a spectrum on the grid ``fx``, ``fy``.

    Pixel edges, half a frequency step beyond the first and last centres (cycles per unit).

    Parameters
    ----------
    fx, fy : ndarray of float64, shape (W,) and (H,)
        The grid's frequencies, cycles per noise unit (:func:`frequency_grid`).

    Returns
    -------
    tuple of float
        ``(left, right, bottom, top)``, cycles per noise unit.
    """
    step_x = float(fx[1] - fx[0]) if len(fx) > 1 else 1.0
    step_y = float(fy[1] - fy[0]) if len(fy) > 1 else 1.0
    return (
        float(fx[0]) - 0.5 * step_x,
        float(fx[-1]) + 0.5 * step_x,
        float(fy[0]) - 0.5 * step_y,
        float(fy[-1]) + 0.5 * step_y,
    )


def display_limits(
    fx: NDArray[np.float64], fy: NDArray[np.float64], analytic: NDArray[np.float64]
) -> tuple[float, float]:
    """Half-widths (cycles per unit) of a zoomed spectrum view: where ``analytic`` has power.

    The view reaches 1.25 times the farthest frequency holding at least 1e-3 of the peak,
    plus two grid steps, and never beyond the grid.

    Parameters
    ----------
    fx, fy : ndarray of float64, shape (W,) and (H,)
        The grid's frequencies, cycles per noise unit.
    analytic : ndarray of float64, shape (H, W)
        The analytic spectrum on that grid.

    Returns
    -------
    tuple of float
        Half-widths along f_x and f_y, cycles per noise unit.
    """
    step_x = float(fx[1] - fx[0]) if len(fx) > 1 else 1.0
    step_y = float(fy[1] - fy[0]) if len(fy) > 1 else 1.0
    full_x = float(np.max(np.abs(fx))) + 0.5 * step_x
    full_y = float(np.max(np.abs(fy))) + 0.5 * step_y
    peak = float(np.max(analytic))
    if not peak > 0:
        return full_x, full_y
    gx, gy = np.meshgrid(fx, fy)
    strong = analytic >= peak * 1e-3
    reach = max(float(np.max(np.abs(gx[strong]))), float(np.max(np.abs(gy[strong]))))
    limit = 1.25 * reach + 2.0 * max(step_x, step_y)
    return min(full_x, limit), min(full_y, limit)
