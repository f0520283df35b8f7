"""Pure geometry of the spectrum canvas: no window, no GL, no imgui.

The canvas shows the frequency plane ``(f_x, f_y)`` in cycles per noise unit, origin at the
centre, ``f_y`` up. A frequency region of the spec (an annular sector ``[F_min, F_max] x
[theta_min, theta_max]``, theta in degrees counter-clockwise from +x) is drawn together with
its point-mirrored twin (``theta + 180``): the power spectrum of a real signal is symmetric,
so both lobes are where the noise has energy.

This module holds everything the canvas computes so that it can be tested without a window:

- :class:`CanvasView`: screen <-> frequency mapping with zoom and pan;
- :func:`to_polar` / :func:`from_polar`: ``(f_x, f_y) <-> (F, theta)``;
- :func:`sector_outline` / :func:`sector_quads`: the sector as points for drawing;
- :func:`hit_test`: what lies under the mouse (a region's body, one of its four edges, its
  twin, or nothing) with a pixel tolerance;
- :class:`Drag`: what a mouse drag does (create a region, move a region, move one edge);
- :func:`snap_step`, :func:`snap`, :func:`nice_ticks`: round values for snapping and axes.

Orientation conventions
-----------------------
The spec allows any ``theta_min <= theta_max`` with a span of at most 360 degrees, so a
sector crossing 0 degrees is written ``[-20, 20]``. Results of drags are brought to a canonical
form by :func:`normalise_orientation`: ``theta_min`` in ``[0, 360)`` unless that would put
``theta_max`` above 360, in which case ``theta_min`` is in ``[-180, 0)``; a full ring is
``[0, 360]``.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Sequence
from dataclasses import dataclass, replace

__all__ = [
    "THETA_SNAP_DEG",
    "CanvasView",
    "Drag",
    "DragMode",
    "Hit",
    "HitKind",
    "Sector",
    "angle_in_range",
    "angular_distance",
    "arc_segments_per_turn",
    "fit_scale",
    "from_polar",
    "hit_test",
    "nice_ticks",
    "normalise_orientation",
    "sector_outline",
    "sector_quads",
    "signed_angle_delta",
    "snap",
    "snap_step",
    "to_polar",
]

Point = tuple[float, float]

THETA_SNAP_DEG = 5.0
"""Orientation snapping step, degrees."""

MIN_SCALE = 1e-3
MAX_SCALE = 1e5


# --------------------------------------------------------------------------------------------
# Screen <-> frequency plane


@dataclass(frozen=True)
class CanvasView:
    """Where the canvas is on screen and which part of the frequency plane it shows.

    Attributes
    ----------
    x, y : float
        Screen position of the canvas' top-left corner, pixels (y down).
    width, height : float
        Canvas size, pixels.
    center : (float, float)
        Frequency ``(f_x, f_y)`` shown at the canvas centre, cycles per unit.
    scale : float
        Pixels per cycle per unit (the same on both axes).
    """

    x: float = 0.0
    y: float = 0.0
    width: float = 400.0
    height: float = 400.0
    center: Point = (0.0, 0.0)
    scale: float = 4.0

    def to_screen(self, fx: float, fy: float) -> Point:
        """Screen position of frequency ``(fx, fy)``.

        Parameters
        ----------
        fx, fy : float
            Frequency, cycles per unit.

        Returns
        -------
        (float, float)
            Screen pixels, y down.
        """
        sx = self.x + 0.5 * self.width + (fx - self.center[0]) * self.scale
        sy = self.y + 0.5 * self.height - (fy - self.center[1]) * self.scale
        return sx, sy

    def to_freq(self, sx: float, sy: float) -> Point:
        """Frequency under screen position ``(sx, sy)``; inverse of :meth:`to_screen`.

        Parameters
        ----------
        sx, sy : float
            Screen pixels.

        Returns
        -------
        (float, float)
            ``(f_x, f_y)``, cycles per unit.
        """
        fx = self.center[0] + (sx - self.x - 0.5 * self.width) / self.scale
        fy = self.center[1] - (sy - self.y - 0.5 * self.height) / self.scale
        return fx, fy

    def with_rect(self, x: float, y: float, width: float, height: float) -> CanvasView:
        """The same view placed in another screen rectangle (centre and scale kept)."""
        return replace(self, x=x, y=y, width=max(width, 1.0), height=max(height, 1.0))

    def zoomed(self, factor: float, anchor: Point | None = None) -> CanvasView:
        """Zoom by ``factor`` (> 1 magnifies) keeping the frequency under ``anchor`` fixed.

        Parameters
        ----------
        factor : float
            Scale multiplier; the result's scale is clamped to a sane range.
        anchor : (float, float), optional
            Screen point that stays put; default the canvas centre.

        Returns
        -------
        CanvasView
        """
        if anchor is None:
            anchor = (self.x + 0.5 * self.width, self.y + 0.5 * self.height)
        scale = min(max(self.scale * factor, MIN_SCALE), MAX_SCALE)
        fixed = self.to_freq(*anchor)
        moved = replace(self, scale=scale)
        after = moved.to_freq(*anchor)
        center = (
            moved.center[0] + fixed[0] - after[0],
            moved.center[1] + fixed[1] - after[1],
        )
        return replace(moved, center=center)

    def panned(self, dx: float, dy: float) -> CanvasView:
        """Move the content by ``(dx, dy)`` screen pixels (as when dragging the plane)."""
        return replace(
            self,
            center=(self.center[0] - dx / self.scale, self.center[1] + dy / self.scale),
        )

    def bounds(self) -> tuple[float, float, float, float]:
        """Visible frequency rectangle ``(fx0, fy0, fx1, fy1)`` with ``fx0 < fx1, fy0 < fy1``."""
        fx0, fy1 = self.to_freq(self.x, self.y)
        fx1, fy0 = self.to_freq(self.x + self.width, self.y + self.height)
        return fx0, fy0, fx1, fy1

    def contains(self, sx: float, sy: float) -> bool:
        """Whether a screen point lies inside the canvas rectangle."""
        return self.x <= sx <= self.x + self.width and self.y <= sy <= self.y + self.height


def fit_scale(width: float, height: float, max_frequency: float, margin: float = 1.25) -> float:
    """Scale (pixels per cycle/unit) at which ``max_frequency * margin`` fits the half-size.

    Parameters
    ----------
    width, height : float
        Canvas size, pixels.
    max_frequency : float
        Largest frequency to show, cycles per unit; ``<= 0`` is taken as 1.
    margin : float
        Headroom factor.

    Returns
    -------
    float
    """
    extent = max(max_frequency, 1e-9) * margin if max_frequency > 0 else 1.0
    return min(max(0.5 * min(width, height) / extent, MIN_SCALE), MAX_SCALE)


# --------------------------------------------------------------------------------------------
# Polar coordinates and angles


def to_polar(fx: float, fy: float) -> Point:
    """``(f_x, f_y) -> (F, theta)``, theta in degrees in ``[0, 360)``.

    Parameters
    ----------
    fx, fy : float

    Returns
    -------
    (float, float)
        Radius ``F >= 0`` and angle; the origin gives ``(0, 0)``.
    """
    radius = math.hypot(fx, fy)
    theta = math.degrees(math.atan2(fy, fx)) % 360.0
    if theta >= 360.0:  # -tiny % 360 rounds to 360
        theta = 0.0
    return radius, theta


def from_polar(frequency: float, theta: float) -> Point:
    """``(F, theta) -> (f_x, f_y)``, theta in degrees."""
    angle = math.radians(theta)
    return frequency * math.cos(angle), frequency * math.sin(angle)


def signed_angle_delta(start: float, end: float) -> float:
    """Smallest signed rotation from ``start`` to ``end``, degrees in ``[-180, 180)``."""
    return (end - start + 180.0) % 360.0 - 180.0


def angle_in_range(theta: float, lo: float, hi: float, tolerance: float = 0.0) -> bool:
    """Whether direction ``theta`` lies in the arc ``[lo, hi]`` (degrees, ``lo <= hi``).

    Works for any representation (``[-20, 20]`` contains 350); a span of 360 contains all.
    """
    if hi - lo + 2.0 * tolerance >= 360.0:
        return True
    return (theta - (lo - tolerance)) % 360.0 <= (hi - lo) + 2.0 * tolerance


def angular_distance(a: float, b: float) -> float:
    """Unsigned angle between two directions, degrees in ``[0, 180]``."""
    return abs(signed_angle_delta(a, b))


def normalise_orientation(lo: float, hi: float) -> Point:
    """Canonical ``(theta_min, theta_max)`` of the arc ``[lo, hi]`` (``lo <= hi``).

    The span is kept (clamped to 360). ``theta_min`` goes to ``[0, 360)``; if ``theta_max``
    would then exceed 360 both move down by 360, so a sector across 0 degrees reads
    ``[-20, 20]``. A full ring is ``[0, 360]``.

    Parameters
    ----------
    lo, hi : float
        Degrees.

    Returns
    -------
    (float, float)
    """
    if hi < lo:
        lo, hi = hi, lo
    span = min(hi - lo, 360.0)
    if span >= 360.0:
        return 0.0, 360.0
    start = lo % 360.0
    if start >= 360.0:
        start = 0.0
    if start + span > 360.0:
        start -= 360.0
    return _tidy(start), _tidy(start + span)


def _tidy(value: float) -> float:
    """Round away float noise (``29.999999999996 -> 30``)."""
    rounded = round(value, 9)
    return rounded + 0.0  # no -0.0


# --------------------------------------------------------------------------------------------
# Sector geometry


@dataclass(frozen=True)
class Sector:
    """Geometry of one region: ``[F_min, F_max] x [theta_min, theta_max]`` (degrees)."""

    frequency: Point
    orientation: Point

    @property
    def span(self) -> float:
        """Angular span, degrees."""
        return self.orientation[1] - self.orientation[0]

    @property
    def is_ring(self) -> bool:
        """Whether the sector covers the full circle."""
        return self.span >= 360.0

    def mirrored(self) -> Sector:
        """The point-mirrored twin: the same radii, orientation + 180 degrees."""
        lo, hi = self.orientation
        if self.is_ring:
            return self
        return Sector(self.frequency, normalise_orientation(lo + 180.0, hi + 180.0))

    def contains(self, frequency: float, theta: float) -> bool:
        """Whether polar point ``(frequency, theta)`` is inside (boundary included)."""
        f_lo, f_hi = self.frequency
        return f_lo <= frequency <= f_hi and angle_in_range(theta, *self.orientation)


def arc_segments_per_turn(
    radius_px: float, max_error_px: float = 0.25, smallest: int = 24, largest: int = 128
) -> int:
    """Segments per full turn so that chords stay within ``max_error_px`` of a circle.

    A chord of a circle of radius ``r`` spanning ``2 pi / n`` strays ``r (1 - cos(pi / n))``
    from the arc; this is the smallest ``n`` (clamped to ``[smallest, largest]``) that keeps
    that under ``max_error_px``. On a software rasteriser every triangle costs, so a ring on
    the canvas is drawn with as few as look round (~60 at a radius of 200 px, not 128).

    Parameters
    ----------
    radius_px : float
        Radius on screen, pixels.
    max_error_px : float
        Largest distance of a chord from the arc, pixels (> 0).
    smallest, largest : int
        Bounds of the count.

    Returns
    -------
    int
    """
    if not radius_px > max_error_px:
        return smallest
    count = math.ceil(math.pi / math.acos(1.0 - max_error_px / radius_px))
    return min(largest, max(smallest, count))


def _arc_steps(span: float, segments_per_turn: int) -> int:
    return max(1, math.ceil(segments_per_turn * span / 360.0))


def sector_outline(sector: Sector, segments_per_turn: int = 96) -> list[Point]:
    """Closed outline of a sector in frequency coordinates.

    The outer arc from ``theta_min`` to ``theta_max``, then the inner arc back; for
    ``F_min == 0`` the inner arc collapses to the origin. (A full ring is better drawn as its
    two circles.)

    Parameters
    ----------
    sector : Sector
    segments_per_turn : int
        Arc resolution: segments for a full turn.

    Returns
    -------
    list of (float, float)
        ``(f_x, f_y)`` points; the last connects to the first.
    """
    lo, hi = sector.orientation
    f_lo, f_hi = sector.frequency
    steps = _arc_steps(hi - lo, segments_per_turn)
    angles = [lo + (hi - lo) * i / steps for i in range(steps + 1)]
    outer = [from_polar(f_hi, a) for a in angles]
    if f_lo <= 0.0:
        inner = [(0.0, 0.0)]
    else:
        inner = [from_polar(f_lo, a) for a in reversed(angles)]
    return outer + inner


def sector_quads(sector: Sector, segments_per_turn: int = 96) -> list[tuple[Point, ...]]:
    """The sector cut into convex quadrilaterals for filling.

    Parameters
    ----------
    sector : Sector
    segments_per_turn : int
        Arc resolution: segments for a full turn.

    Returns
    -------
    list of 4-tuples of (float, float)
        Each quad is ``(inner_a, outer_a, outer_b, inner_b)`` in frequency coordinates
        between consecutive angles ``a`` and ``b``; the quads tile the sector exactly.
    """
    lo, hi = sector.orientation
    f_lo, f_hi = sector.frequency
    steps = _arc_steps(hi - lo, segments_per_turn)
    quads: list[tuple[Point, ...]] = []
    for i in range(steps):
        a = lo + (hi - lo) * i / steps
        b = lo + (hi - lo) * (i + 1) / steps
        quads.append(
            (from_polar(f_lo, a), from_polar(f_hi, a), from_polar(f_hi, b), from_polar(f_lo, b))
        )
    return quads


# --------------------------------------------------------------------------------------------
# Hit testing


class HitKind(enum.Enum):
    """What lies under the mouse on the canvas."""

    NONE = "none"
    BODY = "body"
    TWIN = "twin"
    F_MIN = "f_min"
    F_MAX = "f_max"
    THETA_MIN = "theta_min"
    THETA_MAX = "theta_max"

    @property
    def is_edge(self) -> bool:
        """Whether this is one of the four edges."""
        return self in (HitKind.F_MIN, HitKind.F_MAX, HitKind.THETA_MIN, HitKind.THETA_MAX)


@dataclass(frozen=True)
class Hit:
    """Result of :func:`hit_test`.

    Attributes
    ----------
    kind : HitKind
    index : int
        Region index; -1 for :attr:`HitKind.NONE`.
    mirrored : bool
        True when the hit is on the point-mirrored twin (always for ``TWIN``; edges of the
        twin are reported with their own kind and ``mirrored=True``).
    """

    kind: HitKind = HitKind.NONE
    index: int = -1
    mirrored: bool = False


NO_HIT = Hit()


def _segment_distance(p: Point, a: Point, b: Point) -> float:
    ax, ay = a
    bx, by = b
    px, py = p
    dx, dy = bx - ax, by - ay
    length2 = dx * dx + dy * dy
    t = 0.0 if length2 == 0.0 else max(0.0, min(1.0, ((px - ax) * dx + (py - ay) * dy) / length2))
    return math.hypot(px - (ax + t * dx), py - (ay + t * dy))


def _edge_distances(sector: Sector, point: Point) -> dict[HitKind, float]:
    """Distance (frequency units) from ``point`` to each edge of ``sector``."""
    f_lo, f_hi = sector.frequency
    lo, hi = sector.orientation
    radius, theta = to_polar(*point)
    out: dict[HitKind, float] = {}
    for kind, f_edge in ((HitKind.F_MIN, f_lo), (HitKind.F_MAX, f_hi)):
        if angle_in_range(theta, lo, hi) or radius == 0.0:
            distance = abs(radius - f_edge)
        else:  # nearest end point of the arc
            distance = min(
                math.dist(point, from_polar(f_edge, lo)), math.dist(point, from_polar(f_edge, hi))
            )
        out[kind] = distance
    if not sector.is_ring:
        for kind, angle in ((HitKind.THETA_MIN, lo), (HitKind.THETA_MAX, hi)):
            out[kind] = _segment_distance(point, from_polar(f_lo, angle), from_polar(f_hi, angle))
    return out


def hit_test(
    sectors: Sequence[Sector],
    view: CanvasView,
    sx: float,
    sy: float,
    tolerance_px: float = 6.0,
    prefer: int | None = None,
) -> Hit:
    """What is under screen point ``(sx, sy)``.

    Edges win over bodies (an edge within ``tolerance_px`` pixels: the nearest one, over all
    regions), a region's own body over its twin's, later regions (drawn on top) over earlier
    ones, and region ``prefer`` (the selection) over the others at equal rank. Edges of a
    full ring are its two circles only. For a degenerate side (``min == max``) the nearest
    edge is reported: ``F_MAX`` outside the radius, ``F_MIN`` inside.

    Parameters
    ----------
    sectors : sequence of Sector
        The regions, in drawing order.
    view : CanvasView
    sx, sy : float
        Screen pixels.
    tolerance_px : float
        Pick radius for edges, pixels.
    prefer : int, optional
        Index tried first among equals (usually the selected region).

    Returns
    -------
    Hit
    """
    point = view.to_freq(sx, sy)
    mirror = (-point[0], -point[1])
    tolerance = tolerance_px / view.scale
    order = list(range(len(sectors) - 1, -1, -1))
    if prefer is not None and 0 <= prefer < len(sectors):
        order.remove(prefer)
        order.insert(0, prefer)

    best: tuple[float, int, Hit] | None = None
    for rank, index in enumerate(order):
        sector = sectors[index]
        for mirrored, p in ((False, point), (True, mirror)):
            if mirrored and sector.is_ring:
                continue
            for kind, distance in _edge_distances(sector, p).items():
                if distance > tolerance:
                    continue
                # Order: distance (rounded to 1/4 px so ties fall to rank), then rank.
                key = (round(distance * view.scale * 4.0) / 4.0, rank)
                if best is None or key < (best[0], best[1]):
                    best = (key[0], key[1], Hit(kind, index, mirrored))
    if best is not None:
        return best[2]
    for index in order:
        if sectors[index].contains(*to_polar(*point)):
            return Hit(HitKind.BODY, index, False)
    for index in order:
        sector = sectors[index]
        if not sector.is_ring and sector.contains(*to_polar(*mirror)):
            return Hit(HitKind.TWIN, index, True)
    return NO_HIT


# --------------------------------------------------------------------------------------------
# Snapping and ticks


def _nice(value: float, round_up: bool = True) -> float:
    """1, 2 or 5 times a power of ten, at least (``round_up``) or nearest ``value``."""
    if value <= 0.0 or not math.isfinite(value):
        return 1.0
    exponent = math.floor(math.log10(value))
    fraction = value / 10.0**exponent
    for nice in (1.0, 2.0, 5.0, 10.0):
        if (round_up and fraction <= nice * (1 + 1e-9)) or (not round_up and fraction < nice * 1.5):
            return nice * 10.0**exponent
    return 10.0 ** (exponent + 1)


def snap_step(scale: float, min_pixels: float = 8.0) -> float:
    """Frequency snapping step for a zoom: the smallest 1/2/5 x 10^k worth ``min_pixels``.

    Parameters
    ----------
    scale : float
        Pixels per cycle per unit.
    min_pixels : float
        Smallest on-screen size of one step.

    Returns
    -------
    float
        Cycles per unit.
    """
    return _nice(min_pixels / scale)


def snap(value: float, step: float) -> float:
    """``value`` rounded to a multiple of ``step`` (no change for ``step <= 0``)."""
    if step <= 0.0:
        return value
    return _tidy(round(value / step) * step)


def nice_ticks(lo: float, hi: float, target: int = 8) -> list[float]:
    """Round tick positions covering ``[lo, hi]``, about ``target`` of them.

    Parameters
    ----------
    lo, hi : float
        Axis range (``lo < hi``).
    target : int
        Wanted number of ticks.

    Returns
    -------
    list of float
        Multiples of a 1/2/5 x 10^k step inside ``[lo, hi]``, ascending.
    """
    if not hi > lo:
        return []
    step = _nice((hi - lo) / max(target, 1))
    first = math.ceil(lo / step - 1e-9)
    last = math.floor(hi / step + 1e-9)
    return [_tidy(i * step) for i in range(first, last + 1)]


# --------------------------------------------------------------------------------------------
# Drags


class DragMode(enum.Enum):
    """What a canvas drag edits."""

    CREATE = "create"
    MOVE = "move"
    EDGE = "edge"
    PAN = "pan"


@dataclass
class Drag:
    """A mouse drag on the canvas, from press to release.

    Create it at the press with :meth:`create`, :meth:`move` or :meth:`edge`; feed every
    mouse position to :meth:`update`, which returns the region geometry the drag gives at
    that moment (computed from the geometry at the press, so nothing drifts). Angles are
    unwrapped incrementally, so dragging round the origin more than half a turn keeps going
    the same way instead of jumping back.

    Attributes
    ----------
    mode : DragMode
    index : int
        Region being edited (-1 when creating).
    kind : HitKind
        The edge being dragged (``EDGE``), else ``BODY``/``TWIN``/``NONE``.
    mirrored : bool
        Drag started on the twin: positions are point-mirrored before use.
    start : Sector
        Geometry at the press (for ``CREATE``: the press point).
    press : (float, float)
        Press position in polar ``(F, theta)`` (after mirroring).
    full_ring : bool
        ``CREATE`` only: make an isotropic ring ``[0, 360]``.
    snap_frequency : float
        Frequency snapping step, 0 for none.
    snap_theta : float
        Orientation snapping step in degrees, 0 for none.
    """

    mode: DragMode
    index: int
    kind: HitKind
    mirrored: bool
    start: Sector
    press: Point
    full_ring: bool = False
    snap_frequency: float = 0.0
    snap_theta: float = 0.0
    _last_theta: float = 0.0
    _turned: float = 0.0
    _last_radius: float = 0.0

    @classmethod
    def create(
        cls,
        press: Point,
        full_ring: bool = False,
        snap_frequency: float = 0.0,
        snap_theta: float = 0.0,
    ) -> Drag:
        """A drag that paints a new region, pressed at frequency ``press = (f_x, f_y)``."""
        radius, theta = to_polar(*press)
        return cls(
            DragMode.CREATE,
            -1,
            HitKind.NONE,
            False,
            Sector((radius, radius), (theta, theta)),
            (radius, theta),
            full_ring=full_ring,
            snap_frequency=snap_frequency,
            snap_theta=snap_theta,
            _last_theta=theta,
            _last_radius=radius,
        )

    @classmethod
    def from_hit(
        cls,
        hit: Hit,
        sector: Sector,
        press: Point,
        snap_frequency: float = 0.0,
        snap_theta: float = 0.0,
    ) -> Drag:
        """A drag of region ``hit.index`` (geometry ``sector``) pressed at ``press = (f_x, f_y)``.

        Parameters
        ----------
        hit : Hit
            ``BODY``/``TWIN`` moves the region; an edge kind moves that edge.
        sector : Sector
            The region's geometry at the press.
        press : (float, float)
            Press position, frequency coordinates.
        snap_frequency, snap_theta : float
            Snapping steps (0: none).
        """
        if hit.kind == HitKind.NONE:
            raise ValueError("hit: a drag of a region needs a region hit, got NONE")
        point = (-press[0], -press[1]) if hit.mirrored else press
        radius, theta = to_polar(*point)
        mode = DragMode.EDGE if hit.kind.is_edge else DragMode.MOVE
        return cls(
            mode,
            hit.index,
            hit.kind,
            hit.mirrored,
            sector,
            (radius, theta),
            snap_frequency=snap_frequency,
            snap_theta=snap_theta,
            _last_theta=theta,
            _last_radius=radius,
        )

    def _track(self, point: Point) -> tuple[float, float]:
        """Polar position of ``point``; returns ``(radius, accumulated rotation)``."""
        if self.mirrored:
            point = (-point[0], -point[1])
        radius, theta = to_polar(*point)
        if radius > 0.0:
            self._turned += signed_angle_delta(self._last_theta, theta)
            self._last_theta = theta
        self._last_radius = radius
        return radius, self._turned

    def _snap_f(self, value: float) -> float:
        return max(0.0, snap(value, self.snap_frequency))

    def _snap_t(self, value: float) -> float:
        return snap(value, self.snap_theta)

    def update(self, point: Point) -> Sector:
        """The geometry this drag gives with the mouse at frequency ``point = (f_x, f_y)``.

        Returns
        -------
        Sector
            Always valid for the spec: ``0 <= F_min <= F_max``, ``theta_min <= theta_max``,
            span <= 360, orientation canonical (:func:`normalise_orientation`).
        """
        radius, turned = self._track(point)
        f0, t0 = self.press
        if self.mode == DragMode.CREATE:
            f_a, f_b = sorted((self._snap_f(f0), self._snap_f(radius)))
            if self.full_ring:
                return Sector((f_a, f_b), (0.0, 360.0))
            t_a, t_b = sorted((self._snap_t(t0), self._snap_t(t0 + turned)))
            if t_b - t_a > 360.0:
                t_b = t_a + 360.0
            return Sector((f_a, f_b), normalise_orientation(t_a, t_b))
        (f_lo, f_hi), (t_lo, t_hi) = self.start.frequency, self.start.orientation
        if self.mode == DragMode.MOVE:
            d_f = radius - f0
            if self.snap_frequency > 0.0:
                d_f = self._snap_f(f_lo + d_f) - f_lo
            d_f = max(d_f, -f_lo)  # keep F_min >= 0, sizes kept
            frequency = (_tidy(f_lo + d_f), _tidy(f_hi + d_f))
            if self.start.is_ring:
                return Sector(frequency, (0.0, 360.0))
            d_t = turned
            if self.snap_theta > 0.0:
                d_t = self._snap_t(t_lo + d_t) - t_lo
            return Sector(frequency, normalise_orientation(t_lo + d_t, t_hi + d_t))
        # EDGE
        if self.kind in (HitKind.F_MIN, HitKind.F_MAX):
            fixed = f_hi if self.kind == HitKind.F_MIN else f_lo
            moving = self._snap_f(radius)
            return Sector(tuple(sorted((moving, fixed))), self.start.orientation)  # type: ignore[arg-type]
        moving_start, fixed = (t_lo, t_hi) if self.kind == HitKind.THETA_MIN else (t_hi, t_lo)
        moving = self._snap_t(moving_start + turned)
        if abs(moving - fixed) > 360.0:  # clamp the span
            moving = fixed + math.copysign(360.0, moving - fixed)
        lo, hi = sorted((moving, fixed))
        return Sector(self.start.frequency, normalise_orientation(lo, hi))
