"""Canvas geometry: mapping, polar conversion, sectors, hit testing, drags (no window)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from designer.gui.canvas import (
    CanvasView,
    Drag,
    DragMode,
    Hit,
    HitKind,
    Sector,
    angle_in_range,
    arc_segments_per_turn,
    fit_scale,
    from_polar,
    hit_test,
    nice_ticks,
    normalise_orientation,
    sector_outline,
    sector_quads,
    signed_angle_delta,
    snap,
    snap_step,
    to_polar,
)

VIEW = CanvasView(x=100.0, y=50.0, width=400.0, height=300.0, center=(0.0, 0.0), scale=5.0)


def screen_of(view: CanvasView, frequency: float, theta: float) -> tuple[float, float]:
    return view.to_screen(*from_polar(frequency, theta))


# -- mapping ------------------------------------------------------------------------------------


def test_origin_is_at_canvas_centre() -> None:
    assert VIEW.to_screen(0.0, 0.0) == (300.0, 200.0)


def test_fy_points_up_on_screen() -> None:
    _, sy_up = VIEW.to_screen(0.0, 10.0)
    assert sy_up == pytest.approx(200.0 - 50.0)
    sx_right, _ = VIEW.to_screen(10.0, 0.0)
    assert sx_right == pytest.approx(300.0 + 50.0)


@pytest.mark.parametrize("point", [(0.0, 0.0), (12.5, -3.0), (-40.0, 22.0)])
def test_screen_freq_round_trip(point: tuple[float, float]) -> None:
    view = VIEW.zoomed(2.7, (130.0, 70.0)).panned(13.0, -8.0)
    assert view.to_freq(*view.to_screen(*point)) == pytest.approx(point)


def test_zoom_keeps_anchor_fixed() -> None:
    anchor = (420.0, 90.0)
    before = VIEW.to_freq(*anchor)
    zoomed = VIEW.zoomed(1.6, anchor)
    assert zoomed.scale == pytest.approx(8.0)
    assert zoomed.to_freq(*anchor) == pytest.approx(before)


def test_zoom_is_clamped() -> None:
    assert VIEW.zoomed(1e-12).scale > 0
    assert math.isfinite(VIEW.zoomed(1e12).scale)


def test_pan_moves_content_with_mouse() -> None:
    panned = VIEW.panned(20.0, 10.0)
    sx, sy = panned.to_screen(0.0, 0.0)
    assert (sx, sy) == pytest.approx((320.0, 210.0))


def test_bounds_are_ordered_and_match_corners() -> None:
    fx0, fy0, fx1, fy1 = VIEW.bounds()
    assert fx0 < fx1 and fy0 < fy1
    assert (fx0, fx1) == pytest.approx((-40.0, 40.0))
    assert (fy0, fy1) == pytest.approx((-30.0, 30.0))


def test_fit_scale_fits_max_frequency() -> None:
    scale = fit_scale(400.0, 300.0, 32.0, margin=1.25)
    assert 32.0 * 1.25 * scale == pytest.approx(150.0)
    assert fit_scale(400, 300, 0.0) > 0


# -- polar --------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("fx", "fy", "f", "theta"),
    [(1, 0, 1, 0), (0, 2, 2, 90), (-3, 0, 3, 180), (0, -1, 1, 270), (1, 1, math.sqrt(2), 45)],
)
def test_to_polar(fx: float, fy: float, f: float, theta: float) -> None:
    assert to_polar(fx, fy) == pytest.approx((f, theta))


def test_polar_round_trip_and_range() -> None:
    rng = np.random.default_rng(0)
    for fx, fy in rng.uniform(-50, 50, size=(200, 2)):
        f, theta = to_polar(fx, fy)
        assert 0.0 <= theta < 360.0
        assert from_polar(f, theta) == pytest.approx((fx, fy), abs=1e-9)


def test_tiny_negative_angle_is_not_360() -> None:
    assert to_polar(1.0, -1e-300)[1] < 360.0


def test_signed_angle_delta() -> None:
    assert signed_angle_delta(350, 10) == pytest.approx(20)
    assert signed_angle_delta(10, 350) == pytest.approx(-20)
    assert signed_angle_delta(0, 180) == pytest.approx(-180)


@pytest.mark.parametrize(
    ("theta", "lo", "hi", "inside"),
    [
        (10, 0, 20, True),
        (30, 0, 20, False),
        (350, -20, 20, True),
        (340, -20, 20, True),
        (330, -20, 20, False),
        (123, 0, 360, True),
        (45, 45, 45, True),
        (200, 190, 370, True),
        (5, 190, 370, True),
        (11, 190, 370, False),
    ],
)
def test_angle_in_range(theta: float, lo: float, hi: float, inside: bool) -> None:
    assert angle_in_range(theta, lo, hi) is inside


@pytest.mark.parametrize(
    ("lo", "hi", "expected"),
    [
        (10, 30, (10, 30)),
        (370, 390, (10, 30)),
        (-30, -10, (330, 350)),
        (350, 370, (-10, 10)),
        (-20, 20, (-20, 20)),
        (30, 10, (10, 30)),
        (-5, 400, (0, 360)),
        (720, 720, (0, 0)),
    ],
)
def test_normalise_orientation(lo: float, hi: float, expected: tuple[float, float]) -> None:
    out = normalise_orientation(lo, hi)
    assert out == pytest.approx(expected)
    assert out[0] <= out[1] <= out[0] + 360


# -- sector geometry ----------------------------------------------------------------------------


def test_outline_points_are_on_the_sector_boundary() -> None:
    sector = Sector((10.0, 20.0), (30.0, 60.0))
    points = sector_outline(sector, segments_per_turn=36)
    radii = [to_polar(*p)[0] for p in points]
    assert all(r == pytest.approx(10.0) or r == pytest.approx(20.0) for r in radii)
    assert all(angle_in_range(to_polar(*p)[1], 30.0, 60.0, 1e-6) for p in points)
    assert points[0] == pytest.approx(from_polar(20.0, 30.0))
    assert points[-1] == pytest.approx(from_polar(10.0, 30.0))


def test_outline_with_zero_inner_radius_goes_through_origin() -> None:
    points = sector_outline(Sector((0.0, 5.0), (0.0, 90.0)))
    assert points[-1] == (0.0, 0.0)


def _polygon_area(points: list[tuple[float, float]] | tuple[tuple[float, float], ...]) -> float:
    area = 0.0
    for (x0, y0), (x1, y1) in zip(points, [*points[1:], points[0]], strict=True):
        area += x0 * y1 - x1 * y0
    return abs(area) / 2


def test_quads_tile_the_sector_area() -> None:
    sector = Sector((10.0, 20.0), (-20.0, 70.0))
    quads = sector_quads(sector, segments_per_turn=720)
    total = sum(_polygon_area(q) for q in quads)
    exact = 0.5 * math.radians(90.0) * (20.0**2 - 10.0**2)
    assert total == pytest.approx(exact, rel=1e-4)


def test_quads_of_full_ring() -> None:
    quads = sector_quads(Sector((3.0, 4.0), (0.0, 360.0)), segments_per_turn=1440)
    assert sum(_polygon_area(q) for q in quads) == pytest.approx(math.pi * 7.0, rel=1e-4)


def test_mirrored_twin_is_rotated_half_a_turn() -> None:
    sector = Sector((10.0, 20.0), (30.0, 60.0))
    twin = sector.mirrored()
    assert twin.frequency == sector.frequency
    assert twin.orientation == pytest.approx((210.0, 240.0))
    # Each point of the twin is the negation of a point of the sector.
    for p in sector_outline(twin, 36):
        radius, theta = to_polar(-p[0], -p[1])
        assert 10.0 - 1e-9 <= radius <= 20.0 + 1e-9
        assert angle_in_range(theta, 30.0, 60.0, tolerance=1e-9)
    ring = Sector((1.0, 2.0), (0.0, 360.0))
    assert ring.mirrored() == ring
    across = Sector((1.0, 2.0), (170.0, 200.0)).mirrored()
    assert across.orientation == pytest.approx((-10.0, 20.0))


# -- hit testing --------------------------------------------------------------------------------

SECTOR = Sector((20.0, 40.0), (30.0, 60.0))


def test_hit_body() -> None:
    assert hit_test([SECTOR], VIEW, *screen_of(VIEW, 30.0, 45.0)) == Hit(HitKind.BODY, 0)


def test_hit_twin() -> None:
    assert hit_test([SECTOR], VIEW, *screen_of(VIEW, 30.0, 225.0)) == Hit(
        HitKind.TWIN, 0, mirrored=True
    )


def test_hit_nothing() -> None:
    assert hit_test([SECTOR], VIEW, *screen_of(VIEW, 30.0, 120.0)).kind == HitKind.NONE
    assert hit_test([], VIEW, 0.0, 0.0).kind == HitKind.NONE


@pytest.mark.parametrize(
    ("frequency", "theta", "kind"),
    [
        (20.0, 45.0, HitKind.F_MIN),
        (40.0, 45.0, HitKind.F_MAX),
        (30.0, 30.0, HitKind.THETA_MIN),
        (30.0, 60.0, HitKind.THETA_MAX),
    ],
)
def test_hit_each_edge(frequency: float, theta: float, kind: HitKind) -> None:
    sx, sy = screen_of(VIEW, frequency, theta)
    for dx, dy in ((0, 0), (3, 0), (0, -3), (-2, 2)):
        hit = hit_test([SECTOR], VIEW, sx + dx, sy + dy, tolerance_px=5.0)
        assert hit == Hit(kind, 0, False), (dx, dy)


def test_edge_tolerance_is_in_pixels() -> None:
    # F_max edge at 40; 1 unit = 5 px at this scale, so 41 is 5 px away and 41.5 is 7.5 px.
    near = screen_of(VIEW, 41.0, 45.0)
    far = screen_of(VIEW, 41.5, 45.0)
    assert hit_test([SECTOR], VIEW, *near, tolerance_px=6.0).kind == HitKind.F_MAX
    assert hit_test([SECTOR], VIEW, *far, tolerance_px=6.0).kind == HitKind.NONE
    zoomed = VIEW.zoomed(0.5)  # 2.5 px per unit: 41.5 is now 3.75 px away
    assert hit_test([SECTOR], zoomed, *screen_of(zoomed, 41.5, 45.0), 6.0).kind == HitKind.F_MAX


def test_hit_edge_of_twin_is_mirrored() -> None:
    hit = hit_test([SECTOR], VIEW, *screen_of(VIEW, 40.0, 225.0))
    assert hit == Hit(HitKind.F_MAX, 0, mirrored=True)


def test_edge_arc_does_not_extend_past_sector_ends() -> None:
    # On the F_max circle but 30 degrees beyond theta_max: far from every edge.
    assert hit_test([SECTOR], VIEW, *screen_of(VIEW, 40.0, 90.0)).kind == HitKind.NONE


def test_ring_has_no_theta_edges_and_no_twin() -> None:
    ring = Sector((20.0, 40.0), (0.0, 360.0))
    assert hit_test([ring], VIEW, *screen_of(VIEW, 30.0, 0.0)).kind == HitKind.BODY
    assert hit_test([ring], VIEW, *screen_of(VIEW, 30.0, 200.0)).kind == HitKind.BODY
    assert hit_test([ring], VIEW, *screen_of(VIEW, 20.0, 123.0)).kind == HitKind.F_MIN


def test_sector_across_zero_degrees() -> None:
    across = Sector((20.0, 40.0), (-20.0, 20.0))
    assert hit_test([across], VIEW, *screen_of(VIEW, 30.0, 350.0)).kind == HitKind.BODY
    assert hit_test([across], VIEW, *screen_of(VIEW, 30.0, 340.0)).kind == HitKind.THETA_MIN
    assert hit_test([across], VIEW, *screen_of(VIEW, 30.0, 180.0)).kind == HitKind.TWIN


def test_degenerate_frequency_picks_nearest_side() -> None:
    line = Sector((30.0, 30.0), (0.0, 90.0))
    outside = hit_test([line], VIEW, *screen_of(VIEW, 30.6, 45.0))
    inside = hit_test([line], VIEW, *screen_of(VIEW, 29.4, 45.0))
    assert {outside.kind, inside.kind} <= {HitKind.F_MIN, HitKind.F_MAX}
    # Both sides are at the same place; what matters is that a drag can widen the band.
    assert outside.kind.is_edge and inside.kind.is_edge


def test_topmost_and_preferred_region_win() -> None:
    a = Sector((20.0, 40.0), (30.0, 60.0))
    b = Sector((25.0, 35.0), (40.0, 50.0))
    point = screen_of(VIEW, 30.0, 45.0)
    assert hit_test([a, b], VIEW, *point).index == 1
    assert hit_test([a, b], VIEW, *point, prefer=0).index == 0


def test_edge_wins_over_body() -> None:
    a = Sector((20.0, 40.0), (30.0, 60.0))
    inner = Sector((29.0, 31.0), (0.0, 90.0))
    hit = hit_test([inner, a], VIEW, *screen_of(VIEW, 31.0, 45.0), tolerance_px=3.0)
    assert hit == Hit(HitKind.F_MAX, 0)


# -- snapping and ticks -------------------------------------------------------------------------


@pytest.mark.parametrize(("scale", "step"), [(5.0, 2.0), (1.0, 10.0), (100.0, 0.1), (8.0, 1.0)])
def test_snap_step(scale: float, step: float) -> None:
    assert snap_step(scale, min_pixels=8.0) == pytest.approx(step)
    assert snap_step(scale) * scale >= 8.0 - 1e-9


def test_snap() -> None:
    assert snap(23.7, 5.0) == 25.0
    assert snap(0.3 * 3, 0.1) == 0.9
    assert snap(4.2, 0.0) == 4.2


def test_nice_ticks() -> None:
    ticks = nice_ticks(-37.0, 41.0, 8)
    assert ticks == [-30.0, -20.0, -10.0, 0.0, 10.0, 20.0, 30.0, 40.0]
    assert nice_ticks(0.0, 1.0, 5) == [0.0, 0.2, 0.4, 0.6, 0.8, 1.0]
    assert nice_ticks(1.0, 1.0) == []


# -- drags --------------------------------------------------------------------------------------


def test_create_drag_gives_press_to_release_range() -> None:
    drag = Drag.create(from_polar(20.0, 30.0))
    assert drag.mode == DragMode.CREATE
    drag.update(from_polar(25.0, 45.0))
    out = drag.update(from_polar(32.0, 60.0))
    assert out.frequency == pytest.approx((20.0, 32.0))
    assert out.orientation == pytest.approx((30.0, 60.0))


def test_create_drag_backwards_is_ordered() -> None:
    drag = Drag.create(from_polar(32.0, 60.0))
    out = drag.update(from_polar(20.0, 30.0))
    assert out.frequency == pytest.approx((20.0, 32.0))
    assert out.orientation == pytest.approx((30.0, 60.0))


def test_create_drag_across_zero_degrees() -> None:
    drag = Drag.create(from_polar(20.0, 350.0))
    drag.update(from_polar(22.0, 0.0))
    out = drag.update(from_polar(25.0, 15.0))
    assert out.orientation == pytest.approx((-10.0, 15.0))


def test_create_full_ring_with_modifier() -> None:
    drag = Drag.create(from_polar(10.0, 80.0), full_ring=True)
    out = drag.update(from_polar(14.0, 100.0))
    assert out == Sector(pytest.approx((10.0, 14.0)), (0.0, 360.0))  # type: ignore[arg-type]


def test_create_with_snapping() -> None:
    drag = Drag.create(from_polar(20.4, 31.0), snap_frequency=1.0, snap_theta=5.0)
    out = drag.update(from_polar(31.8, 58.0))
    assert out.frequency == (20.0, 32.0)
    assert out.orientation == (30.0, 60.0)


def test_create_drag_going_round_clamps_to_full_turn() -> None:
    drag = Drag.create(from_polar(20.0, 0.0))
    for theta in range(0, 400, 20):
        out = drag.update(from_polar(20.0, float(theta)))
    assert out.orientation[1] - out.orientation[0] == pytest.approx(360.0)


def test_move_body_keeps_sizes() -> None:
    hit = Hit(HitKind.BODY, 0)
    drag = Drag.from_hit(hit, SECTOR, from_polar(30.0, 45.0))
    drag.update(from_polar(33.0, 60.0))
    out = drag.update(from_polar(35.0, 75.0))
    assert out.frequency == pytest.approx((25.0, 45.0))
    assert out.orientation == pytest.approx((60.0, 90.0))


def test_move_body_clamps_at_origin() -> None:
    drag = Drag.from_hit(Hit(HitKind.BODY, 0), SECTOR, from_polar(30.0, 45.0))
    out = drag.update(from_polar(1.0, 45.0))
    assert out.frequency == pytest.approx((0.0, 20.0))


def test_move_body_across_zero_and_round_the_origin() -> None:
    sector = Sector((20.0, 40.0), (10.0, 30.0))
    drag = Drag.from_hit(Hit(HitKind.BODY, 0), sector, from_polar(30.0, 20.0))
    out = drag.update(from_polar(30.0, 355.0))  # rotate -25 degrees
    assert out.orientation == pytest.approx((-15.0, 5.0))
    for theta in range(355, -400, -15):  # keep turning clockwise for more than a turn
        out = drag.update(from_polar(30.0, theta % 360.0))
    assert out.orientation[1] - out.orientation[0] == pytest.approx(20.0)


def test_move_twin_moves_region_mirrored() -> None:
    drag = Drag.from_hit(Hit(HitKind.TWIN, 0, True), SECTOR, from_polar(30.0, 225.0))
    out = drag.update(from_polar(30.0, 235.0))
    assert out.orientation == pytest.approx((40.0, 70.0))
    assert out.frequency == pytest.approx((20.0, 40.0))


def test_move_ring_keeps_full_orientation() -> None:
    ring = Sector((20.0, 40.0), (0.0, 360.0))
    drag = Drag.from_hit(Hit(HitKind.BODY, 0), ring, from_polar(30.0, 10.0))
    out = drag.update(from_polar(35.0, 80.0))
    assert out == Sector((25.0, 45.0), (0.0, 360.0))


@pytest.mark.parametrize(
    ("kind", "to", "frequency", "orientation"),
    [
        (HitKind.F_MIN, (25.0, 45.0), (25.0, 40.0), (30.0, 60.0)),
        (HitKind.F_MAX, (50.0, 45.0), (20.0, 50.0), (30.0, 60.0)),
        (HitKind.F_MIN, (45.0, 45.0), (40.0, 45.0), (30.0, 60.0)),  # past F_max: swapped
        (HitKind.F_MAX, (10.0, 45.0), (10.0, 20.0), (30.0, 60.0)),  # past F_min: swapped
        (HitKind.THETA_MIN, (30.0, 10.0), (20.0, 40.0), (10.0, 60.0)),
        (HitKind.THETA_MAX, (30.0, 90.0), (20.0, 40.0), (30.0, 90.0)),
        (HitKind.THETA_MAX, (30.0, 20.0), (20.0, 40.0), (20.0, 30.0)),  # past theta_min
        (HitKind.THETA_MIN, (30.0, 340.0), (20.0, 40.0), (-20.0, 60.0)),  # across 0
    ],
)
def test_edge_drags(
    kind: HitKind,
    to: tuple[float, float],
    frequency: tuple[float, float],
    orientation: tuple[float, float],
) -> None:
    press = {
        HitKind.F_MIN: (20.0, 45.0),
        HitKind.F_MAX: (40.0, 45.0),
        HitKind.THETA_MIN: (30.0, 30.0),
        HitKind.THETA_MAX: (30.0, 60.0),
    }[kind]
    drag = Drag.from_hit(Hit(kind, 0), SECTOR, from_polar(*press))
    # Walk there in small steps, as a mouse does.
    f0, t0 = press
    steps = 20
    d_t = signed_angle_delta(t0, to[1])
    for i in range(1, steps + 1):
        out = drag.update(from_polar(f0 + (to[0] - f0) * i / steps, t0 + d_t * i / steps))
    assert out.frequency == pytest.approx(frequency)
    assert out.orientation == pytest.approx(orientation)
    assert 0 <= out.frequency[0] <= out.frequency[1]
    assert out.orientation[0] <= out.orientation[1] <= out.orientation[0] + 360


def test_theta_edge_drag_clamps_span_to_360() -> None:
    drag = Drag.from_hit(Hit(HitKind.THETA_MAX, 0), SECTOR, from_polar(30.0, 60.0))
    for theta in range(60, 60 + 400, 10):
        out = drag.update(from_polar(30.0, theta % 360.0))
    assert out.orientation == (0.0, 360.0)


def test_edge_drag_with_snapping() -> None:
    drag = Drag.from_hit(
        Hit(HitKind.F_MAX, 0), SECTOR, from_polar(40.0, 45.0), snap_frequency=5.0, snap_theta=5.0
    )
    assert drag.update(from_polar(43.1, 45.0)).frequency == (20.0, 45.0)


def test_edge_drag_on_twin() -> None:
    drag = Drag.from_hit(Hit(HitKind.THETA_MAX, 0, True), SECTOR, from_polar(30.0, 240.0))
    out = drag.update(from_polar(30.0, 250.0))
    assert out.orientation == pytest.approx((30.0, 70.0))


def test_drag_results_always_valid_for_spec() -> None:
    from designer.spec import Region

    rng = np.random.default_rng(1)
    kinds = [HitKind.BODY, HitKind.F_MIN, HitKind.F_MAX, HitKind.THETA_MIN, HitKind.THETA_MAX]
    for trial in range(50):
        kind = kinds[trial % len(kinds)]
        drag = Drag.from_hit(Hit(kind, 0), SECTOR, from_polar(30.0, 45.0))
        for fx, fy in rng.uniform(-60, 60, size=(30, 2)):
            out = drag.update((float(fx), float(fy)))
            Region(frequency=out.frequency, orientation=out.orientation)  # validates


def test_drag_from_no_hit_is_refused() -> None:
    with pytest.raises(ValueError, match="NONE"):
        Drag.from_hit(Hit(), SECTOR, (0.0, 0.0))


def test_arc_segments_keep_chords_within_the_error() -> None:
    """The count is the smallest whose chords stay within max_error of the circle (between
    the bounds): fewer segments at small radii, the cap at large ones."""
    for radius in (5.0, 40.0, 120.0, 185.0, 300.0, 2000.0):
        count = arc_segments_per_turn(radius, max_error_px=0.25, smallest=8, largest=4096)
        assert radius * (1 - math.cos(math.pi / count)) <= 0.25 + 1e-12
        assert radius * (1 - math.cos(math.pi / (count - 1))) > 0.25
    assert arc_segments_per_turn(185.0) < 128  # the canvas ring: ~60, not 128
    assert arc_segments_per_turn(1e6) == 128
    assert arc_segments_per_turn(0.1) == 24  # below the error: the smallest
