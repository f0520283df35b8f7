r"""Noise by example: fit a spec (regions, bandwidth, colormap) to an exemplar image.

After Gabor Noise by Example (Galerne, Lagae, Lefebvre, Drettakis, SIGGRAPH 2012), which
estimates an exemplar's power spectrum and fits it with a sparse non-negative sum of Gabor
kernels; here the fit lands in the spec's own vocabulary, at most 16 editable annular-sector
regions and one bandwidth, so the result is a starting design to keep editing.

Method (``docs/ALGORITHM.md``, "Noise by example", has the derivations)
----------------------------------------------------------------------
1. **Exemplar** (:func:`load_exemplar`). Read through OpenImageIO (8/16-bit or float, grey or
   colour; alpha is dropped), resampled (anti-aliased) so that its longer side is at most
   ``size`` pixels. Its colours' first principal component (oriented to increase with the
   luminance; for a grey image the grey level itself) is the greyscale image the noise must
   imitate; a least-squares quadratic trend (illumination) is removed from it.
2. **Spectrum.** :func:`designer.spectrum.measured_spectrum` (Welch, Hann, half overlap) with
   square segments of :func:`segment_for` pixels (at most 128), normalised to sum 1.
3. **Model.** The expected Welch estimate of an annular sector region is linear in its weight,
   and for a fixed bandwidth ``a`` it is the region's analytic spectrum convolved with the
   Hann window's spectral kernel and aliased (the exact expectation of
   :func:`designer.spectrum.expected_welch_spectrum` except the 3 x 3 bins around DC that the
   per-segment mean removal changes, which the fit leaves out). It is evaluated as a sum over
   quadrature nodes of one tabulated 1-D kernel per axis (:class:`SectorModel`).
4. **Sparse non-negative fit over candidate sectors.** For each of four bandwidths, the
   frequency plane (up to the radius holding 99 % of the power) is cut into a polar grid of
   cells (at most 20 radial x 18 angular, 10 degrees); every grid-aligned sector (a run of
   rings times an arc of cells, full turns included) is a candidate. A non-negative
   orthogonal matching pursuit adds the candidate that best reduces the (weighted)
   least-squares residual, re-solving all weights by NNLS (:func:`scipy.optimize.nnls`),
   until ``regions`` are chosen or a new one gains less than 3 %; each region is then
   exchanged once for the best candidate given the others. Inner products come from prefix
   sums of the cells' Gram matrix, so all ~70 000 candidates are scored in one pass. This
   coarse stage uses a Welch spectrum with half the segment side.
5. **Refinement.** The two best bandwidths' designs are refined continuously (region
   bounds, weights and ``a`` together) by :func:`scipy.optimize.least_squares` on the square
   roots of the spectra (a Hellinger-type distance: it weighs the blobs' flanks, which carry
   the bandwidth, more than a linear fit does, and it tracks the TV distance that is
   reported), with analytic derivatives for the bounds (boundary arcs and rays). The better
   one is kept.
6. **Merge neighbours, simplify.** Pairs of regions that touch in (F, theta) are merged into
   their bounding sector and refitted while that costs less than 2 % of the objective, and
   always while there are more than ``regions``; a sector spanning >= 170 degrees becomes
   isotropic; regions below 1 % of the weight are dropped; a side narrower than 2.5 kernel
   widths becomes a single frequency or direction where that costs less than 2 %.
7. **Colormap** (:func:`exemplar_colormap`): the noise is shown as ``colormap(0.5 + n / 6)``
   with ``n`` about standard normal, so the stop at position ``u`` gets the mean colour of the
   exemplar's pixels ranked (along the principal component) near the normal quantile
   ``Phi(6 (u - 0.5))``: the design's colours then follow the exemplar's distribution.
8. **Quality.** The total-variation distance (:func:`designer.spectrum.fidelity`) between the
   exemplar's Welch spectrum and the fitted spec's expected Welch spectrum, beside the same
   for the best single isotropic band (fitted the same way) as a baseline.

The module imports no GL and no GUI (layer 3, like :mod:`designer.spectrum`).
"""

from __future__ import annotations

import functools
import math
import os
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import optimize, special

from .imageio import read_image
from .normalization import gauss_legendre
from .spec import MAX_REGIONS, NoiseSpec, parse_spec, replace
from .spectrum import _hann, expected_welch_spectrum, fidelity, measured_spectrum

__all__ = [
    "ANGULAR_CELLS",
    "COLORMAP_STOPS",
    "DEFAULT_REGIONS",
    "DEFAULT_SIZE",
    "MAX_SEGMENT",
    "MAX_SIZE",
    "MIN_SIDE",
    "Exemplar",
    "FitError",
    "FitResult",
    "SectorModel",
    "exemplar_colormap",
    "fit",
    "load_exemplar",
    "segment_for",
]

DEFAULT_REGIONS = 8
"""Default most regions of a fitted spec (the spec allows 1 to 16)."""

DEFAULT_SIZE = 512
"""Default analysis size: the exemplar's longer side is resampled to at most this, pixels."""

MAX_SIZE = 4096
"""Largest analysis size, pixels."""

MIN_SIDE = 64
"""Smallest exemplar side, pixels (after resampling): below it the spectrum is too coarse."""

MAX_SEGMENT = 128
"""Largest Welch segment side, pixels (the fit's frequency grid is segment x segment)."""

ANGULAR_CELLS = 18
"""Cells of the candidate grid per half turn (10 degrees each; spectra are point-symmetric)."""

COLORMAP_STOPS = 9
"""Stops of a fitted colormap, evenly spaced in [0, 1] (one per 0.75 sigma of the noise)."""

_MAX_RINGS = 20
_MIN_RINGS = 6
_RING_BINS = 1.25  # nominal ring width of the candidate grid, in frequency bins
_POWER_REACH = 0.99  # the candidate grid reaches the radius holding this share of the power
_PURSUIT_GAIN = 0.03  # a new region must cut the residual by at least this share
_MERGE_TOLERANCE = 0.02  # a merge may raise the refined objective by at most this share
_MERGE_SCREEN = 0.25  # ... and is not refitted if it raises it by more before refitting
_ISOTROPIC_SPAN = 170.0  # degrees: a wider sector becomes isotropic
_POINT_WIDTHS = 2.5  # sides narrower than this many kernel widths are tried as single values
_MIN_SHARE = 0.01  # regions below this share of the weight are dropped
_COARSE_BANDWIDTHS = 4
_REFINE_TOLERANCE = 1e-4  # least_squares stops when the cost or the step changes less
_REFINED_CANDIDATES = 2
_SQRT_FLOOR = 1e-3  # of the target's peak, added under the square roots of the objective
_PURSUIT_FLOOR = 1e-2  # of the peak, in the pursuit's weights 1 / (target + floor)
_NODES_PER_WIDTH = 0.8  # quadrature nodes per kernel width along a sector's extent
_CELL_NODES_PER_WIDTH = 0.75  # the same for the candidate cells (ranking only)

FloatArray = NDArray[np.float64]
Window = tuple[float, float, float, float]


class FitError(ValueError):
    """An exemplar or a fit option that cannot be used; one line naming the file."""


# --------------------------------------------------------------------------------------------
# The exemplar


@dataclass(frozen=True)
class Exemplar:
    """An exemplar image prepared for fitting (see :func:`load_exemplar`).

    Attributes
    ----------
    source : str
        The file it was read from, or ``"<array>"``.
    colours : ndarray of float32, shape (H, W, 3)
        Its colours at the analysis size, as stored (sRGB-encoded for 8/16-bit files), clipped
        to [0, 1] (float images outside [0, 1] are first scaled by their 0.1 % and 99.9 %
        quantiles).
    grey : ndarray of float64, shape (H, W)
        The projection of the colours on their first principal component, quadratic trend
        removed, zero mean and unit variance: what the noise imitates.
    axis : ndarray of float64, shape (3,)
        The principal component (unit vector in RGB, increasing with luminance).
    window : (x0, y0, x1, y1)
        The noise-unit window the exemplar covers (the fitted spec's ``view.window``).
    source_shape : (int, int)
        The file's size ``(H, W)`` before resampling, pixels.
    """

    source: str
    colours: NDArray[np.float32]
    grey: FloatArray
    axis: FloatArray
    window: Window
    source_shape: tuple[int, int]

    @property
    def shape(self) -> tuple[int, int]:
        """Analysis size ``(H, W)``, pixels."""
        height, width = self.grey.shape
        return int(height), int(width)

    @property
    def spacing(self) -> tuple[float, float]:
        """Pixel spacing ``(dx, dy)`` in noise units."""
        x0, y0, x1, y1 = self.window
        height, width = self.shape
        return (x1 - x0) / width, (y1 - y0) / height


