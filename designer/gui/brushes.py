"""Brushes that paint variation maps on the preview: pure numpy, no window, no GL.

A painted map is a numpy array over the spec's ``view.window`` with the pixel convention of
image fields (docs/variation.md): pixel (row r, column c) of an H x W map sits at
``x = x0 + (c + 0.5) (x1 - x0) / W``, ``y = y1 - (r + 0.5) (y1 - y0) / H`` (row 0 at the top).

Three brushes, each a stroke (a polyline in noise units) stamped as discs of a radius
(noise units) with a hardness (the fraction of the radius at full strength; beyond it the
weight falls smoothly to 0 at the radius):

- *Comb*: the rotation follows the stroke. The map holds doubled-angle unit vectors
  ``(cos 2 phi, sin 2 phi)`` (orientations are defined modulo 180 degrees), blended towards the
  stroke direction's, and is saved as degrees in [0, 180) (:func:`comb_degrees`).
- *Mask*: paint (towards 1) or erase (towards 0) the selected region's mask.
- *Scale*: blend the frequency scale towards a factor (> 0).

Each stroke returns a new map (the input is not changed), so one stroke is one undo step.
A stroke being dragged is a :class:`LiveStroke`: it stamps each new stretch of the drag as the
mouse moves (only the pixels under a stamp's disc are touched) and gives the map so far at any
time, so the preview can follow the brush; :func:`paint_stroke` is a live stroke fed the whole
polyline at once, so the map at the release is the same either way, bit for bit.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "BRUSH_KINDS",
    "Brush",
    "LiveStroke",
    "brush_weights",
    "comb_degrees",
    "comb_vectors",
    "empty_map",
    "paint_stroke",
    "pixel_centres",
    "stroke_samples",
]

BRUSH_KINDS = ("comb", "mask", "scale")
"""The brushes: rotation follows the stroke; region mask; frequency scale."""

Window = tuple[float, float, float, float]


@dataclass(frozen=True)
class Brush:
    """One brush's settings.

    Attributes
    ----------
    kind : {"comb", "mask", "scale"}
    radius : float
        Noise units, > 0.
    hardness : float
        In [0, 1]: the fraction of the radius painted at full strength.
    strength : float
        In (0, 1]: how far one stamp moves a pixel at full weight towards the target.
    erase : bool
        Mask only: paint towards 0 instead of 1.
    factor : float
        Scale only: the target frequency scale (> 0).
    """

    kind: str = "comb"
    radius: float = 0.5
    hardness: float = 0.5
    strength: float = 1.0
    erase: bool = False
    factor: float = 2.0

    def __post_init__(self) -> None:
        if self.kind not in BRUSH_KINDS:
            raise ValueError(f"brush {self.kind!r}; expected one of {', '.join(BRUSH_KINDS)}")
        if not self.radius > 0:
            raise ValueError(f"brush radius {self.radius}; expected > 0")
        if not 0 <= self.hardness <= 1:
            raise ValueError(f"brush hardness {self.hardness}; expected 0 to 1")
        if not 0 < self.strength <= 1:
            raise ValueError(f"brush strength {self.strength}; expected in (0, 1]")
        if not self.factor > 0:
            raise ValueError(f"brush scale factor {self.factor}; expected > 0")


def empty_map(kind: str, shape: tuple[int, int]) -> NDArray[np.float64]:
    """The map a brush starts from: the field's identity everywhere.

    Parameters
    ----------
    kind : {"comb", "mask", "scale"}
    shape : (int, int)
        ``(H, W)`` pixels.

    Returns
    -------
    ndarray of float64
        Comb: shape (H, W, 2), the doubled-angle vector of rotation 0, ``(1, 0)``. Mask: shape
        (H, W), 1 (the whole region drawn). Scale: shape (H, W), 1.
    """
    height, width = shape
    if kind == "comb":
        values = np.zeros((height, width, 2))
        values[..., 0] = 1.0
        return values
    if kind in ("mask", "scale"):
        return np.ones((height, width))
    raise ValueError(f"brush {kind!r}; expected one of {', '.join(BRUSH_KINDS)}")


def pixel_centres(window: Window, shape: tuple[int, int]) -> NDArray[np.float64]:
    """The noise-space points of a map's pixel centres.

    Parameters
    ----------
    window : (x0, y0, x1, y1)
        Noise units the map covers.
    shape : (int, int)
        ``(H, W)``.

    Returns
    -------
    ndarray of float64, shape (H, W, 2)
        ``(x, y)`` per pixel, row 0 at the top (largest y).
    """
    x0, y0, x1, y1 = window
    height, width = shape
    xs = x0 + (np.arange(width) + 0.5) * (x1 - x0) / width
    ys = y1 - (np.arange(height) + 0.5) * (y1 - y0) / height
    grid_x, grid_y = np.meshgrid(xs, ys)
    return np.stack([grid_x, grid_y], axis=-1)


def brush_weights(
    window: Window, shape: tuple[int, int], center: ArrayLike, radius: float, hardness: float
) -> NDArray[np.float64]:
    """A disc stamp's weight at every pixel.

    Parameters
    ----------
    window : (x0, y0, x1, y1)
    shape : (int, int)
        ``(H, W)``.
    center : array_like of 2 float
        Noise units.
    radius : float
        Noise units, > 0: the weight is 0 at and beyond it.
    hardness : float
        In [0, 1]: the weight is 1 within ``hardness * radius``, then falls as a smoothstep
        to 0 at ``radius``.

    Returns
    -------
    ndarray of float64, shape (H, W)
        In [0, 1].
    """
    points = pixel_centres(window, shape)
    cx, cy = np.asarray(center, dtype=np.float64).reshape(2)
    distance = np.hypot(points[..., 0] - cx, points[..., 1] - cy)
    inner = hardness * radius
    if radius - inner <= 0:
        return (distance < radius).astype(np.float64)
    t = np.clip((radius - distance) / (radius - inner), 0.0, 1.0)
    weights: NDArray[np.float64] = t * t * (3.0 - 2.0 * t)
    return weights


def stroke_samples(
    points: ArrayLike, spacing: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Stamp centres along a polyline, and the stroke's direction at each.

    Parameters
    ----------
    points : array_like of float, shape (N, 2)
        The stroke as dragged, noise units (N >= 1).
    spacing : float
        Largest distance between stamps, noise units, > 0.

    Returns
    -------
    centres : ndarray of float64, shape (M, 2)
        The polyline's vertices and points between them, at most ``spacing`` apart.
    directions : ndarray of float64, shape (M, 2)
        The unit direction of the segment each centre lies on (a centre's own segment; the
        first segment for the first vertex); ``(0, 0)`` for a stroke that does not move.
    """
    xy = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    centres = [xy[0]]
    directions: list[NDArray[np.float64]] = []
    for start, end in itertools.pairwise(xy):
        step = end - start
        length = float(np.hypot(*step))
        if length == 0.0:
            continue
        unit = step / length
        if not directions:
            directions.append(unit)
        count = max(1, int(np.ceil(length / spacing)))
        for k in range(1, count + 1):
            centres.append(start + step * (k / count))
            directions.append(unit)
    if not directions:
        return np.asarray(centres[:1]), np.zeros((1, 2))
    return np.asarray(centres), np.asarray(directions)


