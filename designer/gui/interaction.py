"""Mouse input on the spectrum canvas -> edits of the design (no window).

The imgui layer (``app.gui_spectrum_canvas``) reads the mouse into a :class:`PointerInput`
each frame and calls :func:`canvas_step`; the scripted drag of ``--replay-drag`` builds the
same inputs itself. All decisions (what a press hits, what a drag does, when the undo entry of
a gesture is sealed) are made here, so they are unit-tested without a window.

Mouse map
---------
- left drag on empty space: paint a new region from the press (F, theta) to the mouse;
  with Shift held at the press, a full ring ``[0, 360]``;
- left drag on a region (or its twin): move it (F and theta shift, sizes kept);
- left drag on an edge: move that bound (F_min, F_max, theta_min or theta_max);
- left click: select the region under the mouse (nothing: clear the selection);
- wheel: zoom about the mouse; middle drag: pan;
- snapping (``UiFlags.snap``, or Ctrl held): F to a step from the zoom, theta to 5 degrees.
"""

from __future__ import annotations

from dataclasses import dataclass

from designer.gui.canvas import (
    THETA_SNAP_DEG,
    Drag,
    DragMode,
    HitKind,
    Sector,
    hit_test,
    snap_step,
)
from designer.gui.state import (
    AppState,
    Edit,
    Gesture,
    add_region,
    region_sector,
    set_region_geometry,
)
from designer.spec import SpecError

__all__ = ["ZOOM_STEP", "PointerInput", "canvas_step", "sectors_of"]

ZOOM_STEP = 1.15
"""Zoom factor per wheel notch."""

DRAG_THRESHOLD_PX = 3.0
"""Movement before a press on empty space starts painting a region."""

_EDGE_NAMES = {
    HitKind.F_MIN: "F_min",
    HitKind.F_MAX: "F_max",
    HitKind.THETA_MIN: "theta_min",
    HitKind.THETA_MAX: "theta_max",
}


@dataclass(frozen=True)
class PointerInput:
    """The mouse over the canvas during one frame.

    Attributes
    ----------
    pos : (float, float)
        Mouse position, screen pixels.
    hovered : bool
        Whether the mouse is over the canvas (and not over another window).
    pressed, down, released : bool
        Left button went down this frame / is down / went up this frame.
    wheel : float
        Wheel notches this frame (positive: zoom in).
    pan : (float, float)
        Middle-button drag this frame, pixels.
    shift, ctrl : bool
        Modifier keys.
    """

    pos: tuple[float, float]
    hovered: bool = True
    pressed: bool = False
    down: bool = False
    released: bool = False
    wheel: float = 0.0
    pan: tuple[float, float] = (0.0, 0.0)
    shift: bool = False
    ctrl: bool = False


def sectors_of(state: AppState) -> list[Sector]:
    """The regions of the current design as canvas sectors, in drawing order."""
    return [region_sector(state.spec, i) for i in range(len(state.spec.regions))]


def _snaps(state: AppState, ctrl: bool) -> tuple[float, float]:
    if state.flags.snap or ctrl:
        return snap_step(state.canvas.scale), THETA_SNAP_DEG
    return 0.0, 0.0


def canvas_step(state: AppState, pointer: PointerInput) -> Edit | None:
    """Apply one frame of mouse input to the canvas.

    Parameters
    ----------
    state : AppState
        ``canvas`` (zoom/pan), ``selection`` and ``drag`` are updated in place.
    pointer : PointerInput

    Returns
    -------
    Edit or None
        The design change this frame (the caller applies it with ``apply_edit``), with a
        coalesce key shared by the whole gesture so one drag is one undo step.
    """
    view = state.canvas
    if pointer.hovered and pointer.wheel:
        state.canvas = view.zoomed(ZOOM_STEP**pointer.wheel, pointer.pos)
    if pointer.pan != (0.0, 0.0):
        state.canvas = state.canvas.panned(*pointer.pan)
    view = state.canvas
    freq = view.to_freq(*pointer.pos)

    if pointer.pressed and pointer.hovered and state.drag is None:
        state.gesture_serial += 1
        f_snap, t_snap = _snaps(state, pointer.ctrl)
        hit = hit_test(sectors_of(state), view, *pointer.pos, prefer=state.selection)
        if hit.kind == HitKind.NONE:
            drag = Drag.create(
                freq, full_ring=pointer.shift, snap_frequency=f_snap, snap_theta=t_snap
            )
        else:
            state.selection = hit.index
            drag = Drag.from_hit(hit, region_sector(state.spec, hit.index), freq, f_snap, t_snap)
        state.drag = Gesture(drag, pointer.pos, f"canvas-drag-{state.gesture_serial}")
        return None

    gesture = state.drag
    if gesture is None:
        return None
    edit: Edit | None = None
    if pointer.down or pointer.released:
        dx = pointer.pos[0] - gesture.press_pos[0]
        dy = pointer.pos[1] - gesture.press_pos[1]
        if abs(dx) + abs(dy) >= DRAG_THRESHOLD_PX:
            gesture.started = True
        if gesture.started:
            edit = _drag_edit(state, gesture.drag, freq, gesture.key)
    if pointer.released or not pointer.down:
        if not gesture.started and gesture.drag.mode == DragMode.CREATE:
            state.selection = None  # a click on empty space
        state.history.seal()
        state.drag = None
    return edit


def _drag_edit(state: AppState, drag: Drag, freq: tuple[float, float], key: str) -> Edit | None:
    sector = drag.update(freq)
    try:
        if drag.mode == DragMode.CREATE and drag.index < 0:
            spec = add_region(state.spec, sector)
            drag.index = len(spec.regions) - 1
            state.selection = drag.index
            return Edit(spec, "add region", key)
        if drag.index >= len(state.spec.regions):
            return None
        spec = set_region_geometry(state.spec, drag.index, sector)
    except SpecError as error:
        state.status_bar.notify(str(error), "refused")
        state.drag = None
        return None
    if drag.mode == DragMode.CREATE:
        label = "add region"
    elif drag.mode == DragMode.MOVE:
        label = f"move region {drag.index + 1}"
    else:
        label = f"region {drag.index + 1} {_EDGE_NAMES[drag.kind]}"
    return Edit(spec, label, key)
