"""Progressive preview scheduling and the GUI's image helpers (no window)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from designer.gui.preview import (
    DraftSizer,
    PreviewRequest,
    PreviewScheduler,
    Throttle,
    frame_stats,
    log_unit,
    rgba8,
    spectrum_axis,
    spectrum_rgba,
    tile_rects,
    zoom_window,
)


class Clock:
    def __init__(self) -> None:
        self.now = 0.0

    def __call__(self) -> float:
        return self.now


def test_draft_first_then_full_after_settling() -> None:
    clock = Clock()
    sched = PreviewScheduler(draft=128, full=512, settle=0.15, clock=clock)
    first = sched.want("a", dragging=False)
    assert first == PreviewRequest("a", 128)
    assert sched.want("a", dragging=False) is None  # already requested
    sched.shown(first)
    clock.now = 0.1
    assert sched.want("a", dragging=False) is None  # not settled yet
    clock.now = 0.2
    full = sched.want("a", dragging=False)
    assert full == PreviewRequest("a", 512)
    sched.shown(full)
    assert sched.is_final
    assert sched.want("a", dragging=False) is None


def test_throttle_limits_only_while_busy() -> None:
    clock = Clock()
    throttle = Throttle(0.095, clock=clock)  # every 10th frame of 10 ms, with room for rounding
    assert throttle.go(busy=True)  # the first go is never held back
    clock.now = 0.05
    assert not throttle.go(busy=True)
    assert throttle.go(busy=False)  # not busy (drag over): at once
    clock.now = 0.12
    assert not throttle.go(busy=True)  # 0.07 s after the last go
    clock.now = 0.16
    assert throttle.go(busy=True)
    goes = 0
    for step in range(1, 101):  # one simulated second of 100 frames while busy
        clock.now = 0.16 + step * 0.01
        goes += throttle.go(busy=True)
    assert goes == 10


def test_dragging_keeps_drafts() -> None:
    clock = Clock()
    sched = PreviewScheduler(clock=clock)
    for step in range(5):
        clock.now = step * 1.0
        request = sched.want(("spec", step), dragging=True)
        assert request is not None and request.size == sched.draft
        sched.shown(request)
    clock.now = 10.0
    assert sched.want(("spec", 4), dragging=True) is None  # still dragging: no full render
    request = sched.want(("spec", 4), dragging=False)
    assert request is not None and request.size == sched.full


def test_released_drag_asks_full_at_once() -> None:
    clock = Clock()
    sched = PreviewScheduler(draft=128, full=512, settle=0.15, clock=clock)
    first = sched.want("a", dragging=True)
    assert first is not None
    sched.shown(first)
    clock.now = 0.01
    # The release frame's design is new, but the edit is over: no settle wait.
    assert sched.want("b", dragging=False, finished=True) == PreviewRequest("b", 512)
    clock.now = 0.02
    typed = sched.want("c", dragging=False)  # a typed value: drafts until it settles
    assert typed == PreviewRequest("c", 128)
    sched.shown(typed)
    assert sched.want("c", dragging=False) is None
    assert sched.want("c", dragging=True, finished=True) is None  # dragging wins


def test_new_key_while_full_pending_asks_draft() -> None:
    clock = Clock()
    sched = PreviewScheduler(clock=clock)
    clock.now = 1.0
    sched.want("a", dragging=False)
    clock.now = 2.0
    assert sched.want("a", dragging=False) == PreviewRequest("a", 512)
    assert sched.want("b", dragging=False) == PreviewRequest("b", 128)
    assert not sched.is_final


def test_forget_asks_again() -> None:
    sched = PreviewScheduler(clock=Clock())
    request = sched.want("a", dragging=True)
    sched.forget()
    assert sched.want("a", dragging=True) == request


def test_frame_stats() -> None:
    mean, p95 = frame_stats([0.01] * 95 + [0.1] * 5)
    assert mean == pytest.approx(0.0145)
    assert 0.01 <= p95 <= 0.1
    assert all(np.isnan(frame_stats([])))


def test_log_unit() -> None:
    s = np.array([[1.0, 0.1, 1e-4, 1e-8, 0.0]])
    u = log_unit(s, decades=4.0)
    assert u.dtype == np.float32
    assert u[0].tolist() == pytest.approx([1.0, 0.75, 0.0, 0.0, 0.0])
    assert not log_unit(np.zeros((2, 2))).any()
    assert not log_unit(np.full((2, 2), np.nan)).any()


def test_spectrum_rgba_puts_high_fy_on_top() -> None:
    s = np.zeros((4, 3))
    s[3, 1] = 1.0  # highest fy row
    data = np.frombuffer(spectrum_rgba(s), dtype=np.uint8).reshape(4, 3, 4)
    assert data[0, 1, 3] == 255 and data[3, 1, 3] == 0


def test_rgba8() -> None:
    data = rgba8(np.array([[[0.0, 0.5, 1.0]]]), 1.0)
    assert list(data) == [0, 128, 255, 255]


def test_spectrum_axis_cell_centres() -> None:
    assert spectrum_axis(-1.0, 1.0, 4).tolist() == [-0.75, -0.25, 0.25, 0.75]


def test_zoom_window_about_anchor() -> None:
    assert zoom_window((0.0, 0.0, 1.0, 1.0), 2.0, (0.5, 0.5)) == (0.25, 0.25, 0.75, 0.75)
    assert zoom_window((0.0, 0.0, 2.0, 2.0), 0.5, (0.0, 0.0)) == (0.0, 0.0, 4.0, 4.0)


def test_draft_sizer_fits_the_budget() -> None:
    """Render cost ~ pixels: the side follows sqrt(budget / seconds per pixel), on the grid."""
    sizer = DraftSizer(budget=0.004, smallest=64, largest=256, step=16, start=128, smoothing=1.0)
    assert sizer.side == 128
    sizer.measured(128, 0.016)  # 4x over budget: half the side
    assert sizer.side == 64
    sizer.measured(64, 0.001)  # 2.44e-7 s/px -> sqrt(0.004 / 2.44e-7) = 128
    assert sizer.side == 128
    sizer.measured(128, 1e-6)  # a fast GPU: the largest draft
    assert sizer.side == 256
    sizer.measured(256, 10.0)  # very slow: never below the smallest
    assert sizer.side == 64
    sizer.measured(64, 0.0)  # a zero or failed timing changes nothing
    assert sizer.side == 64


def test_draft_sizer_averages_and_checks_its_bounds() -> None:
    sizer = DraftSizer(budget=0.004, smoothing=0.5, start=128, step=16)
    sizer.measured(128, 0.004)  # exactly on budget
    assert sizer.side == 128
    sizer.measured(128, 0.016)  # one slow frame moves half way (2.5x per pixel): not to 64
    assert 64 < sizer.side < 128 and sizer.side % 16 == 0
    with pytest.raises(ValueError):
        DraftSizer(smallest=128, start=64)


def test_draft_interval_spreads_a_slow_smallest_draft_over_frames() -> None:
    """A draft that fits the budget is rendered every frame; when even the smallest draft is
    over it (llvmpipe: ~6 ms for 64^2 against 4 ms) drafts come every ceil(time / budget)
    frames, at most ``max_interval``, so the average cost per frame stays near the budget."""
    sizer = DraftSizer(budget=0.004, smallest=64, largest=256, step=16, start=128, smoothing=1.0)
    assert sizer.interval == 1
    sizer.measured(128, 0.004)  # on budget at 128
    assert (sizer.side, sizer.interval) == (128, 1)
    sizer.measured(64, 0.006)  # smallest, 1.5x the budget: every other frame
    assert (sizer.side, sizer.interval) == (64, 2)
    sizer.measured(64, 0.010)  # 2.5x: every third frame
    assert sizer.interval == 3
    sizer.measured(64, 0.1)  # 25x: capped
    assert sizer.interval == 3
    sizer.measured(64, 0.0005)  # fast again: a bigger draft, every frame
    assert sizer.side > 64 and sizer.interval == 1
    assert DraftSizer(max_interval=1, smoothing=1.0).interval == 1
    capped = DraftSizer(max_interval=2, smoothing=1.0)
    capped.measured(64, 0.1)
    assert capped.interval == 2
    with pytest.raises(ValueError):
        DraftSizer(max_interval=0)


def test_tile_rects_cover_the_square_without_gaps() -> None:
    rects = tile_rects(10.0, 20.0, 101.0, 2)
    assert len(rects) == 4
    assert rects[0] == (10.0, 20.0, 60.5, 70.5)
    assert rects[3] == (60.5, 70.5, 111.0, 121.0)
    assert rects[0][2] == rects[1][0] and rects[0][3] == rects[2][1]  # shared edges
    area = sum((x1 - x0) * (y1 - y0) for x0, y0, x1, y1 in rects)
    assert area == pytest.approx(101.0**2)
    assert tile_rects(0.0, 0.0, 30.0, 3)[4] == (10.0, 10.0, 20.0, 20.0)


def test_aliases_compares_the_design_with_the_nyquist_frequency() -> None:
    from designer.gui.preview import ALIAS_REACH, aliases
    from designer.spec import load_spec

    spec = load_spec(Path(__file__).resolve().parents[2] / "presets" / "default.json")
    highest = max(r.frequency[1] for r in spec.regions) + ALIAS_REACH * spec.kernel.bandwidth
    size = 512
    side = size / (2.0 * highest)  # the window side at which Nyquist equals that frequency
    assert not aliases(spec, (0.0, 0.0, 0.99 * side, 0.5 * side), size)
    assert aliases(spec, (0.0, 0.0, 1.01 * side, 0.5 * side), size)  # the longer side counts
    assert aliases(spec, (0.0, 0.0, 0.5 * side, 1.01 * side), size)