def comb_vectors(directions: ArrayLike) -> NDArray[np.float64]:
    """Doubled-angle unit vectors of stroke directions: rotation 0 is along +x.

    Parameters
    ----------
    directions : array_like of float, shape (..., 2)
        Unit (or zero) direction vectors.

    Returns
    -------
    ndarray of float64, shape (..., 2)
        ``(cos 2 phi, sin 2 phi)`` with ``phi`` the direction's angle; a zero direction gives
        a zero vector (it changes nothing).
    """
    d = np.asarray(directions, dtype=np.float64)
    dx, dy = d[..., 0], d[..., 1]
    return np.stack([dx * dx - dy * dy, 2.0 * dx * dy], axis=-1)


def comb_degrees(vectors: ArrayLike) -> NDArray[np.float64]:
    """A comb map's rotation in degrees, in [0, 180).

    Parameters
    ----------
    vectors : array_like of float, shape (H, W, 2)
        Doubled-angle vectors (any length; a zero vector reads as 0, as in the field sampler).

    Returns
    -------
    ndarray of float64, shape (H, W)
    """
    v = np.asarray(vectors, dtype=np.float64)
    degrees = np.degrees(np.arctan2(v[..., 1], v[..., 0])) / 2.0
    degrees = np.where(degrees < 0, degrees + 180.0, degrees)
    return np.where(degrees >= 180.0, 0.0, degrees)


