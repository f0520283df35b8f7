"""The Spectrum panel: the frequency plane with the heat map and the regions, edited by mouse.

The mouse logic is :func:`designer.gui.interaction.canvas_step` (pure, tested without a
window); this module reads imgui's input into a :class:`PointerInput` and draws.
"""

from __future__ import annotations

import dataclasses
from typing import Any

from designer.gui.actions import remove_region_edit
from designer.gui.canvas import (
    Sector,
    arc_segments_per_turn,
    fit_scale,
    from_polar,
    hit_test,
    nice_ticks,
    sector_outline,
    to_polar,
)
from designer.gui.history import History
from designer.gui.interaction import PointerInput, canvas_step, sectors_of
from designer.gui.session import Session
from designer.gui.state import AppState, Edit, duplicate_region
from designer.gui.widgets import REGION_COLOURS, try_edit, u32


def gui_spectrum_canvas(session: Session) -> Edit | None:
    """The frequency plane: heat map, axes, regions; paint, move and edit regions by mouse."""
    from imgui_bundle import imgui

    state = session.state
    flags = state.flags
    _, flags.snap = imgui.checkbox("Snap", flags.snap)
    imgui.same_line()
    _, flags.show_twins = imgui.checkbox("Twins", flags.show_twins)
    imgui.same_line()
    _, flags.show_heatmap = imgui.checkbox("Spectrum", flags.show_heatmap)
    imgui.same_line()
    imgui.begin_disabled(not flags.show_heatmap)
    changed, flags.heatmap_measured = imgui.checkbox("Measured", flags.heatmap_measured)
    if changed and flags.heatmap_measured:
        flags.heatmap_exemplar = False
    imgui.end_disabled()
    if imgui.is_item_hovered(imgui.HoveredFlags_.allow_when_disabled):
        imgui.set_tooltip(
            "Heat map: the measured (Welch) spectrum of the preview image instead of the\n"
            "analytic spectrum of the design"
        )
    imgui.same_line()
    imgui.begin_disabled(not flags.show_heatmap or session.exemplar is None)
    changed, flags.heatmap_exemplar = imgui.checkbox("Exemplar", flags.heatmap_exemplar)
    if changed and flags.heatmap_exemplar:
        flags.heatmap_measured = False
    imgui.end_disabled()
    if imgui.is_item_hovered(imgui.HoveredFlags_.allow_when_disabled):
        imgui.set_tooltip(
            "Heat map: the measured spectrum of the exemplar imported with\n"
            "File > Import from image, under the regions fitted to it"
        )
    imgui.same_line()
    if imgui.button("Fit"):
        state.fit_canvas = True
    imgui.same_line()
    imgui.text_disabled("drag: paint (Shift: ring)  wheel: zoom  middle: pan  Ctrl: snap")

    pos = imgui.get_cursor_screen_pos()
    avail = imgui.get_content_region_avail()
    width, height = max(avail.x, 64.0), max(avail.y, 64.0)
    imgui.invisible_button(
        "canvas",
        imgui.ImVec2(width, height),
        imgui.ButtonFlags_.mouse_button_left | imgui.ButtonFlags_.mouse_button_middle,
    )
    hovered = imgui.is_item_hovered()
    state.canvas = state.canvas.with_rect(pos.x, pos.y, width, height)
    if state.fit_canvas:
        state.fit_canvas = session.metrics.frame < 4  # the docked size settles in the first frames
        f_max = max(r.frequency[1] for r in state.spec.regions)
        state.canvas = type(state.canvas)(
            pos.x, pos.y, width, height, (0.0, 0.0), fit_scale(width, height, f_max, 1.3)
        )

    io = imgui.get_io()
    mouse = (io.mouse_pos.x, io.mouse_pos.y)
    showing_b = session.compare.shows_b and session.compare.mode == "b"  # read-only
    pan = (0.0, 0.0)
    if imgui.is_item_active() and imgui.is_mouse_down(imgui.MouseButton_.middle):
        pan = (io.mouse_delta.x, io.mouse_delta.y)
    pointer = PointerInput(
        mouse,
        hovered=hovered,
        pressed=hovered and imgui.is_mouse_clicked(imgui.MouseButton_.left) and not showing_b,
        down=imgui.is_mouse_down(imgui.MouseButton_.left),
        released=imgui.is_mouse_released(imgui.MouseButton_.left),
        wheel=io.mouse_wheel if hovered else 0.0,
        pan=pan,
        shift=io.key_shift,
        ctrl=io.key_ctrl,
    )
    scripted = session.replay is not None and session.replay.phase in ("drag", "settle")
    edit = None if scripted else canvas_step(state, pointer)  # --replay-drag owns the mouse

    _draw_canvas(session)

    if hovered and state.drag is None:
        _canvas_tooltip(state, mouse)
    if hovered and imgui.is_mouse_clicked(imgui.MouseButton_.right) and not showing_b:
        hit = hit_test(sectors_of(state), state.canvas, *mouse, prefer=state.selection)
        if hit.index >= 0:
            state.selection = hit.index
        imgui.open_popup("canvas-menu")
    if imgui.begin_popup("canvas-menu"):
        index = state.selection
        if index is not None and index < len(state.spec.regions):
            if imgui.menu_item_simple(f"Delete region {index + 1}", "Delete"):
                edit = remove_region_edit(session, index) or edit
            if imgui.menu_item_simple(f"Duplicate region {index + 1}"):
                edit = try_edit(session, lambda: duplicate_region(state.spec, index), "duplicate")
        if imgui.menu_item_simple("Fit view"):
            state.fit_canvas = True
        imgui.end_popup()
    return edit


