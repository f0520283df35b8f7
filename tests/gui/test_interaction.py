"""Canvas mouse input -> design edits, driven without a window."""

from __future__ import annotations

from pathlib import Path

import pytest

from designer.gui.canvas import CanvasView, from_polar
from designer.gui.interaction import PointerInput, canvas_step
from designer.gui.state import AppState, apply_edit, undo
from designer.spec import load_spec

DEFAULT = Path(__file__).resolve().parents[2] / "presets" / "default.json"


@pytest.fixture
def app() -> AppState:
    state = AppState.new(load_spec(DEFAULT), path=str(DEFAULT))
    state.canvas = CanvasView(0.0, 0.0, 600.0, 600.0, (0.0, 0.0), 5.0)
    return state


def at(app: AppState, frequency: float, theta: float) -> tuple[float, float]:
    return app.canvas.to_screen(*from_polar(frequency, theta))


def drag(
    app: AppState,
    start: tuple[float, float],
    end: tuple[float, float],
    steps: int = 10,
    shift: bool = False,
) -> None:
    """Press at polar ``start``, move in steps to polar ``end``, release."""
    apply_edit_step(app, PointerInput(at(app, *start), pressed=True, down=True, shift=shift))
    for i in range(1, steps + 1):
        f = start[0] + (end[0] - start[0]) * i / steps
        t = start[1] + (end[1] - start[1]) * i / steps
        apply_edit_step(app, PointerInput(at(app, f, t), down=True))
    apply_edit_step(app, PointerInput(at(app, *end), released=True))


def apply_edit_step(app: AppState, pointer: PointerInput) -> None:
    edit = canvas_step(app, pointer)
    if edit is not None:
        apply_edit(app, edit.spec, edit.label, edit.coalesce)


def test_paint_region_on_empty_space(app: AppState) -> None:
    drag(app, (40.0, 20.0), (50.0, 60.0))
    assert len(app.spec.regions) == 2
    region = app.spec.regions[1]
    assert region.frequency == pytest.approx((40.0, 50.0))
    assert region.orientation == pytest.approx((20.0, 60.0))
    assert app.selection == 1
    assert app.drag is None
    # The whole gesture is one undo step.
    assert app.history.undo_label == "add region"
    undo(app)
    assert len(app.spec.regions) == 1


def test_paint_full_ring_with_shift(app: AppState) -> None:
    drag(app, (40.0, 20.0), (50.0, 60.0), shift=True)
    assert app.spec.regions[1].orientation == (0.0, 360.0)


def test_click_on_empty_space_clears_selection(app: AppState) -> None:
    apply_edit_step(app, PointerInput(at(app, 45.0, 30.0), pressed=True, down=True))
    apply_edit_step(app, PointerInput(at(app, 45.0, 30.0), released=True))
    assert app.selection is None
    assert len(app.spec.regions) == 1


def test_drag_edge_of_ring(app: AppState) -> None:
    drag(app, (32.0, 10.0), (38.0, 10.0))  # the default's F_max edge is at 32
    assert app.spec.regions[0].frequency == pytest.approx((24.0, 38.0))
    assert app.history.undo_label == "region 1 F_max"


def test_move_body(app: AppState) -> None:
    drag(app, (40.0, 20.0), (50.0, 60.0))
    drag(app, (45.0, 40.0), (47.0, 50.0))
    region = app.spec.regions[1]
    assert region.frequency == pytest.approx((42.0, 52.0))
    assert region.orientation == pytest.approx((30.0, 70.0))
    assert len(app.history) == 3


def test_wheel_zooms_about_mouse(app: AppState) -> None:
    pos = at(app, 20.0, 0.0)
    before = app.canvas.to_freq(*pos)
    canvas_step(app, PointerInput(pos, wheel=2.0))
    assert app.canvas.scale == pytest.approx(5.0 * 1.15**2)
    assert app.canvas.to_freq(*pos) == pytest.approx(before)


def test_pan(app: AppState) -> None:
    canvas_step(app, PointerInput((0.0, 0.0), pan=(10.0, 0.0)))
    assert app.canvas.center == pytest.approx((-2.0, 0.0))


def test_snapping_with_ctrl(app: AppState) -> None:
    apply_edit_step(app, PointerInput(at(app, 40.3, 21.0), pressed=True, down=True, ctrl=True))
    apply_edit_step(app, PointerInput(at(app, 49.6, 59.0), down=True))
    apply_edit_step(app, PointerInput(at(app, 49.6, 59.0), released=True))
    region = app.spec.regions[1]
    assert region.frequency == (40.0, 50.0)
    assert region.orientation == (20.0, 60.0)