def _stamp_box(
    window: Window, shape: tuple[int, int], center: NDArray[np.float64], radius: float
) -> tuple[int, int, int, int]:
    """Rows and columns ``[r0, r1) x [c0, c1)`` holding every pixel centre within ``radius``
    of ``center`` (a pixel or two more: the weight is 0 beyond the radius anyway)."""
    x0, y0, x1, y1 = window
    height, width = shape
    dx, dy = (x1 - x0) / width, (y1 - y0) / height
    cx, cy = float(center[0]), float(center[1])
    c0 = max(0, math.floor((cx - radius - x0) / dx - 0.5))
    c1 = min(width, math.ceil((cx + radius - x0) / dx + 0.5) + 1)
    r0 = max(0, math.floor((y1 - (cy + radius)) / dy - 0.5))
    r1 = min(height, math.ceil((y1 - (cy - radius)) / dy + 0.5) + 1)
    return r0, max(r0, r1), c0, max(c0, c1)


@dataclass
class LiveStroke:
    """A stroke being painted: each point added stamps the stretch of the drag up to it.

    Stamps are the same as :func:`paint_stroke`'s (a disc every quarter radius along the
    polyline, each moving the pixels under it ``strength * weight`` of the way towards the
    brush's target), computed only over the pixels under each disc, so any prefix of the drag
    gives, through :meth:`result`, the map :func:`paint_stroke` gives for that prefix.

    Attributes
    ----------
    brush : Brush
    window : (x0, y0, x1, y1)
        Noise units the map covers.
    values : ndarray of float64
        The map being painted, as stamped so far (comb: not yet renormalised; use
        :meth:`result`). Shape (H, W, 2) for comb, (H, W) for mask and scale.
    points : list of (float, float)
        The drag so far, noise units.
    stamps : int
        Stamps made so far.
    """

    brush: Brush
    window: Window
    values: NDArray[np.float64]
    points: list[tuple[float, float]] = field(default_factory=list)
    stamps: int = 0
    _first_pending: bool = field(default=False, repr=False)

    @classmethod
    def begin(cls, values: ArrayLike, window: Window, brush: Brush) -> LiveStroke:
        """A stroke on a copy of ``values`` (which is not changed).

        Parameters
        ----------
        values : array_like of float
            The map the stroke starts from (:func:`empty_map` shapes).
        window : (x0, y0, x1, y1)
        brush : Brush

        Returns
        -------
        LiveStroke
        """
        return cls(brush, tuple(window), np.array(values, dtype=np.float64, copy=True))  # type: ignore[arg-type]

    def _stamp(self, centre: NDArray[np.float64], direction: NDArray[np.float64] | None) -> None:
        brush = self.brush
        shape = (self.values.shape[0], self.values.shape[1])
        r0, r1, c0, c1 = _stamp_box(self.window, shape, centre, brush.radius)
        if r0 == r1 or c0 == c1:
            return
        weight = brush.strength * _disc_weights(
            self.window, shape, (r0, r1, c0, c1), centre, brush.radius, brush.hardness
        )
        part = self.values[r0:r1, c0:c1]
        if brush.kind == "comb":
            assert direction is not None
            part += weight[..., None] * (comb_vectors(direction) - part)
        else:
            target = (0.0 if brush.erase else 1.0) if brush.kind == "mask" else brush.factor
            part += weight * (target - part)
        self.stamps += 1

    def add(self, point: ArrayLike) -> int:
        """Extend the drag to ``point`` and stamp the new stretch.

        Parameters
        ----------
        point : array_like of 2 float
            Noise units.

        Returns
        -------
        int
            Stamps made (0 when the point repeats the last one, or a comb stroke that has not
            moved yet: its first stamp needs the direction).
        """
        xy = np.asarray(point, dtype=np.float64).reshape(2)
        before = self.stamps
        if not self.points:
            self.points.append((float(xy[0]), float(xy[1])))
            if self.brush.kind == "comb":
                self._first_pending = True  # stamped once the first direction is known
            else:
                self._stamp(xy, None)
            return self.stamps - before
        start = np.asarray(self.points[-1], dtype=np.float64)
        step = xy - start
        length = float(np.hypot(*step))
        if length == 0.0:
            return 0
        self.points.append((float(xy[0]), float(xy[1])))
        unit = step / length
        if self._first_pending:
            self._stamp(start, unit)
            self._first_pending = False
        count = max(1, int(np.ceil(length / (self.brush.radius / 4.0))))
        for k in range(1, count + 1):
            self._stamp(start + step * (k / count), unit)
        return self.stamps - before

    def result(self) -> NDArray[np.float64]:
        """The map as painted so far: a new array (comb vectors renormalised where not zero, a
        mask clipped to [0, 1]).

        Returns
        -------
        ndarray of float64
            Same shape as :attr:`values`.
        """
        out = np.array(self.values, copy=True)
        if self.brush.kind == "comb":
            length = np.hypot(out[..., 0], out[..., 1])
            safe = np.where(length > 1e-12, length, 1.0)
            out /= safe[..., None]
        elif self.brush.kind == "mask":
            np.clip(out, 0.0, 1.0, out=out)
        return out