def _draw_canvas(session: Session) -> None:
    """The canvas of A, of B (read-only) or both, A left and B right of the split line."""
    from imgui_bundle import imgui

    from designer.gui.widgets import u32

    state = session.state
    view = state.canvas
    compare = session.compare
    draw = imgui.get_window_draw_list()
    Part = tuple[AppState, str, tuple[float, float, float, float] | None]
    a_part: Part = (state, "heat", session.a.view.heat_bounds)
    b_part: Part | None = None
    if compare.shows_b and compare.held is not None:
        b_state = dataclasses.replace(
            state, history=History(compare.held), selection=None, drag=None
        )
        b_part = (b_state, "heat_b", compare.view.heat_bounds)
    split = compare.split if compare.mode == "split" else (0.0 if b_part else 1.0)
    x_split = view.x + split * view.width
    parts: list[tuple[Part | None, float, float]] = [
        (a_part, view.x, x_split),
        (b_part, x_split, view.x + view.width),
    ]
    for part, x0, x1 in parts:
        if part is None or x1 <= x0:
            continue
        shown, heat, bounds = part
        draw.push_clip_rect(imgui.ImVec2(x0, view.y), imgui.ImVec2(x1, view.y + view.height), True)
        try:
            _draw_canvas_content(session, draw, shown, heat, bounds)
        finally:
            draw.pop_clip_rect()
    if b_part is not None:
        if compare.mode == "split":
            draw.add_line(
                imgui.ImVec2(x_split, view.y),
                imgui.ImVec2(x_split, view.y + view.height),
                u32(1, 1, 1, 0.9),
                2.0,
            )
            draw.add_text(imgui.ImVec2(x_split - 20, view.y + 4), u32(1, 1, 1, 1), "A")
            draw.add_text(imgui.ImVec2(x_split + 10, view.y + 4), u32(1, 1, 1, 1), "B")
        else:
            draw.add_text(
                imgui.ImVec2(view.x + 8, view.y + 4), u32(1, 1, 1, 1), "B (held, read-only)"
            )


def _draw_canvas_content(
    session: Session,
    draw: Any,
    state: AppState,
    heat_name: str,
    heat_bounds: tuple[float, float, float, float] | None,
) -> None:
    from imgui_bundle import imgui

    view = state.canvas
    # No background rectangle: the window background (the cleared framebuffer) is the canvas's.
    heat = session.gl.ref(heat_name)
    if state.flags.show_heatmap and heat is not None and heat_bounds is not None:
        fx0, fy0, fx1, fy1 = heat_bounds
        a = view.to_screen(fx0, fy1)
        b = view.to_screen(fx1, fy0)
        draw.add_image(heat, imgui.ImVec2(*a), imgui.ImVec2(*b))

    # Grid, axes and tick labels.
    fx0, fy0, fx1, fy1 = view.bounds()
    target = max(2, int(min(view.width, view.height) / 70))
    grid, axis, label = u32(1, 1, 1, 0.07), u32(1, 1, 1, 0.35), u32(0.8, 0.8, 0.85, 0.8)
    ticks_x = nice_ticks(fx0, fx1, target)
    ticks_y = nice_ticks(fy0, fy1, target)
    step = ticks_x[1] - ticks_x[0] if len(ticks_x) > 1 else 1.0
    ticks_y = [
        t for t in nice_ticks(fy0, fy1, target * 4) if abs(t / step - round(t / step)) < 1e-6
    ]
    ox, oy = view.to_screen(0.0, 0.0)
    ax_y = min(max(oy, view.y + 2), view.y + view.height - 16)
    ax_x = min(max(ox, view.x + 2), view.x + view.width - 40)
    for t in ticks_x:
        sx, _ = view.to_screen(t, 0.0)
        draw.add_line(imgui.ImVec2(sx, view.y), imgui.ImVec2(sx, view.y + view.height), grid)
        draw.add_text(imgui.ImVec2(sx + 2, ax_y + 1), label, f"{t:g}")
    for t in ticks_y or ticks_x[:0]:
        _, sy = view.to_screen(0.0, t)
        draw.add_line(imgui.ImVec2(view.x, sy), imgui.ImVec2(view.x + view.width, sy), grid)
        if t != 0.0:
            draw.add_text(imgui.ImVec2(ax_x + 3, sy - 14), label, f"{t:g}")
    draw.add_line(imgui.ImVec2(view.x, oy), imgui.ImVec2(view.x + view.width, oy), axis)
    draw.add_line(imgui.ImVec2(ox, view.y), imgui.ImVec2(ox, view.y + view.height), axis)
    draw.add_text(imgui.ImVec2(view.x + view.width - 70, ax_y - 16), label, "f_x (c/u)")
    draw.add_text(imgui.ImVec2(ax_x + 6, view.y + 4), label, "f_y (c/u)")

    # Regions: twins first (fainter), then the regions, the selection on top.
    order = [i for i in range(len(state.spec.regions)) if i != state.selection]
    if state.selection is not None and state.selection < len(state.spec.regions):
        order.append(state.selection)
    sectors = sectors_of(state)
    if state.flags.show_twins:
        for i in order:
            if not sectors[i].is_ring:
                _draw_sector(draw, view, sectors[i].mirrored(), i, state, twin=True)
    for i in order:
        _draw_sector(draw, view, sectors[i], i, state, twin=False)


