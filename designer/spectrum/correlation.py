"""The analytic autocorrelation of a spec and the variance of its filtered noise (the inverse
transform of the analytic spectrum; see :mod:`designer.spectrum`)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import special

from .analytic import (
    POINTS_PER_CHUNK_BUDGET,
    FloatArray,
    filter_pair,
    spectrum_quadrature,
    spectrum_scale,
)

if TYPE_CHECKING:
    from ..spec import NoiseSpec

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
    constant, a = spectrum_scale(spec, normalised)
    nodes = spectrum_quadrature(spec)
    m_x = m_y = 1.0
    if pixel_filter is not None:
        sigma_x, sigma_y = filter_pair(pixel_filter)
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
    block = max(1, POINTS_PER_CHUNK_BUDGET // max(len(dx), len(dy), 1))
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
        chunk = max(1, POINTS_PER_CHUNK_BUDGET // len(ring_weight))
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


def lag_correlation(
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