def _disc_weights(
    window: Window,
    shape: tuple[int, int],
    box: tuple[int, int, int, int],
    center: NDArray[np.float64],
    radius: float,
    hardness: float,
) -> NDArray[np.float64]:
    """:func:`brush_weights` over the pixels ``box`` = (r0, r1, c0, c1) only (the same values:
    pixel centres by the same arithmetic)."""
    x0, y0, x1, y1 = window
    height, width = shape
    r0, r1, c0, c1 = box
    xs = x0 + (np.arange(width)[c0:c1] + 0.5) * (x1 - x0) / width
    ys = y1 - (np.arange(height)[r0:r1] + 0.5) * (y1 - y0) / height
    grid_x, grid_y = np.meshgrid(xs, ys)
    cx, cy = float(center[0]), float(center[1])
    distance = np.hypot(grid_x - cx, grid_y - cy)
    inner = hardness * radius
    if radius - inner <= 0:
        return (distance < radius).astype(np.float64)
    t = np.clip((radius - distance) / (radius - inner), 0.0, 1.0)
    weights: NDArray[np.float64] = t * t * (3.0 - 2.0 * t)
    return weights


def paint_stroke(
    values: ArrayLike, window: Window, brush: Brush, points: ArrayLike
) -> NDArray[np.float64]:
    """One stroke of a brush on a map; a new map (``values`` is unchanged).

    Stamps a disc every quarter radius along the stroke; each stamp moves every pixel by
    ``strength * weight`` of the way towards the target: the stroke direction's doubled-angle
    vector (comb; renormalised afterwards where it is not zero), 1 or 0 (mask paint / erase),
    ``brush.factor`` (scale). The same as a :class:`LiveStroke` fed the points one by one.

    Parameters
    ----------
    values : array_like of float
        The map: shape (H, W, 2) for comb, (H, W) for mask and scale (:func:`empty_map`).
    window : (x0, y0, x1, y1)
        Noise units the map covers.
    brush : Brush
    points : array_like of float, shape (N, 2)
        The stroke, noise units.

    Returns
    -------
    ndarray of float64
        Same shape as ``values``; a mask stays in [0, 1] and a scale between its old values
        and the factor.
    """
    live = LiveStroke.begin(values, window, brush)
    for point in np.asarray(points, dtype=np.float64).reshape(-1, 2):
        live.add(point)
    return live.result()