def _draw_sector(
    draw: Any, view: Any, sector: Sector, index: int, state: AppState, twin: bool
) -> None:
    from imgui_bundle import imgui

    r, g, b = REGION_COLOURS[index % len(REGION_COLOURS)]
    enabled = state.region_enabled(index)
    selected = index == state.selection
    if not enabled:
        r, g, b = 0.55, 0.55, 0.55
    fill_alpha = (0.07 if twin else 0.16) * (1.6 if selected else 1.0)
    line_alpha = 0.45 if twin else (1.0 if selected else 0.8)
    fill = u32(r, g, b, fill_alpha)
    line = u32(r, g, b, line_alpha)
    # Integer widths: ImGui draws those as textured lines, 2 triangles a segment (6 otherwise).
    thickness = 2.0 if selected and not twin else 1.0
    to_screen = view.to_screen
    point = not sector.is_ring and sector.frequency[0] == sector.frequency[1]
    point = point and sector.orientation[0] == sector.orientation[1]
    segments = arc_segments_per_turn(sector.frequency[1] * view.scale)
    if sector.is_ring:
        # A thick circle fills the annulus without the seams of a quad strip.
        centre = imgui.ImVec2(*to_screen(0.0, 0.0))
        f_lo, f_hi = sector.frequency
        width = (f_hi - f_lo) * view.scale
        if width > 0.5:
            draw.add_circle(centre, 0.5 * (f_lo + f_hi) * view.scale, fill, segments, width)
        for radius in sector.frequency:
            if radius > 0:
                draw.add_circle(centre, radius * view.scale, line, segments, thickness)
    elif point:
        # A single frequency and direction (a line pattern): a point, drawn as a ring marker.
        centre = imgui.ImVec2(*to_screen(*from_polar(sector.frequency[0], sector.orientation[0])))
        draw.add_circle_filled(centre, 5.0, fill)
        draw.add_circle(centre, 5.0, line, 16, thickness)
    else:
        points = [imgui.ImVec2(*to_screen(*p)) for p in sector_outline(sector, segments)]
        if len(points) >= 3:
            draw.add_concave_poly_filled(points, fill)
        draw.add_polyline(points, line, thickness, imgui.ImDrawFlags_.closed)
    if not twin:
        f_mid = 0.5 * (sector.frequency[0] + sector.frequency[1])
        t_mid = 90.0 if sector.is_ring else 0.5 * sum(sector.orientation)
        sx, sy = to_screen(*from_polar(f_mid, t_mid))
        if point:  # beside the marker, not on it
            sx, sy = sx + 11, sy - 8
        draw.add_text(imgui.ImVec2(sx - 4, sy - 7), u32(1, 1, 1, 0.9), str(index + 1))


def _canvas_tooltip(state: AppState, mouse: tuple[float, float]) -> None:
    from imgui_bundle import imgui

    fx, fy = state.canvas.to_freq(*mouse)
    radius, theta = to_polar(fx, fy)
    inside = []
    for i, sector in enumerate(sectors_of(state)):
        if sector.contains(radius, theta):
            inside.append(str(i + 1))
        elif sector.mirrored().contains(radius, theta):
            inside.append(f"{i + 1} (twin)")
    hit = hit_test(sectors_of(state), state.canvas, *mouse, prefer=state.selection)
    lines = [f"f = ({fx:.3g}, {fy:.3g}) cycles/unit", f"F = {radius:.3g}, theta = {theta:.1f} deg"]
    lines.append("regions: " + (", ".join(inside) if inside else "none"))
    if hit.kind.is_edge:
        lines.append(f"edge: {hit.kind.value} of region {hit.index + 1}")
    imgui.set_tooltip("\n".join(lines))
