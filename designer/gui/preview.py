"""What the preview should render next, and the image helpers of the GUI (no window, no GL).

Progressive preview
-------------------
While the user drags (or within ``settle`` seconds of the last change) the preview is rendered
at ``draft`` pixels (128 x 128 by default), which keeps the frame rate up; once the design has
been still for ``settle`` seconds, or at once when a drag is released, it is rendered at
``full`` pixels (512 x 512).
:class:`PreviewScheduler` decides, each frame, which of the two (if any) to ask for; the app
renders it (on the GPU in the frame, or on a worker thread with the CPU reference) and reports
what is on screen with :meth:`PreviewScheduler.shown`.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Hashable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from designer.colormap import apply_colormap
from designer.spec import NAMED_COLORMAPS, Colormap, NoiseSpec

__all__ = [
    "DraftSizer",
    "PreviewRequest",
    "PreviewScheduler",
    "Throttle",
    "aliases",
    "frame_stats",
    "log_unit",
    "rgba8",
    "spectrum_axis",
    "spectrum_rgba",
    "tile_rects",
    "zoom_window",
]

Window = tuple[float, float, float, float]

_HEAT_STOPS = Colormap(name="magma").resolved_stops()
assert "magma" in NAMED_COLORMAPS


@dataclass(frozen=True)
class PreviewRequest:
    """One render the preview wants.

    Attributes
    ----------
    key : hashable
        Identifies the design and window (e.g. ``(spec, window)``).
    size : int
        Side in pixels.
    """

    key: Hashable
    size: int


class PreviewScheduler:
    """Chooses draft or full-resolution renders of the preview.

    Parameters
    ----------
    draft : int
        Side of the quick render shown while editing.
    full : int
        Side of the final render.
    settle : float
        Seconds the design must stay unchanged (and no drag be active) before the full render.
    clock : callable, optional
        Time in seconds; default ``time.perf_counter``.
    """

    def __init__(
        self,
        draft: int = 128,
        full: int = 512,
        settle: float = 0.15,
        clock: Callable[[], float] | None = None,
    ) -> None:
        self.draft = draft
        self.full = full
        self.settle = settle
        self._clock = clock or time.perf_counter
        self._key: Hashable = None
        self._changed_at = -float("inf")
        self._shown: PreviewRequest | None = None
        self._requested: PreviewRequest | None = None

    def want(self, key: Hashable, dragging: bool, finished: bool = False) -> PreviewRequest | None:
        """The render to start now for design ``key``, or None when nothing is needed.

        Call once per frame. A request is returned once; it is returned again only if
        :meth:`forget` is called (e.g. the render failed).

        Parameters
        ----------
        key : hashable
            The design and window now shown.
        dragging : bool
            Whether a continuous edit is in progress.
        finished : bool
            A continuous edit has just ended (a drag released): ``key`` is final, so the full
            render starts now instead of after ``settle`` seconds.
        """
        now = self._clock()
        if key != self._key:
            self._key = key
            self._changed_at = now
        if finished and not dragging:
            self._changed_at = -float("inf")
        still = not dragging and now - self._changed_at >= self.settle
        size = self.full if still else self.draft
        target = PreviewRequest(key, size)
        shown = self._shown
        if shown is not None and shown.key == key and shown.size >= size:
            return None
        pending = self._requested
        if pending is not None and pending.key == key and pending.size >= size:
            return None
        self._requested = target
        return target

    def shown(self, request: PreviewRequest) -> None:
        """Record that the render of ``request`` is now on screen."""
        self._shown = request
        if self._requested == request:
            self._requested = None

    def forget(self) -> None:
        """Drop the pending request (it failed or was lost) so it is asked again."""
        self._requested = None

    @property
    def current_shown(self) -> PreviewRequest | None:
        """What is on screen."""
        return self._shown

    @property
    def is_final(self) -> bool:
        """Whether the full-resolution render of the current design is on screen."""
        shown = self._shown
        return shown is not None and shown.key == self._key and shown.size >= self.full


class DraftSizer:
    """The side of the draft preview that fits a time budget per frame.

    While a region is dragged the preview is rendered every frame, on the GUI's own GL context,
    so its cost is part of every frame. The cost of a render is about proportional to its pixel
    count; this keeps an estimate of the seconds per pixel (an exponential average of the
    measured renders) and picks the largest side, a multiple of ``step`` in ``[smallest,
    largest]``, whose render fits ``budget``. A fast GPU gets sharp drafts, a software
    rasteriser small ones, and the frame rate stays up on both.

    Parameters
    ----------
    budget : float
        Seconds a draft render may take.
    smallest, largest, step : int
        Bounds and granularity of the side, pixels.
    start : int
        Side before any render was measured.
    smoothing : float
        Weight of the newest measurement in the average, in (0, 1].
    max_interval : int
        Most frames between two drafts (>= 1).
    """

    def __init__(
        self,
        budget: float = 0.004,
        smallest: int = 64,
        largest: int = 256,
        step: int = 16,
        start: int = 128,
        smoothing: float = 0.3,
        max_interval: int = 3,
    ) -> None:
        if not 0 < smallest <= start <= largest or step <= 0 or not 0 < smoothing <= 1:
            raise ValueError("DraftSizer: need 0 < smallest <= start <= largest, step > 0")
        if max_interval < 1:
            raise ValueError("DraftSizer: need max_interval >= 1")
        self.max_interval = max_interval
        self._interval = 1
        self.budget = budget
        self.smallest = smallest
        self.largest = largest
        self.step = step
        self.smoothing = smoothing
        self._side = start
        self._per_pixel: float | None = None

    @property
    def side(self) -> int:
        """The draft side to render next, pixels."""
        return self._side

    @property
    def interval(self) -> int:
        """Frames from one draft to the next while dragging: 1 when a draft of :attr:`side`
        fits ``budget``, else the draft's estimated time over ``budget`` rounded up (at most
        ``max_interval``)."""
        return self._interval

    def measured(self, side: int, seconds: float) -> None:
        """Record that a ``side`` x ``side`` render took ``seconds``; update :attr:`side`."""
        if side <= 0 or not seconds > 0:
            return
        per_pixel = seconds / (side * side)
        if self._per_pixel is None:
            self._per_pixel = per_pixel
        else:
            self._per_pixel += self.smoothing * (per_pixel - self._per_pixel)
        fitting = (self.budget / self._per_pixel) ** 0.5
        side_fit = int(fitting // self.step) * self.step
        self._side = min(self.largest, max(self.smallest, side_fit))
        over = self._per_pixel * self._side * self._side / self.budget
        self._interval = min(self.max_interval, max(1, math.ceil(over - 1e-9)))


class Throttle:
    """At most one go per ``interval`` seconds while busy, no limit otherwise.

    Used for the jobs that follow a drag (heat map, measured spectrum): each one takes CPU that
    llvmpipe needs to draw the frame, and a few updates a second are enough to follow the drag.

    Parameters
    ----------
    interval : float
        Seconds between goes while ``busy``.
    clock : callable, optional
        Time in seconds; default ``time.perf_counter``.
    """

    def __init__(self, interval: float, clock: Callable[[], float] | None = None) -> None:
        self.interval = interval
        self._clock = clock or time.perf_counter
        self._last = -float("inf")

    def go(self, busy: bool) -> bool:
        """Whether to go now; a True answer counts as a go."""
        now = self._clock()
        if busy and now - self._last < self.interval:
            return False
        self._last = now
        return True


# --------------------------------------------------------------------------------------------
# Images


def rgba8(rgb: NDArray[np.floating], alpha: float | NDArray[np.floating] = 1.0) -> bytes:
    """Pack float colours in [0, 1] (H, W, 3) and alpha into RGBA8 bytes, rows as given."""
    h, w = rgb.shape[:2]
    out = np.empty((h, w, 4), dtype=np.uint8)
    out[..., :3] = np.clip(np.rint(np.asarray(rgb) * 255.0), 0, 255)
    out[..., 3] = np.clip(np.rint(np.broadcast_to(alpha, (h, w)) * 255.0), 0, 255)
    return out.tobytes()


def log_unit(spectrum: NDArray[np.floating], decades: float = 4.0) -> NDArray[np.float32]:
    """A power spectrum log-scaled to [0, 1]: the maximum at 1, ``decades`` below it at 0.

    Parameters
    ----------
    spectrum : ndarray, shape (H, W)
        Non-negative values; an all-zero or non-finite spectrum gives zeros.
    decades : float
        Dynamic range shown.

    Returns
    -------
    ndarray of float32, shape (H, W)
    """
    data = np.asarray(spectrum, dtype=np.float64)
    finite = np.isfinite(data)
    peak = float(np.max(data, where=finite, initial=0.0))
    if peak <= 0.0:
        return np.zeros(data.shape, dtype=np.float32)
    with np.errstate(divide="ignore"):
        logs = np.log10(np.where(finite & (data > 0), data, 0.0) / peak)
    return np.clip(1.0 + logs / decades, 0.0, 1.0).astype(np.float32)


def spectrum_rgba(
    spectrum: NDArray[np.floating], decades: float = 4.0, flip_rows: bool = True
) -> bytes:
    """RGBA8 heat map of a spectrum ``S[i, j]`` at ``(fx[j], fy[i])`` (fy up).

    Parameters
    ----------
    spectrum : ndarray, shape (H, W)
    decades : float
        Dynamic range (see :func:`log_unit`).
    flip_rows : bool
        Put the highest ``fy`` in the first row, as an image is shown (row 0 at the top).

    Returns
    -------
    bytes
        ``H * W * 4`` bytes; alpha follows the value so low power is transparent.
    """
    unit = log_unit(spectrum, decades)
    if flip_rows:
        unit = unit[::-1]
    rgb = _unit_colours(unit)
    return rgba8(rgb, np.sqrt(unit))


def _unit_colours(unit: NDArray[np.float32]) -> NDArray[np.float32]:
    # apply_colormap takes noise n and maps 0.5 + n / 6; invert that to look up ``unit``.
    return apply_colormap((unit - 0.5) * 6.0, _HEAT_STOPS)


def spectrum_axis(lo: float, hi: float, count: int) -> NDArray[np.float64]:
    """``count`` cell-centre samples of ``[lo, hi]`` (frequencies of a heat-map axis)."""
    step = (hi - lo) / count
    return np.asarray(lo + (np.arange(count, dtype=np.float64) + 0.5) * step, dtype=np.float64)


def zoom_window(window: Window, factor: float, anchor: tuple[float, float]) -> Window:
    """Zoom a noise-space window by ``factor`` (> 1 magnifies) about ``anchor`` in [0, 1]^2.

    Parameters
    ----------
    window : (x0, y0, x1, y1)
    factor : float
    anchor : (u, v)
        Fixed point as a fraction of the window, ``u`` along x, ``v`` along y (0 at y0).

    Returns
    -------
    (x0, y0, x1, y1)
    """
    x0, y0, x1, y1 = window
    u, v = anchor
    ax, ay = x0 + u * (x1 - x0), y0 + v * (y1 - y0)
    return (
        ax + (x0 - ax) / factor,
        ay + (y0 - ay) / factor,
        ax + (x1 - ax) / factor,
        ay + (y1 - ay) / factor,
    )


def tile_rects(
    x: float, y: float, side: float, copies: int = 2
) -> list[tuple[float, float, float, float]]:
    """Screen rectangles ``(x0, y0, x1, y1)`` of ``copies`` x ``copies`` tiles filling the
    square of ``side`` pixels at ``(x, y)``, row by row; neighbours share their edges exactly.

    Examples
    --------
    >>> tile_rects(10.0, 20.0, 100.0)[1]
    (60.0, 20.0, 110.0, 70.0)
    """
    step = side / copies
    return [
        (x + column * step, y + row * step, x + (column + 1) * step, y + (row + 1) * step)
        for row in range(copies)
        for column in range(copies)
    ]


def frame_stats(intervals: list[float]) -> tuple[float, float]:
    """Mean and 95th percentile of frame intervals.

    Parameters
    ----------
    intervals : list of float
        Seconds between consecutive frames.

    Returns
    -------
    (float, float)
        ``(mean, p95)`` in seconds; ``(nan, nan)`` for no intervals.
    """
    if not intervals:
        return float("nan"), float("nan")
    data = np.asarray(intervals, dtype=np.float64)
    return float(data.mean()), float(np.percentile(data, 95))


ALIAS_REACH = 1.5
"""Spectral reach of a kernel beyond its frequency, in units of the bandwidth ``a``: a kernel's
spectrum ``exp(-pi (f - F)^2 / a^2)`` is below 1e-3 of its peak beyond ``1.5 a``."""


def aliases(spec: NoiseSpec, window: tuple[float, float, float, float], size: int) -> bool:
    """Whether a ``size`` x ``size`` render of ``spec`` over ``window`` would alias.

    Parameters
    ----------
    spec : NoiseSpec
    window : (x0, y0, x1, y1)
        Noise units.
    size : int
        Pixels per side.

    Returns
    -------
    bool
        True when the design has power above the render's Nyquist frequency
        ``size / (2 * side)`` along the longer side of the window: its largest frequency plus
        :data:`ALIAS_REACH` bandwidths. The GUI then renders the preview anti-aliased
        (zoomed out, the noise fades to grey instead of showing moire).
    """
    x0, y0, x1, y1 = window
    nyquist = size / (2.0 * max(x1 - x0, y1 - y0))
    highest = max(float(region.frequency[1]) for region in spec.regions)
    return highest + ALIAS_REACH * float(spec.kernel.bandwidth) > nyquist
