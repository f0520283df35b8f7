"""The exemplar: reading and preparing the image a design is fitted to (step 1 of
:mod:`designer.fit`), its window and its Welch segment (step 2)."""

from __future__ import annotations

import math
import os
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..imageio import read_image

DEFAULT_SIZE = 512
"""Default analysis size: the exemplar's longer side is resampled to at most this, pixels."""

MAX_SIZE = 4096
"""Largest analysis size, pixels."""

MIN_SIDE = 64
"""Smallest exemplar side, pixels (after resampling): below it the spectrum is too coarse."""

MAX_SEGMENT = 128
"""Largest Welch segment side, pixels (the fit's frequency grid is segment x segment)."""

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