def default_window(shape: tuple[int, int]) -> Window:
    """The window an exemplar of ``shape`` (H, W) covers by default: ``[0, 0, W/L, H/L]`` with
    ``L = max(W, H)``, so the longer side is one noise unit (a 512 x 512 exemplar covers
    ``[0, 0, 1, 1]``, the presets' window, and frequencies are cycles per longer side)."""
    height, width = shape
    longest = float(max(height, width))
    return (0.0, 0.0, width / longest, height / longest)


def _check_window(window: ArrayLike, source: str) -> Window:
    values = [float(v) for v in np.ravel(np.asarray(window, dtype=np.float64))]
    if len(values) != 4 or not all(math.isfinite(v) for v in values):
        raise FitError(f"{source}: window: {values} must be 4 finite numbers x0 y0 x1 y1")
    x0, y0, x1, y1 = values
    if not (x0 < x1 and y0 < y1):
        raise FitError(f"{source}: window: {values}; need x0 < x1 and y0 < y1")
    return (x0, y0, x1, y1)


def _check_size(size: int, source: str) -> int:
    if isinstance(size, bool) or not isinstance(size, int | np.integer):
        raise FitError(
            f"{source}: size: {size!r} is not an integer; allowed: {MIN_SIDE} to {MAX_SIZE}"
        )
    if not MIN_SIDE <= int(size) <= MAX_SIZE:
        raise FitError(f"{source}: size: {size} is out of range; allowed: {MIN_SIDE} to {MAX_SIZE}")
    return int(size)


def _pixels_of(image: str | os.PathLike[str] | ArrayLike) -> tuple[NDArray[np.float32], str, bool]:
    """``(pixels (H, W, C) float32, source name, stored as float)``."""
    if isinstance(image, str | os.PathLike):
        source = os.fspath(image)
        pixels, metadata = read_image(source)  # ImageIOError (one line, names the file)
        stored_float = str(metadata.get("format", "")) in ("float", "half", "double")
        return pixels, source, stored_float
    array = np.asarray(image)
    if array.dtype == np.bool_ or not np.issubdtype(array.dtype, np.number):
        raise FitError(f"<array>: pixels: dtype {array.dtype} is not numeric")
    if np.issubdtype(array.dtype, np.integer):
        info = np.iinfo(array.dtype)
        pixels = (array.astype(np.float64) / float(info.max)).astype(np.float32)
        stored_float = False
    else:
        pixels = array.astype(np.float32)
        stored_float = True
    if pixels.ndim == 2:
        pixels = pixels[:, :, None]
    if pixels.ndim != 3:
        raise FitError(f"<array>: pixels: shape {array.shape}; expected (H, W) or (H, W, C)")
    return pixels, "<array>", stored_float


def _colour_channels(pixels: NDArray[np.float32]) -> NDArray[np.float64]:
    """(H, W, 3) colours: grey (+ alpha) repeated, RGB(A) without alpha."""
    channels = pixels.shape[2]
    if channels in (1, 2):
        return np.repeat(pixels[:, :, :1].astype(np.float64), 3, axis=2)
    return pixels[:, :, :3].astype(np.float64)


def _resample(colours: FloatArray, size: int) -> FloatArray:
    height, width = colours.shape[:2]
    longest = max(height, width)
    if longest <= size:
        return colours
    from skimage.transform import resize

    scale = size / longest
    shape = (max(1, round(height * scale)), max(1, round(width * scale)), 3)
    return np.asarray(resize(colours, shape, order=1, anti_aliasing=True), dtype=np.float64)


_LUMINANCE = np.array([0.2126, 0.7152, 0.0722])


