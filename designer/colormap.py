"""Display mapping for 8- and 16-bit outputs (contract: Images).

An 8- or 16-bit image holds ``colormap(clamp(0.5 + n / 6, 0, 1))``: the unit-variance noise
``n`` is mapped so that +-3 sigma spans [0, 1], then looked up in the spec's colormap and
quantized. A phasor output (values in [-1, 1]) is mapped as ``0.5 + 0.5 * value``: the
``span`` argument below is the width of the range spread over [0, 1], 6 for the noise and 2
for a phasor output (``spec.output.display_span``). The lookup is piecewise linear between
stops, in the stored (sRGB-encoded) values:

- below the first stop's position the first colour is used, above the last stop's the last;
- between stops ``i`` and ``i + 1`` with ``p_i < p_{i+1}`` the colour is
  ``c_i + (u - p_i) / (p_{i+1} - p_i) * (c_{i+1} - c_i)``;
- stops with equal positions make a hard step: at ``u == p`` (and above) the colour is the
  *last* stop at that position, below it the segment ending at the first one.

This is the rule of ``shaders/lib/colormap.glsl`` (the GPU colormap), so CPU and GPU
display images agree up to float32 rounding.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Literal, overload

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "Stops",
    "apply_colormap",
    "lookup",
    "quantize",
    "srgb_to_linear",
    "stop_arrays",
    "to_display_unit",
]

Stops = Sequence[tuple[float, Sequence[float]]]
"""Colormap stops ``(position, (r, g, b))``, as :meth:`Colormap.resolved_stops` gives them."""


def to_display_unit(n: ArrayLike, span: float = 6.0) -> NDArray[np.float32]:
    """Map noise to the unit interval: ``clamp(0.5 + n / 6, 0, 1)`` (+-3 sigma to [0, 1]).

    Parameters
    ----------
    n : array_like of float, any shape
        Unit-variance noise values (or phasor values in [-1, 1] with ``span`` 2).
    span : float
        Width of the value range mapped onto [0, 1], centred on 0: ``0.5 + n / span``.
        6 (+-3 sigma) for the noise, 2 for a phasor output (``0.5 + 0.5 * value``).

    Returns
    -------
    u : ndarray of float32, same shape
        NaN maps to 0.
    """
    values = np.asarray(n, dtype=np.float32)
    unit = np.float32(0.5) + values / np.float32(span)
    return np.nan_to_num(np.clip(unit, 0.0, 1.0), nan=0.0).astype(np.float32, copy=False)


def stop_arrays(stops: Stops) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Check colormap stops and split them into positions and colours.

    Parameters
    ----------
    stops : sequence of (float, (float, float, float))
        At least one stop; positions non-decreasing.

    Returns
    -------
    positions : ndarray of float64, shape (S,)
    colours : ndarray of float64, shape (S, 3)

    Raises
    ------
    ValueError
        If there are no stops, a colour does not have 3 components, or positions decrease.
    """
    if len(stops) < 1:
        raise ValueError("stops: need at least one (position, (r, g, b)) stop")
    positions = np.array([float(position) for position, _ in stops], dtype=np.float64)
    colours = np.array([tuple(float(v) for v in colour) for _, colour in stops], dtype=np.float64)
    if colours.ndim != 2 or colours.shape[1] != 3:
        raise ValueError(f"stops: colours must be (r, g, b) triples, got shape {colours.shape}")
    if not (np.all(np.isfinite(positions)) and np.all(np.isfinite(colours))):
        raise ValueError("stops: positions and colours must be finite")
    if np.any(np.diff(positions) < 0):
        raise ValueError(f"stops: positions {positions.tolist()} must be non-decreasing")
    return positions, colours


def _stops_at_or_below(
    positions: NDArray[np.float64], values: NDArray[np.float64]
) -> NDArray[np.intp]:
    """How many stop positions are ``<= value`` (NaN counts all): ``searchsorted(side="right")``.

    For the few stops of a colormap one comparison pass per stop is several times faster than
    ``np.searchsorted``; NaN sorts after every position there too.
    """
    if len(positions) > 32:
        return np.searchsorted(positions, values, side="right")
    count = np.zeros(values.shape, dtype=np.intp)
    for position in positions:
        count += ~(values < position)
    return count


