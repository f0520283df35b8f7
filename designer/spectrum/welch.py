"""Welch spectra: the expected estimate of a spec on a segment grid and the measured one of an
image (see :mod:`designer.spectrum`)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike
from scipy import signal

from .analytic import FloatArray, frequency_grid, spacing_pair
from .correlation import lag_correlation

if TYPE_CHECKING:
    from ..spec import NoiseSpec

DEFAULT_SEGMENT = 64
"""Default Welch segment side, pixels."""


def hann_window(length: int) -> FloatArray:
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
    dx, dy = spacing_pair(spacing)
    lag_x = np.arange(-(cols - 1), cols)
    lag_y = np.arange(-(rows - 1), rows)
    correlation = lag_correlation(spec, lag_x * dx, lag_y * dy, normalised, pixel_filter)
    wx, wy = hann_window(cols), hann_window(rows)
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
    dx, dy = spacing_pair(spacing)
    data = data[::-1]  # row index increasing with y
    rows, cols = _segment_shape(data.shape, segment)
    step_y, step_x = max(1, rows // 2), max(1, cols // 2)
    window = hann_window(rows)[:, None] * hann_window(cols)[None, :]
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
