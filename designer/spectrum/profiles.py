"""Statistics of a spectrum on a grid: radial and angular profiles, mean radial frequency,
dominant orientation and anisotropy (see :mod:`designer.spectrum`)."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

if TYPE_CHECKING:
    pass
from .analytic import FloatArray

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