def lookup(u: ArrayLike, stops: Stops) -> NDArray[np.float32]:
    """Look up unit values in a piecewise-linear colormap (the rule in the module docstring).

    Parameters
    ----------
    u : array_like of float, shape (...)
        Positions in the colormap, normally in [0, 1]; values outside clamp to the end colours.
    stops : sequence of (float, (float, float, float))
        ``(position, (r, g, b))`` with non-decreasing positions.

    Returns
    -------
    rgb : ndarray of float32, shape (..., 3)
    """
    positions, colours = stop_arrays(stops)
    values = np.asarray(u, dtype=np.float64)
    last = len(positions) - 1
    # Segment k runs from stop k to stop min(k + 1, last); u picks the last stop whose position
    # is <= u (stop 0 before the first). Per-segment tables keep the work per pixel to a count
    # of stops, small gathers and float64 arithmetic per channel (no (..., 3) index arrays):
    # the same operations in the same order as indexing the stops directly.
    low = np.clip(_stops_at_or_below(positions, values) - 1, 0, last)
    high = np.minimum(np.arange(len(positions)) + 1, last)
    span = positions[high] - positions
    # Inside a segment p_low <= u < p_high, so span > 0; at the end span is 0 (t = 0).
    flat = span <= 0
    t = (values - positions[low]) / np.where(flat, 1.0, span)[low]
    t = np.clip(np.where(flat[low], 0.0, t), 0.0, 1.0)
    rgb = np.empty((*values.shape, 3), dtype=np.float32)
    for channel in range(3):
        start_colour = colours[:, channel]
        rise = start_colour[high] - start_colour
        rgb[..., channel] = start_colour[low] + t * rise[low]
    return rgb


def apply_colormap(n: ArrayLike, stops: Stops, span: float = 6.0) -> NDArray[np.float32]:
    """Colour noise for display: ``colormap(clamp(0.5 + n / 6, 0, 1))``.

    Matches ``shaders/lib/colormap.glsl`` (same piecewise-linear rule, see the module
    docstring).

    Parameters
    ----------
    n : array_like of float, shape (H, W)
        Unit-variance noise.
    stops : sequence of (float, (float, float, float))
        Colormap stops, e.g. ``spec.colormap.resolved_stops()``; colours sRGB-encoded in [0, 1].
    span : float
        See :func:`to_display_unit`: 6 for the noise, 2 for a phasor output
        (``spec.output.display_span``).

    Returns
    -------
    rgb : ndarray of float32, shape (H, W, 3)
        sRGB-encoded colours in [0, 1].

    Examples
    --------
    >>> grey = ((0.0, (0.0, 0.0, 0.0)), (1.0, (1.0, 1.0, 1.0)))
    >>> apply_colormap(np.array([[-3.0, 0.0, 3.0]]), grey)[0, :, 0].tolist()
    [0.0, 0.5, 1.0]
    """
    return lookup(to_display_unit(n, span), stops)


def srgb_to_linear(values: ArrayLike) -> NDArray[np.float64]:
    """sRGB-encoded values to linear light (the IEC 61966-2-1 transfer function).

    Parameters
    ----------
    values : array_like of float, any shape
        Encoded values in [0, 1].

    Returns
    -------
    linear : ndarray of float64, same shape

    Examples
    --------
    >>> srgb_to_linear([0.0, 0.5, 1.0]).round(4).tolist()
    [0.0, 0.214, 1.0]
    """
    encoded = np.asarray(values, dtype=np.float64)
    return np.where(encoded <= 0.04045, encoded / 12.92, ((encoded + 0.055) / 1.055) ** 2.4)


@overload
def quantize(values: ArrayLike, bits: Literal[8]) -> NDArray[np.uint8]: ...
@overload
def quantize(values: ArrayLike, bits: Literal[16]) -> NDArray[np.uint16]: ...
@overload
def quantize(values: ArrayLike, bits: int) -> NDArray[np.uint8] | NDArray[np.uint16]: ...


def quantize(values: ArrayLike, bits: int) -> NDArray[np.uint8] | NDArray[np.uint16]:
    """Quantize values in [0, 1] to 8- or 16-bit integers, rounding half up.

    ``q = floor(clamp(v, 0, 1) * (2**bits - 1) + 0.5)``; NaN maps to 0.

    Parameters
    ----------
    values : array_like of float, any shape
    bits : {8, 16}

    Returns
    -------
    q : ndarray of uint8 (bits 8) or uint16 (bits 16), same shape
    """
    if bits not in (8, 16):
        raise ValueError(f"bits: {bits!r} is not allowed; expected 8 or 16")
    scale = float(2**bits - 1)
    clamped = np.nan_to_num(np.clip(np.asarray(values, dtype=np.float64), 0.0, 1.0), nan=0.0)
    levels = np.floor(clamped * scale + 0.5)
    if bits == 8:
        return levels.astype(np.uint8)
    return levels.astype(np.uint16)