def _principal_axis(colours: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Mean colour and first principal component (oriented along the luminance)."""
    flat = colours.reshape(-1, 3)
    mean = flat.mean(axis=0)
    covariance = np.cov((flat - mean).T)
    values, vectors = np.linalg.eigh(covariance)
    axis = vectors[:, int(np.argmax(values))]
    if float(axis @ _LUMINANCE) < 0:
        axis = -axis
    return mean, axis


def _detrend(grey: FloatArray) -> FloatArray:
    """``grey`` minus its least-squares quadratic trend in (x, y)."""
    height, width = grey.shape
    y = np.linspace(-1.0, 1.0, height)[:, None] * np.ones((1, width))
    x = np.ones((height, 1)) * np.linspace(-1.0, 1.0, width)[None, :]
    basis = np.stack([np.ones_like(x), x, y, x * x, x * y, y * y], axis=-1).reshape(-1, 6)
    coefficients, *_ = np.linalg.lstsq(basis, grey.ravel(), rcond=None)
    return grey - (basis @ coefficients).reshape(height, width)


def load_exemplar(
    image: str | os.PathLike[str] | ArrayLike,
    size: int = DEFAULT_SIZE,
    window: ArrayLike | None = None,
) -> Exemplar:
    """Read and prepare an exemplar image.

    Parameters
    ----------
    image : str, path-like or array_like
        An image file (any format OpenImageIO reads: PNG, JPEG, TIFF, EXR, ...; 8/16-bit or
        float; grey, grey + alpha, RGB or RGBA), or pixels of shape (H, W) or (H, W, C)
        (integers scaled by their type's maximum, floats as given).
    size : int
        Analysis size: the longer side is resampled (anti-aliased) to at most this, pixels
        (:data:`MIN_SIDE` to :data:`MAX_SIZE`).
    window : (x0, y0, x1, y1), optional
        Noise-unit window the exemplar covers; default :func:`default_window`.

    Returns
    -------
    Exemplar

    Raises
    ------
    FitError
        A side below :data:`MIN_SIDE` pixels, non-finite pixels, a constant image, a bad size
        or window; the message is one line naming the file.
    designer.imageio.ImageIOError
        The file cannot be read (missing, not an image); one line naming the file.
    """
    pixels, source, stored_float = _pixels_of(image)
    size = _check_size(size, source)
    height, width = pixels.shape[:2]
    if not np.all(np.isfinite(pixels)):
        raise FitError(f"{source}: pixels: not all finite (NaN or infinity); expected numbers")
    colours = _colour_channels(pixels)
    colours = _resample(colours, size)
    shape = colours.shape[:2]
    if min(shape) < MIN_SIDE:
        note = "" if shape == (height, width) else f" (resampled to {shape[1]}x{shape[0]})"
        raise FitError(
            f"{source}: image is {width}x{height} pixels{note}; allowed: at least "
            f"{MIN_SIDE}x{MIN_SIDE}"
        )
    spread = float(np.ptp(colours))
    if not spread > 1e-6:
        value = float(colours.flat[0])
        raise FitError(f"{source}: image is constant (every pixel {value:g}); nothing to fit")
    if stored_float and (float(colours.min()) < 0.0 or float(colours.max()) > 1.0):
        low, high = np.quantile(colours, [0.001, 0.999])
        colours = (colours - low) / max(float(high - low), 1e-12)
    colours = np.clip(colours, 0.0, 1.0)
    mean, axis = _principal_axis(colours)
    grey = _detrend((colours - mean) @ axis)
    deviation = float(grey.std())
    if not deviation > 1e-6:
        raise FitError(
            f"{source}: image has no texture (a smooth gradient: constant once its trend is "
            f"removed); nothing to fit"
        )
    bounds = default_window((height, width)) if window is None else _check_window(window, source)
    return Exemplar(
        source=source,
        colours=colours.astype(np.float32),
        grey=grey / deviation,
        axis=axis,
        window=bounds,
        source_shape=(int(height), int(width)),
    )


def segment_for(shape: tuple[int, int]) -> int:
    """Welch segment side (pixels) for an exemplar of ``shape`` (H, W): the largest power of two
    up to a quarter of the shorter side (at least 7 x 7 half-overlapping segments), at most
    :data:`MAX_SEGMENT`."""
    shortest = min(shape)
    return int(min(MAX_SEGMENT, 2 ** math.floor(math.log2(max(shortest // 4, 2)))))


def exemplar_colormap(
    exemplar: Exemplar, stops: int = COLORMAP_STOPS
) -> tuple[tuple[float, str], ...]:
    """Colormap stops that give the noise the exemplar's colour distribution.

    An 8-bit render shows ``colormap(clamp(0.5 + n / 6, 0, 1))`` (contract: Images) and ``n``
    is close to standard normal, so position ``u`` is reached by the fraction
    ``Phi(6 (u - 0.5))`` of the pixels. The stop at ``u`` gets the mean colour of the
    exemplar's pixels whose rank along the principal component (:attr:`Exemplar.grey`) lies
    within ``Phi(6 (u - 0.5) +- 0.25)``: the conditional mean colour at that quantile.

    Parameters
    ----------
    exemplar : Exemplar
    stops : int
        Number of stops, evenly spaced over [0, 1] (>= 2).

    Returns
    -------
    tuple of (float, str)
        ``(position, "#rrggbb")`` stops, positions increasing from 0 to 1.
    """
    if stops < 2:
        raise ValueError(f"stops: {stops} is out of range; allowed: >= 2")
    order = np.argsort(exemplar.grey.ravel(), kind="stable")
    colours = exemplar.colours.reshape(-1, 3).astype(np.float64)[order]
    count = len(order)
    result = []
    for position in np.linspace(0.0, 1.0, stops):
        centre = 6.0 * (position - 0.5)
        low, high = special.ndtr([centre - 0.25, centre + 0.25])
        first = min(math.floor(low * count), count - 1)
        last = max(math.ceil(high * count), first + 1)
        colour = colours[first:last].mean(axis=0)
        digits = np.floor(np.clip(colour, 0.0, 1.0) * 255.0 + 0.5).astype(int)
        result.append((round(float(position), 4), "#" + "".join(f"{v:02x}" for v in digits)))
    return tuple(result)


# --------------------------------------------------------------------------------------------
# The spectral model of sector regions


class SectorModel:
    r"""Expected Welch spectra of annular-sector regions, for one bandwidth and segment grid.

    For the contract's kernel the autocorrelation of a region is
    ``R(d) = C0 exp(-pi a^2 |d|^2 / 2) (E[cos(2 pi <v, d>)] + E[exp(-2 pi F^2 / a^2)])``
    (:func:`designer.spectrum.analytic_autocorrelation`, ``v = F (cos theta, sin theta)``),
    and the expected Welch periodogram at bin ``k`` is the DFT over the segment's lags of ``R``
    times the Hann window's autocorrelation ``c_w``, both separable in x and y. So each
    quadrature node ``v`` contributes ``G_x(k_x / M - v_x dx) G_y(k_y / M - v_y dy)`` (and its
    mirror ``-v``), where ``G(nu) = sum_tau exp(-pi a^2 (tau d)^2 / 2) c_w(tau) e^{-2 pi i nu
    tau}`` is tabulated once per axis (64 M points per period, linear interpolation). The
    cross term is a node at ``v = 0``. This is :func:`designer.spectrum.expected_welch_spectrum`
    up to the per-segment mean removal, which changes only the 3 x 3 bins around DC (the Hann
    window's DFT vanishes elsewhere), and the constant ``C0`` (common to every region of one
    bandwidth), which is left out.

    Parameters
    ----------
    segment : int
        Welch segment side ``M``, pixels.
    spacing : (dx, dy)
        Pixel spacing, noise units.
    bandwidth : float
        Kernel bandwidth ``a``, per noise unit.
    nodes_per_width : float
        Quadrature nodes per kernel width (the std of ``G`` in cycles per unit) along a
        sector's radial and angular extents (plus 2).
    """

    def __init__(
        self,
        segment: int,
        spacing: tuple[float, float],
        bandwidth: float,
        nodes_per_width: float = _NODES_PER_WIDTH,
    ) -> None:
        self.segment = size = int(segment)
        self.dx, self.dy = float(spacing[0]), float(spacing[1])
        self.bandwidth = a = float(bandwidth)
        self.nodes_per_width = float(nodes_per_width)
        self._points = 64 * size
        self._nu = np.fft.fftshift(np.fft.fftfreq(size))  # cycles per sample of each bin
        # table steps of the bins, offset by half a period (see _shifted)
        self._bin_steps = np.round(self._nu * self._points).astype(np.int64) + self._points // 2
        window = _hann(size)
        window_corr = np.correlate(window, window, "full")
        lags = np.arange(-(size - 1), size)
        self._tables: list[FloatArray] = []
        self._extended: list[FloatArray] = []
        for step in (self.dx, self.dy):
            lagged = np.exp(-0.5 * math.pi * a * a * (lags * step) ** 2) * window_corr
            buffer = np.zeros(self._points)
            buffer[np.mod(lags, self._points)] += lagged
            table = np.fft.fft(buffer).real
            self._tables.append(np.append(table, table[:1]))  # one period and its wrap
            half = self._points // 2
            self._extended.append(np.concatenate([table[half:], table, table[: half + 2]]))
        self._extended32 = [table.astype(np.float32) for table in self._extended]
        self._scale = self.dx * self.dy / float(np.sum(window * window)) ** 2
        self._mirror = (size - np.arange(size)) % size
        bin_width = max(1.0 / (size * self.dx), 1.0 / (size * self.dy))
        self.width = math.hypot(a / (2.0 * math.sqrt(math.pi)), 0.45 * bin_width)
        """Kernel width (std of a node's spectral blob after leakage), cycles per unit."""
        self._dc = np.outer(self._lookup(1, self._nu), self._lookup(0, self._nu))

    def _lookup(self, axis: int, nu: FloatArray) -> FloatArray:
        """``G(nu)`` by linear interpolation in the table (period 1)."""
        table = self._tables[axis]
        position = np.mod(nu * self._points, self._points)
        index = np.minimum(position.astype(np.int64), self._points - 1)
        fraction = position - index
        low = table[index]
        return low + fraction * (table[index + 1] - low)

    def _shifted(self, axis: int, shifts: FloatArray, dtype: type = np.float64) -> NDArray[Any]:
        """``G(k / M - shift)`` at every bin ``k`` for an array of shifts (cycles per sample):
        shape ``shifts.shape + (M,)``. The bins are whole table steps apart (64 each), so the
        interpolation fraction is one number per shift, and the indices need no wrapping in
        the table extended by half a period on each side."""
        table = self._extended[axis] if dtype == np.float64 else self._extended32[axis]
        points = self._points
        scaled = -np.asarray(shifts, dtype=np.float64) * points
        whole = np.floor(scaled)
        fraction: NDArray[Any] = (scaled - whole)[..., None].astype(dtype)
        start = np.mod(whole.astype(np.int64), points)[..., None]
        index = start + self._bin_steps  # in [0, 2 points)
        low = table[index]
        return low + fraction * (table[index + 1] - low)

    def node_counts(self, sectors: FloatArray) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
        """Radial and angular quadrature nodes per sector (1 for a degenerate side)."""
        radial = sectors[:, 1] - sectors[:, 0]
        arc = sectors[:, 1] * np.radians(sectors[:, 3] - sectors[:, 2])
        per_width = self.nodes_per_width / self.width
        n_f = np.where(radial > 0, 2 + np.ceil(per_width * radial), 1)
        n_t = np.where(arc > 0, 2 + np.ceil(per_width * arc), 1)
        return np.minimum(n_f, 32).astype(np.int64), np.minimum(n_t, 64).astype(np.int64)

    def spectra(
        self, sectors: ArrayLike, dtype: type = np.float64, rows: ArrayLike | None = None
    ) -> NDArray[Any]:
        """Expected Welch spectra of sectors, per unit impulse probability (``C0`` left out).

        Parameters
        ----------
        sectors : array_like, shape (K, 4)
            ``(F_min, F_max, theta_min, theta_max)``, cycles per unit and degrees, sampled
            area-uniformly (``theta_max - theta_min >= 180`` is isotropic).
        dtype : numpy float type
            Of the result (float32 halves the time of large batches).
        rows : array_like of int, optional
            Only these rows (``f_y`` indices); default all.

        Returns
        -------
        ndarray, shape (K, M, M) or (K, len(rows), M)
            Fftshifted, ``[k, i, j]`` at ``(fx[j], fy[i])`` of
            :func:`designer.spectrum.frequency_grid`.
        """
        boxes = np.atleast_2d(np.asarray(sectors, dtype=np.float64))
        n_f, n_t = self.node_counts(boxes)
        chosen = np.arange(self.segment) if rows is None else np.asarray(rows, dtype=np.int64)
        out: NDArray[Any] = np.empty((len(boxes), len(chosen), self.segment), dtype=dtype)
        dc: NDArray[Any] = self._dc[chosen].astype(dtype)
        groups: dict[tuple[int, int], list[int]] = {}
        for index, key in enumerate(zip(n_f.tolist(), n_t.tolist(), strict=True)):
            groups.setdefault(key, []).append(index)
        rate = 2.0 * math.pi / (self.bandwidth * self.bandwidth)
        for (count_f, count_t), members in groups.items():
            group = boxes[members]
            f_lo, f_hi = group[:, :1], group[:, 1:2]
            t_lo, t_hi = np.radians(group[:, 2:3]), np.radians(group[:, 3:4])
            if count_f > 1:
                x, w = gauss_legendre(count_f)
                freq = f_lo + 0.5 * (f_hi - f_lo) * (x[None, :] + 1.0)
                # area-uniform: density 2F / (F_max^2 - F_min^2) on [F_min, F_max]
                w_f = (f_hi - f_lo) * w[None, :] * freq / (f_hi * f_hi - f_lo * f_lo)
            else:
                freq, w_f = f_hi, np.ones_like(f_hi)
            if count_t > 1:
                x, w = gauss_legendre(count_t)
                theta = t_lo + 0.5 * (t_hi - t_lo) * (x[None, :] + 1.0)
                w_t = np.broadcast_to(0.5 * w[None, :], theta.shape)
            else:
                theta, w_t = 0.5 * (t_lo + t_hi), np.ones_like(t_lo)
            radius = np.repeat(freq, theta.shape[1], axis=1)
            angle = np.tile(theta, (1, freq.shape[1]))
            weight = (w_f[:, :, None] * w_t[:, None, :]).reshape(len(members), -1)
            cross = np.sum(weight * np.exp(-rate * radius * radius), axis=1)
            along_x = self._shifted(0, radius * np.cos(angle) * self.dx, dtype)  # (K, q, M)
            along_y = self._shifted(1, radius * np.sin(angle) * self.dy, dtype)
            along_y *= (0.5 * weight[:, :, None]).astype(dtype)
            # the mirror node -v: G is even, so its lookups are those of v at bins -k
            both_x = np.concatenate([along_x, along_x[:, :, self._mirror]], axis=1)
            both_y = np.concatenate([along_y[:, :, chosen], along_y[:, :, self._mirror[chosen]]],
                                    axis=1)
            power = np.matmul(np.swapaxes(both_y, 1, 2), both_x)  # (K, rows, M): f_y, f_x
            power += cross[:, None, None].astype(dtype) * dc[None]
            out[members] = power * dtype(self._scale)
        return out


# --------------------------------------------------------------------------------------------
# The fit


def _fit_mask(size: int) -> NDArray[np.bool_]:
    """Bins the fit uses: the upper half plane (spectra are point-symmetric) without the 3 x 3
    bins around DC (changed by the per-segment mean removal and the detrending)."""
    mask = np.zeros((size, size), dtype=bool)
    centre = size // 2
    mask[centre:, :] = True
    mask[0, :] = True  # the f_y = -Nyquist row is its own mirror
    mask[centre - 1 : centre + 2, centre - 1 : centre + 2] = False
    return mask


@dataclass(frozen=True)
class _Target:
    """The measured spectrum the fit matches, on the fit's bins."""

    spectrum: FloatArray  # (M, M), masked bins summing to 1
    mask: NDArray[np.bool_]
    segment: int
    spacing: tuple[float, float]
    values: FloatArray = field(repr=False)  # spectrum[mask]
    floor: float  # added under the square roots
    root: FloatArray = field(repr=False)  # sqrt(values + floor)

    @classmethod
    def of(cls, spectrum: FloatArray, segment: int, spacing: tuple[float, float]) -> _Target:
        mask = _fit_mask(segment)
        total = float(spectrum[mask].sum())
        normalised = spectrum / total
        values = normalised[mask]
        floor = _SQRT_FLOOR * float(values.max())
        return cls(normalised, mask, segment, spacing, values, floor, np.sqrt(values + floor))

    @property
    def bin_width(self) -> float:
        """The coarser axis's frequency step, cycles per unit."""
        return max(1.0 / (self.segment * s) for s in self.spacing)

    @property
    def nyquist(self) -> float:
        """Radius of the largest circle inside the frequency grid, cycles per unit."""
        return 0.5 / max(self.spacing)

    def model(self, bandwidth: float, nodes_per_width: float = _NODES_PER_WIDTH) -> SectorModel:
        return SectorModel(self.segment, self.spacing, bandwidth, nodes_per_width)

    def objective(self, model_values: FloatArray) -> float:
        """Sum of squared differences of the square roots (what the refinement minimises)."""
        root = np.sqrt(np.maximum(model_values, 0.0) + self.floor)
        return float(np.sum((root - self.root) ** 2))


@dataclass(frozen=True)
class _Design:
    """Regions (sectors with raw weights) and a bandwidth.

    ``sectors[r] = (F_min, F_max, theta_min, theta_max)``; isotropic regions have
    ``theta = (0, 180)`` and ``isotropic[r]``. The model is ``sum_r weights[r] B_r``.
    """

    sectors: FloatArray
    weights: FloatArray
    bandwidth: float
    isotropic: tuple[bool, ...]
    objective: float = math.inf
    points: tuple[tuple[bool, bool], ...] | None = None
    """Per region, whether its frequency and its orientation are single values (kept so by the
    refinement); None: neither, for every region."""

    def __len__(self) -> int:
        return len(self.weights)

    def point(self, region: int) -> tuple[bool, bool]:
        return (False, False) if self.points is None else self.points[region]

    def subset(self, keep: Sequence[int]) -> _Design:
        keep = list(keep)
        return _Design(
            self.sectors[keep],
            self.weights[keep],
            self.bandwidth,
            tuple(self.isotropic[i] for i in keep),
            points=tuple(self.point(i) for i in keep),
        )


def _nnls_gram(gram: FloatArray, rhs: FloatArray) -> FloatArray:
    """``argmin_{c >= 0} c^T G c - 2 rhs^T c`` (NNLS on the Cholesky factor of ``G``)."""
    count = len(rhs)
    ridge = 1e-10 * float(np.trace(gram)) / max(count, 1) + 1e-300
    factor = np.linalg.cholesky(gram + ridge * np.eye(count))
    solution, _ = optimize.nnls(factor.T, np.linalg.solve(factor, rhs), maxiter=50 * count + 50)
    return np.asarray(solution, dtype=np.float64)


def _linear_weights(target: _Target, values: FloatArray) -> FloatArray:
    """Non-negative least-squares weights of model spectra (R, P) against the target."""
    return _nnls_gram(values @ values.T, values @ target.values)


# -- the candidate grid and its dictionary of sectors -----------------------------------------


@dataclass(frozen=True)
class _Grid:
    """A polar grid of cells: rings ``edges[i] .. edges[i + 1]`` times arcs of 180 / n degrees."""

    edges: FloatArray
    arcs: int = ANGULAR_CELLS

    @property
    def rings(self) -> int:
        return len(self.edges) - 1

    def cells(self) -> FloatArray:
        step = 180.0 / self.arcs
        ring = np.repeat(np.arange(self.rings), self.arcs)
        arc = np.tile(np.arange(self.arcs), self.rings)
        return np.stack(
            [self.edges[ring], self.edges[ring + 1], arc * step, (arc + 1) * step], axis=1
        )

    def areas(self) -> FloatArray:
        """Cell areas (any common unit): the share of a sector's impulses in each cell."""
        ring = self.edges[1:] ** 2 - self.edges[:-1] ** 2
        return np.repeat(ring, self.arcs) / self.arcs


def _candidate_grid(target: _Target) -> _Grid:
    """Rings up to the radius holding :data:`_POWER_REACH` of the target's power."""
    size = target.segment
    fx = np.fft.fftshift(np.fft.fftfreq(size, target.spacing[0]))
    fy = np.fft.fftshift(np.fft.fftfreq(size, target.spacing[1]))
    radius = np.hypot(fx[None, :], fy[:, None])[target.mask]
    order = np.argsort(radius)
    cumulative = np.cumsum(target.values[order])
    position = min(int(np.searchsorted(cumulative, _POWER_REACH)), len(order) - 1)
    reach = float(radius[order][position])
    step = target.bin_width
    top = min(target.nyquist, 1.15 * reach + 2.0 * step)
    rings = int(np.clip(math.ceil(top / (_RING_BINS * step)), _MIN_RINGS, _MAX_RINGS))
    return _Grid(np.linspace(0.0, top, rings + 1))


@functools.lru_cache(maxsize=8)
def _sector_indices(
    rings: int, arcs: int
) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.int64], NDArray[np.int64]]:
    """``(i0, i1, j0, j1)`` of every grid-aligned sector: rings ``i0 .. i1 - 1``, arcs
    ``j0 .. j1 - 1`` (past the last arc they wrap), one full half turn per ring range."""
    low, high = np.triu_indices(rings + 1, 1)
    start, length = np.meshgrid(np.arange(arcs), np.arange(1, arcs + 1), indexing="ij")
    keep = (length < arcs) | (start == 0)
    start, length = start[keep], length[keep]
    i0 = np.repeat(low, len(start))
    i1 = np.repeat(high, len(start))
    j0 = np.tile(start, len(low))
    j1 = j0 + np.tile(length, len(low))
    for array in (i0, i1, j0, j1):
        array.setflags(write=False)
    return i0, i1, j0, j1


class _Dictionary:
    """Every grid-aligned sector of a :class:`_Grid`, scored against a residual in one pass.

    A sector is rings ``i0 .. i1 - 1`` times arcs ``j0 .. j1 - 1`` (indices past the last arc
    wrap around; a full half turn is one sector, isotropic). Its spectrum is the area-weighted
    mean of its cells' spectra, so its inner products are sums over the cells of the
    area-weighted Gram matrix, read from 2-D and 4-D prefix sums.
    """

    def __init__(self, gram: FloatArray, rhs: FloatArray, grid: _Grid) -> None:
        rings, arcs = grid.rings, grid.arcs
        self.grid, self.gram, self.rhs = grid, gram, rhs
        self.areas = grid.areas()
        weighted = (gram * np.outer(self.areas, self.areas)).reshape(rings, arcs, rings, arcs)
        weighted = np.concatenate([weighted, weighted], axis=1)
        weighted = np.concatenate([weighted, weighted], axis=3)
        prefix = np.zeros((rings + 1, 2 * arcs + 1, rings + 1, 2 * arcs + 1))
        prefix[1:, 1:, 1:, 1:] = weighted.cumsum(0).cumsum(1).cumsum(2).cumsum(3)
        self.i0, self.i1, self.j0, self.j1 = _sector_indices(rings, arcs)
        # sum over (k, l) in sector x sector of the weighted Gram: inclusion-exclusion in 4-D
        total = np.zeros(len(self.i0))
        for sign_k, rk, ak in (
            (1, self.i1, self.j1),
            (-1, self.i0, self.j1),
            (-1, self.i1, self.j0),
            (1, self.i0, self.j0),
        ):
            for sign_l, rl, al in (
                (1, self.i1, self.j1),
                (-1, self.i0, self.j1),
                (-1, self.i1, self.j0),
                (1, self.i0, self.j0),
            ):
                total += (sign_k * sign_l) * prefix[rk, ak, rl, al]
        self.norms = total

    def _sector_sums(self, values: FloatArray) -> FloatArray:
        """For every sector, ``sum_k area_k values_k`` over its cells."""
        rings, arcs = self.grid.rings, self.grid.arcs
        weighted = (self.areas * values).reshape(rings, arcs)
        weighted = np.concatenate([weighted, weighted], axis=1)
        prefix = np.zeros((rings + 1, 2 * arcs + 1))
        prefix[1:, 1:] = weighted.cumsum(0).cumsum(1)
        a, b, c, d = self.i0, self.i1, self.j0, self.j1
        return prefix[b, d] - prefix[a, d] - prefix[b, c] + prefix[a, c]

    def unit(self, index: int) -> FloatArray:
        """Cell coefficients of sector ``index`` for unit total weight."""
        rings, arcs = self.grid.rings, self.grid.arcs
        mask = np.zeros((rings, arcs))
        for arc in range(int(self.j0[index]), int(self.j1[index])):
            mask[int(self.i0[index]) : int(self.i1[index]), arc % arcs] = 1.0
        coefficients = mask.ravel() * self.areas
        return coefficients / coefficients.sum()

    def best(self, coefficients: FloatArray, isotropic_only: bool = False) -> tuple[int, float]:
        """The sector that most reduces the residual of ``coefficients`` (others fixed), with
        that reduction (``t^2 / Q``, ``t`` its inner product with the residual, ``Q`` its
        squared norm, both area-weighted sums)."""
        residual = self.rhs - self.gram @ coefficients
        inner = self._sector_sums(residual)
        gains = np.where(inner > 0, inner * inner / np.maximum(self.norms, 1e-300), 0.0)
        if isotropic_only:
            gains = np.where(self.j1 - self.j0 >= self.grid.arcs, gains, 0.0)
        index = int(np.argmax(gains))
        return index, float(gains[index])

    def sector(self, index: int) -> tuple[float, float, float, float]:
        step = 180.0 / self.grid.arcs
        edges = self.grid.edges
        return (
            float(edges[self.i0[index]]),
            float(edges[self.i1[index]]),
            float(self.j0[index] * step),
            float(self.j1[index] * step),
        )

    def is_isotropic(self, index: int) -> bool:
        return bool(self.j1[index] - self.j0[index] >= self.grid.arcs)


def _pursuit(dictionary: _Dictionary, max_regions: int) -> tuple[list[int], FloatArray, float]:
    """Non-negative orthogonal matching pursuit with one exchange pass.

    Returns the chosen sectors, their NNLS weights and the residual ``c^T G c - 2 b^T c``.
    """
    gram, rhs = dictionary.gram, dictionary.rhs

    def solve(chosen: list[int]) -> tuple[FloatArray, FloatArray, float]:
        units = np.stack([dictionary.unit(s) for s in chosen], axis=1)
        small = units.T @ gram @ units
        right = units.T @ rhs
        weights = _nnls_gram(small, right)
        return units, weights, float(weights @ small @ weights - 2.0 * right @ weights)

    chosen: list[int] = []
    units = np.zeros((len(rhs), 0))
    weights = np.zeros(0)
    residual = 0.0
    while len(chosen) < max_regions:
        index, gain = dictionary.best(units @ weights)
        if gain <= 0.0 or index in chosen:
            break
        trial = [*chosen, index]
        t_units, t_weights, t_residual = solve(trial)
        if chosen and residual - t_residual < _PURSUIT_GAIN * abs(residual):
            break
        keep = [i for i, w in enumerate(t_weights) if w > 0]
        chosen = [trial[i] for i in keep]
        units, weights, residual = (
            solve(chosen) if len(keep) < len(trial) else (t_units, t_weights, t_residual)
        )
    for position in range(len(chosen)):  # exchange: each region for the best given the others
        others = chosen[:position] + chosen[position + 1 :]
        base = np.zeros(len(rhs))
        if others:
            o_units, o_weights, _ = solve(others)
            base = o_units @ o_weights
        index, _ = dictionary.best(base)
        if index in chosen:
            continue
        trial = [*others[:position], index, *others[position:]]
        t_units, t_weights, t_residual = solve(trial)
        if t_residual < residual:
            chosen, units, weights, residual = trial, t_units, t_weights, t_residual
    return chosen, weights, residual


def _coarse_bandwidths(target: _Target, grid: _Grid) -> FloatArray:
    """Bandwidths of the coarse search: geometric from 1.5 bins (a blob narrower than that is
    mostly the window's leakage) to 0.6 times the grid's reach (at least 3 times that)."""
    low = 1.5 * target.bin_width
    high = max(3.0 * low, 0.6 * float(grid.edges[-1]))
    return np.geomspace(low, high, _COARSE_BANDWIDTHS)


@dataclass(frozen=True)
class _Coarse:
    bandwidth: float
    design: _Design
    residual: float
    baseline: _Design
    baseline_residual: float


def _coarse(target: _Target, grid: _Grid, bandwidth: float, max_regions: int) -> _Coarse:
    """Pursuit over the grid's sectors at one bandwidth, and the best single isotropic band."""
    cells = target.model(bandwidth, _CELL_NODES_PER_WIDTH).spectra(grid.cells(), np.float32)
    # least squares weighted by 1 / (target + floor): (x - y)^2 / y ~ 4 (sqrt(x) - sqrt(y))^2,
    # the square-root objective of the refinement, kept linear in the weights
    scale = 1.0 / np.sqrt(target.values + _PURSUIT_FLOOR * float(target.values.max()))
    basis = cells[:, target.mask] * scale.astype(np.float32)  # (K, P): the Gram by one sgemm
    gram = (basis @ basis.T).astype(np.float64)
    rhs = basis.astype(np.float64) @ (target.values * scale)
    dictionary = _Dictionary(gram, rhs, grid)
    chosen, weights, residual = _pursuit(dictionary, max_regions)
    design = _Design(
        np.array([dictionary.sector(s) for s in chosen]),
        weights,
        bandwidth,
        tuple(dictionary.is_isotropic(s) for s in chosen),
    )
    band, gain = dictionary.best(np.zeros(len(rhs)), isotropic_only=True)
    unit = dictionary.unit(band)
    norm = float(unit @ gram @ unit)
    baseline = _Design(
        np.array([dictionary.sector(band)]),
        np.array([max(float(unit @ rhs), 0.0) / max(norm, 1e-300)]),
        bandwidth,
        (True,),
    )
    return _Coarse(bandwidth, design, residual, baseline, -gain)


# -- continuous refinement ---------------------------------------------------------------------


def _masked(model: SectorModel, sectors: FloatArray, target: Any) -> FloatArray:
    """Spectra of sectors on the fit's bins, (K, P) float64, computed in float32 (the
    refinement's differences are >= 1e-4 of the values; float32 resolves 6e-8) and only on
    the rows the mask uses."""
    rows = np.flatnonzero(target.mask.any(axis=1))
    partial = model.spectra(sectors, np.float32, rows)
    return np.asarray(partial[:, target.mask[rows]], dtype=np.float64)


def _boundary_derivatives(
    model: SectorModel, target: _Target, sectors: FloatArray, values: FloatArray
) -> FloatArray:
    r"""Derivatives of masked sector spectra with respect to their four bounds.

    A sector's spectrum is the area average ``S = (1/A) \int_sector K dA`` of the node
    spectrum ``K``, so moving a bound adds or removes a boundary strip:

    - ``dS/dF_max = 2 F_max / (F_max^2 - F_min^2) (K_arc(F_max) - S)``,
      ``dS/dF_min = -2 F_min / (F_max^2 - F_min^2) (K_arc(F_min) - S)``,
    - ``dS/dtheta_max = (K_ray(theta_max) - S) / (theta_max - theta_min)``, and minus the
      same at ``theta_min``,

    where ``K_arc(F)`` is the spectrum of the arc ``[F, F] x [theta_min, theta_max]`` and
    ``K_ray(theta)`` that of the ray ``[F_min, F_max] x [theta, theta]`` (area-uniform: density
    ``2F / (F_max^2 - F_min^2)``), both again sectors, each with one quadrature axis only.
    A degenerate side (width zero) has no strip; its derivatives come out as 0 here and the
    caller takes a finite difference instead.

    Returns
    -------
    ndarray, shape (R, 4, P)
        ``d values[r] / d (F_min, F_max, theta_min, theta_max)`` (theta in degrees).
    """
    count = len(sectors)
    boundaries = []
    for f_lo, f_hi, t_lo, t_hi in sectors:
        boundaries += [
            (f_lo, f_lo, t_lo, t_hi),
            (f_hi, f_hi, t_lo, t_hi),
            (f_lo, f_hi, t_lo, t_lo),
            (f_lo, f_hi, t_hi, t_hi),
        ]
    strips = _masked(model, np.array(boundaries), target).reshape(count, 4, -1)
    out = np.zeros_like(strips)
    for region, (f_lo, f_hi, t_lo, t_hi) in enumerate(sectors):
        ring = f_hi * f_hi - f_lo * f_lo
        if ring > 0:
            out[region, 0] = -2.0 * f_lo / ring * (strips[region, 0] - values[region])
            out[region, 1] = 2.0 * f_hi / ring * (strips[region, 1] - values[region])
        span = t_hi - t_lo
        if span > 0:
            out[region, 2] = -(strips[region, 2] - values[region]) / span
            out[region, 3] = (strips[region, 3] - values[region]) / span
    return out


def _refine(target: _Target, design: _Design, max_evaluations: int = 30) -> _Design:
    """Refine bounds, weights and bandwidth of a design (square-root least squares).

    Parameters per region: ``F_min``, ``F_max - F_min`` (>= 0), and unless isotropic the
    orientation centre and half-width (0 to 90 degrees); its weight (>= 0); then ``log a``.
    Jacobian: the boundary integrals of :func:`_boundary_derivatives` (finite differences
    for degenerate sides and for ``a``).
    """
    step_f = 1e-3 * target.bin_width
    top = math.sqrt(2.0) * target.nyquist  # the corners of the frequency grid
    layout: list[tuple[str, int]] = []
    start: list[float] = []
    lower: list[float] = []
    upper: list[float] = []

    def add(kind: str, region: int, value: float, low: float, high: float) -> None:
        layout.append((kind, region))
        start.append(min(max(value, low), high))
        lower.append(low)
        upper.append(high)

    for region, (f_lo, f_hi, t_lo, t_hi) in enumerate(design.sectors):
        single_f, single_t = design.point(region)
        add("f", region, f_lo, 0.0, top)
        if not single_f:
            add("w", region, f_hi - f_lo, 0.0, top)
        if not design.isotropic[region]:
            add("c", region, 0.5 * (t_lo + t_hi), -math.inf, math.inf)
            if not single_t:
                add("h", region, 0.5 * (t_hi - t_lo), 0.0, 90.0)
    for region, weight in enumerate(design.weights):
        add("rho", region, float(weight), 0.0, math.inf)
    log_a = math.log(design.bandwidth)
    low_a = math.log(0.5 * target.bin_width)
    add("a", 0, log_a, min(low_a, log_a), max(math.log(top), log_a))
    count = len(design.weights)

    def unpack(x: FloatArray) -> tuple[FloatArray, FloatArray, float]:
        sectors = np.array(design.sectors, dtype=np.float64)
        weights = np.zeros(count)
        centres = np.zeros(count)
        bandwidth = design.bandwidth
        for (kind, region), value in zip(layout, x, strict=True):
            if kind == "f":
                sectors[region, 0] = value
                if design.point(region)[0]:
                    sectors[region, 1] = value
            elif kind == "w":
                sectors[region, 1] = sectors[region, 0] + value
            elif kind == "c":
                centres[region] = value
                if design.point(region)[1]:
                    sectors[region, 2] = sectors[region, 3] = value
            elif kind == "h":
                sectors[region, 2] = centres[region] - value
                sectors[region, 3] = centres[region] + value
            elif kind == "rho":
                weights[region] = value
            else:
                bandwidth = math.exp(value)
        return sectors, weights, bandwidth

    cache: dict[bytes, tuple[FloatArray, SectorModel]] = {}

    def spectra(x: FloatArray) -> tuple[FloatArray, SectorModel]:
        key = x.tobytes()
        if key not in cache:
            sectors, _, bandwidth = unpack(x)
            model = target.model(bandwidth)
            cache.clear()
            cache[key] = (_masked(model, sectors, target), model)
        return cache[key]

    def root(values: FloatArray) -> FloatArray:
        return np.sqrt(np.maximum(values, 0.0) + target.floor)

    def residuals(x: FloatArray) -> FloatArray:
        values, _ = spectra(x)
        _, weights, _ = unpack(x)
        return root(weights @ values) - target.root

    def jacobian(x: FloatArray) -> FloatArray:
        values, model = spectra(x)
        sectors, weights, bandwidth = unpack(x)
        mixture = weights @ values
        bounds = _boundary_derivatives(model, target, sectors, values)
        columns = np.zeros((len(target.values), len(x)))
        degenerate: list[tuple[int, int, float]] = []
        for column, (kind, region) in enumerate(layout):
            lo, hi = bounds[region, 0], bounds[region, 1]
            if kind == "rho":
                columns[:, column] = values[region]
            elif kind in ("f", "w"):
                if sectors[region, 1] <= sectors[region, 0]:  # a single F: no boundary strip
                    degenerate.append((column, region, step_f))
                elif kind == "f":
                    columns[:, column] = weights[region] * (lo + hi)
                else:
                    columns[:, column] = weights[region] * hi
            elif kind in ("c", "h"):
                t_lo, t_hi = bounds[region, 2], bounds[region, 3]
                if sectors[region, 3] <= sectors[region, 2]:  # a single direction
                    degenerate.append((column, region, 0.02))
                elif kind == "c":
                    columns[:, column] = weights[region] * (t_lo + t_hi)
                else:
                    columns[:, column] = weights[region] * (t_hi - t_lo)
        if degenerate:  # sides of width 0: one-sided finite differences
            moved_sectors = []
            for column, region, step in degenerate:
                moved = x.copy()
                moved[column] += step
                moved_sectors.append(unpack(moved)[0][region])
            moved_values = _masked(model, np.array(moved_sectors), target)
            for (column, region, step), row in zip(degenerate, moved_values, strict=True):
                columns[:, column] = weights[region] * (row - values[region]) / step
        step_a = 1e-3
        moved_model = target.model(bandwidth * math.exp(step_a))
        moved_mixture = weights @ _masked(moved_model, sectors, target)
        columns[:, -1] = (moved_mixture - mixture) / step_a
        return columns / (2.0 * root(mixture))[:, None]

    result = optimize.least_squares(
        residuals,
        np.array(start),
        jac=jacobian,
        bounds=(np.array(lower), np.array(upper)),
        method="trf",
        x_scale="jac",
        max_nfev=max_evaluations,
        ftol=_REFINE_TOLERANCE,
        xtol=_REFINE_TOLERANCE,
    )
    sectors, weights, bandwidth = unpack(result.x)
    return _Design(sectors, weights, bandwidth, design.isotropic, float(np.sum(result.fun**2)))


# -- merging, snapping, pruning ----------------------------------------------------------------


def _arc(sector: FloatArray) -> tuple[float, float]:
    """``(start, length)`` of a sector's orientation arc on the 180-degree circle."""
    length = min(float(sector[3] - sector[2]), 180.0)
    return float(sector[2]) % 180.0, length


def _arc_union(first: tuple[float, float], second: tuple[float, float]) -> tuple[float, float]:
    """The shortest arc (start, length) of the 180-degree circle covering two arcs."""
    best = (0.0, 180.0)
    for start, _ in (first, second):
        length = max((s - start) % 180.0 + n for s, n in (first, second))
        if length < best[1]:
            best = (start, length)
    return best


def _touch(first: FloatArray, second: FloatArray, iso: tuple[bool, bool], gap_f: float) -> bool:
    """Whether two regions are neighbours: frequency ranges within ``gap_f`` and arcs within
    20 degrees of each other (or one of them isotropic)."""
    if first[0] > second[1] + gap_f or second[0] > first[1] + gap_f:
        return False
    if iso[0] or iso[1]:
        return True
    one, two = _arc(first), _arc(second)
    _, length = _arc_union(one, two)
    return length <= one[1] + two[1] + 20.0


def _merged(design: _Design, first: int, second: int) -> _Design:
    """``design`` with regions ``first`` and ``second`` replaced by their bounding sector."""
    a, b = design.sectors[first], design.sectors[second]
    isotropic = design.isotropic[first] or design.isotropic[second]
    start, length = (0.0, 180.0) if isotropic else _arc_union(_arc(a), _arc(b))
    if length >= 180.0:
        isotropic, start, length = True, 0.0, 180.0
    sector = np.array([min(a[0], b[0]), max(a[1], b[1]), start, start + length])
    keep = [i for i in range(len(design)) if i not in (first, second)]
    return _Design(
        np.vstack([design.sectors[keep], sector[None]]),
        np.append(design.weights[keep], design.weights[first] + design.weights[second]),
        design.bandwidth,
        (*(design.isotropic[i] for i in keep), isotropic),
    )


def _with_linear_weights(target: _Target, design: _Design) -> _Design:
    values = _masked(target.model(design.bandwidth), design.sectors, target)
    weights = _linear_weights(target, values)
    return _Design(
        design.sectors,
        weights,
        design.bandwidth,
        design.isotropic,
        target.objective(weights @ values),
    )


def _merge_neighbours(target: _Target, design: _Design, max_regions: int, gap_f: float) -> _Design:
    """Merge touching regions while it costs little (or while there are too many)."""
    while len(design) > 1:
        options = []
        for first in range(len(design)):
            for second in range(first + 1, len(design)):
                iso = (design.isotropic[first], design.isotropic[second])
                if len(design) > max_regions or _touch(
                    design.sectors[first], design.sectors[second], iso, gap_f
                ):
                    merged = _with_linear_weights(target, _merged(design, first, second))
                    options.append((merged.objective, first, second, merged))
        if not options:
            break
        options.sort(key=lambda option: option[0])
        forced = len(design) > max_regions
        if not forced and options[0][0] > design.objective * (1.0 + _MERGE_SCREEN):
            break  # even the best merge is far worse before refitting
        refined = _refine(target, options[0][3], max_evaluations=12)
        if len(design) <= max_regions and refined.objective > design.objective * (
            1.0 + _MERGE_TOLERANCE
        ):
            break
        design = refined
    return design


def _simplify(target: _Target, design: _Design) -> _Design:
    """Collapse narrow sides to single values where that costs little.

    A region narrower than :data:`_POINT_WIDTHS` kernel widths along F (or along its arc) is
    tried as a single frequency (its mean F) or direction (its centre), refitted with that side
    kept single; it is kept so if the objective rises by at most :data:`_MERGE_TOLERANCE`. A
    blob of width ``w`` is equally a point seen through a kernel of width ``w`` or a small
    sector seen through a narrower kernel; the simpler description pins the bandwidth down.
    """
    for region in np.argsort(-design.weights, kind="stable"):
        f_lo, f_hi, t_lo, t_hi = design.sectors[region]
        width = target.model(design.bandwidth).width
        single_f, single_t = design.point(region)
        narrow_f = not single_f and f_hi - f_lo < _POINT_WIDTHS * width
        arc = f_hi * math.radians(t_hi - t_lo)
        narrow_t = not (single_t or design.isotropic[region]) and arc < _POINT_WIDTHS * width
        options = [(narrow_f, narrow_t)]
        if narrow_f and narrow_t:
            options += [(True, False), (False, True)]
        for collapse_f, collapse_t in options:
            if not (collapse_f or collapse_t):
                continue
            sectors = np.array(design.sectors)
            if collapse_f:
                mean = _area_mean_frequency(f_lo, f_hi)
                sectors[region, :2] = mean
            if collapse_t:
                sectors[region, 2:] = 0.5 * (t_lo + t_hi)
            points = [design.point(i) for i in range(len(design))]
            points[region] = (single_f or collapse_f, single_t or collapse_t)
            trial = _refine(
                target,
                _Design(
                    sectors,
                    design.weights,
                    design.bandwidth,
                    design.isotropic,
                    points=tuple(points),
                ),
                max_evaluations=12,
            )
            if trial.objective <= design.objective * (1.0 + _MERGE_TOLERANCE):
                design = trial
                break
    return design


def _area_mean_frequency(f_lo: float, f_hi: float) -> float:
    """Mean F of an area-uniform band: ``2/3 (b^3 - a^3) / (b^2 - a^2)``."""
    if f_hi <= f_lo:
        return float(f_hi)
    return float(2.0 / 3.0 * (f_hi**3 - f_lo**3) / (f_hi**2 - f_lo**2))


def _tidy(target: _Target, design: _Design) -> _Design:
    """Snap wide sectors to isotropic and tiny frequencies to 0 (a region within a quarter
    bin of DC is a blob at DC: ``[0, 0]``, isotropic), drop negligible regions, refit if
    anything changed."""
    changed = False
    sectors = np.array(design.sectors)
    isotropic = list(design.isotropic)
    bin_width = target.bin_width
    for region in range(len(design)):
        if sectors[region, 1] < 0.25 * bin_width and sectors[region, 1] > 0.0:
            sectors[region] = (0.0, 0.0, 0.0, 180.0)
            isotropic[region] = True
            changed = True
        elif 0.0 < sectors[region, 0] < 0.02 * bin_width:
            sectors[region, 0] = 0.0
            changed = True
        if not isotropic[region] and sectors[region, 3] - sectors[region, 2] >= _ISOTROPIC_SPAN:
            isotropic[region] = True
            sectors[region, 2:] = (0.0, 180.0)
            changed = True
    design = _Design(sectors, design.weights, design.bandwidth, tuple(isotropic), design.objective)
    share = design.weights / max(float(design.weights.sum()), 1e-300)
    keep = [i for i in range(len(design)) if share[i] >= _MIN_SHARE]
    if len(keep) < len(design):
        design = design.subset(keep)
        changed = True
    if changed:
        design = _refine(target, design, max_evaluations=12)
    return design


# -- the spec ----------------------------------------------------------------------------------


def _significant(value: float, digits: int = 4) -> float:
    return float(f"{value:.{digits}g}")


def _region_dict(sector: FloatArray, isotropic: bool, weight: float) -> dict[str, Any]:
    f_lo = max(0.0, _significant(float(sector[0])))
    f_hi = max(f_lo, _significant(float(sector[1])))
    if isotropic:
        orientation = [0.0, 360.0]
    else:
        centre = (0.5 * (float(sector[2]) + float(sector[3]))) % 180.0
        half = 0.5 * (float(sector[3]) - float(sector[2]))
        low, high = round(centre - half, 2), round(centre + half, 2)
        if low < 0.0:  # the same spectrum half a turn on: keep theta_min >= 0
            low, high = round(low + 180.0, 2), round(high + 180.0, 2)
        orientation = [low, max(low, high)]
    return {"frequency": [f_lo, f_hi], "orientation": orientation, "weight": weight}


def _design_spec(
    design: _Design,
    name: str,
    description: str,
    colormap: Sequence[tuple[float, str]],
    window: Window,
    seed: int,
) -> NoiseSpec:
    order = np.argsort(-design.weights, kind="stable")
    total = float(design.weights.sum())
    regions = [
        _region_dict(
            design.sectors[i], design.isotropic[i], round(float(design.weights[i]) / total, 4)
        )
        for i in order
    ]
    if not any(region["weight"] > 0 for region in regions):
        regions[0]["weight"] = 1.0
    return parse_spec(
        {
            "format": "gabor-noise-spec",
            "version": 3,
            "name": name,
            "description": description,
            "seed": seed,
            "kernel": {"bandwidth": _significant(design.bandwidth)},
            "regions": regions,
            "colormap": {"stops": [[p, c] for p, c in colormap]},
            "view": {"window": list(window)},
        }
    )


# -- the public entry point ------------------------------------------------------------------


@dataclass(frozen=True)
class FitResult:
    """A spec fitted to an exemplar, with the fit's figures (see :func:`fit`).

    Attributes
    ----------
    spec : NoiseSpec
        The fitted design: at most ``regions`` regions, the fitted bandwidth, the colormap of
        :func:`exemplar_colormap`, ``view.window`` = the exemplar's window.
    fidelity : float
        TV distance between the exemplar's Welch spectrum and the spec's expected Welch
        spectrum (:func:`designer.spectrum.fidelity`, 0 = identical shapes).
    baseline : NoiseSpec
        The best single isotropic band (same kernel fit, same colormap and window).
    baseline_fidelity : float
        Its TV distance, the figure ``fidelity`` is to beat.
    exemplar : Exemplar
    fx, fy : ndarray of float64, shape (M,)
        Frequency axes of the spectra, cycles per unit.
    exemplar_spectrum : ndarray of float64, shape (M, M)
        The exemplar's Welch spectrum (``[i, j]`` at ``(fx[j], fy[i])``, f_y up).
    fitted_spectrum, baseline_spectrum : ndarray of float64, shape (M, M)
        Expected Welch spectra of ``spec`` and ``baseline``.
    segment : int
        Welch segment side ``M``, pixels.
    seconds : float
        Wall time of the fit (reading the file included).
    """

    spec: NoiseSpec
    fidelity: float
    baseline: NoiseSpec
    baseline_fidelity: float
    exemplar: Exemplar
    fx: FloatArray
    fy: FloatArray
    exemplar_spectrum: FloatArray
    fitted_spectrum: FloatArray
    baseline_spectrum: FloatArray
    segment: int
    seconds: float


def _fit_designs(
    exemplar: Exemplar, target: _Target, grid: _Grid, regions: int
) -> tuple[_Design, _Design]:
    """The fitted design and the best single isotropic band (steps 4-6 of the module doc).

    The coarse pursuit runs on a Welch spectrum with half the segment side (4 times fewer
    bins, less noise); the refinement on the full one. The two best coarse designs get a
    short refinement, the better one a full one.
    """
    coarse_segment = max(8, target.segment // 2)
    _, _, coarse_spectrum = measured_spectrum(exemplar.grey, target.spacing, coarse_segment)
    coarse_target = _Target.of(coarse_spectrum, coarse_segment, target.spacing)
    coarse = [
        _coarse(coarse_target, grid, a, regions) for a in _coarse_bandwidths(coarse_target, grid)
    ]
    coarse.sort(key=lambda c: c.residual)
    starts = [_refine(target, c.design, max_evaluations=8) for c in coarse[:_REFINED_CANDIDATES]]
    design = _refine(target, min(starts, key=lambda d: d.objective), max_evaluations=30)
    gap = 2.0 * float(grid.edges[1] - grid.edges[0])
    design = _merge_neighbours(target, design, regions, gap)
    design = _tidy(target, design)
    design = _simplify(target, design)
    best_band = min(coarse, key=lambda c: c.baseline_residual)
    band = _refine(target, best_band.baseline, max_evaluations=20)
    if band.objective < design.objective:  # the band is a design too: never return worse
        design = band
    return design, band


def _check_regions(regions: int, source: str) -> int:
    if isinstance(regions, bool) or not isinstance(regions, int | np.integer):
        raise FitError(
            f"{source}: regions: {regions!r} is not an integer; allowed: 1 to {MAX_REGIONS}"
        )
    if not 1 <= int(regions) <= MAX_REGIONS:
        raise FitError(f"{source}: regions: {regions} is out of range; allowed: 1 to {MAX_REGIONS}")
    return int(regions)


def _name_for(source: str) -> str:
    if source == "<array>":
        return "exemplar"
    stem = Path(source).stem.strip()
    return stem or "exemplar"


def fit(
    image: str | os.PathLike[str] | ArrayLike | Exemplar,
    regions: int = DEFAULT_REGIONS,
    window: ArrayLike | None = None,
    size: int = DEFAULT_SIZE,
    *,
    name: str | None = None,
    seed: int = 0,
) -> FitResult:
    """Fit a spec (regions, bandwidth and colormap) to an exemplar image.

    Parameters
    ----------
    image : str, path-like, array_like or Exemplar
        The exemplar: a file OpenImageIO reads, pixels of shape (H, W) or (H, W, C), or an
        :class:`Exemplar` already loaded (``window`` and ``size`` are then ignored).
    regions : int
        Most regions of the result, 1 to 16.
    window : (x0, y0, x1, y1), optional
        Noise-unit window the exemplar covers; default :func:`default_window` (the longer
        side is one unit). It becomes the spec's ``view.window``, so the spec renders
        the exemplar's look over it.
    size : int
        Analysis size, pixels: the exemplar's longer side is resampled to at most this.
    name : str, optional
        The spec's name; default the file's stem.
    seed : int
        The spec's seed.

    Returns
    -------
    FitResult

    Raises
    ------
    FitError
        A bad option, or an image that is too small, constant or not finite (one line naming
        the file, the field and the allowed range).
    designer.imageio.ImageIOError
        The file cannot be read.

    Notes
    -----
    About 2-3 s of CPU for a 512 x 512 exemplar (``bench/bench_fit.py``), on one BLAS thread
    (threadpoolctl). The method is in the module docstring.
    """
    from threadpoolctl import threadpool_limits

    # Small matrix products: a second BLAS thread gains nothing, and on a busy machine its
    # spinning made the fit 3 times slower (bench/bench_fit.py).
    with threadpool_limits(limits=1, user_api="blas"):
        return _fit(image, regions, window, size, name, seed)


def _fit(
    image: str | os.PathLike[str] | ArrayLike | Exemplar,
    regions: int,
    window: ArrayLike | None,
    size: int,
    name: str | None,
    seed: int,
) -> FitResult:
    start = time.perf_counter()
    if isinstance(image, Exemplar):
        exemplar = image
    else:
        exemplar = load_exemplar(image, size=size, window=window)
    regions = _check_regions(regions, exemplar.source)
    segment = segment_for(exemplar.shape)
    spacing = exemplar.spacing
    fx, fy, measured = measured_spectrum(exemplar.grey, spacing, segment)
    target = _Target.of(measured, segment, spacing)
    grid = _candidate_grid(target)
    design, band = _fit_designs(exemplar, target, grid, regions)

    colormap = exemplar_colormap(exemplar)
    title = name or _name_for(exemplar.source)
    shown = os.path.basename(exemplar.source)
    spec = _design_spec(design, title, "", colormap, exemplar.window, seed)
    baseline = _design_spec(band, f"{title} (isotropic band)", "", colormap, exemplar.window, seed)
    shape = (segment, segment)
    _, _, fitted_spectrum = expected_welch_spectrum(spec, shape, spacing)
    _, _, baseline_spectrum = expected_welch_spectrum(baseline, shape, spacing)
    score = fidelity(measured, fitted_spectrum)
    baseline_score = fidelity(measured, baseline_spectrum)
    note = (
        f"Fitted to {shown} by gabor-designer fit: {len(spec.regions)} regions, spectrum TV "
        f"distance {score:.3f} (best isotropic band {baseline_score:.3f})."
    )
    spec = replace(spec, description=note)
    baseline = replace(
        baseline, description=f"Best single isotropic band for {shown}: TV {baseline_score:.3f}."
    )
    return FitResult(
        spec=spec,
        fidelity=score,
        baseline=baseline,
        baseline_fidelity=baseline_score,
        exemplar=exemplar,
        fx=fx,
        fy=fy,
        exemplar_spectrum=measured,
        fitted_spectrum=fitted_spectrum,
        baseline_spectrum=baseline_spectrum,
        segment=segment,
        seconds=time.perf_counter() - start,
    )
