"""The Preview panel: the rendered noise; wheel zooms and left drag pans its window."""

from __future__ import annotations

import itertools
from typing import Any

from designer.gui.actions import open_material_panel
from designer.gui.compare import compare_pieces, image_uv, move_split
from designer.gui.preview import tile_rects, zoom_window
from designer.gui.session import Session
from designer.gui.state import Edit
from designer.gui.widgets import field_edit, same_line_if_fits
from designer.spec import replace, spec_to_dict


def gui_preview(session: Session) -> Edit | None:
    """The rendered noise (colormapped); wheel zooms and left drag pans its window.

    *Tile* shows 2 x 2 copies of the spec's window (the texture a bake writes), so that a seam
    shows where the noise is not periodic over it; panning and zooming are off meanwhile.
    Returns the edit of *Use as spec window* (the shown window into ``view.window``), else None.
    """
    from imgui_bundle import imgui

    state = session.state
    shown = session.a.scheduler.current_shown
    size_text = f"{shown.size}^2" if shown is not None else "-"
    final = "final" if session.a.scheduler.is_final else "draft"
    backend = "GPU" if session.gl.gpu is not None else "CPU"
    imgui.text(f"{backend} {size_text} ({final}) {session.a.view.seconds * 1000:.0f} ms")
    same_line_if_fits("Reset view")
    if imgui.small_button("Reset view"):
        state.preview_window = None
    same_line_if_fits("Use as spec window")
    edit: Edit | None = None
    if imgui.small_button("Use as spec window"):
        edit = field_edit(
            session,
            "view",
            lambda: replace(
                state.spec,
                view=dict(spec_to_dict(state.spec)["view"], window=list(state.shown_window)),
            ),
            "view window",
            False,
        )
    same_line_if_fits("Material...")
    if imgui.small_button("Material..."):
        open_material_panel()
    same_line_if_fits("Tile", checkbox=True)
    flags = state.flags
    changed, flags.tile_preview = imgui.checkbox("Tile", flags.tile_preview)
    if changed and flags.tile_preview:
        state.preview_window = None  # one period: the spec's window
    if imgui.is_item_hovered():
        periodic = "periodic: no seam expected" if state.spec.view.periodic else "not periodic"
        imgui.set_tooltip(f"2 x 2 copies of view.window ({periodic})")
    same_line_if_fits("Anti-alias", checkbox=True)
    _, flags.antialias = imgui.checkbox("Anti-alias", flags.antialias)
    if imgui.is_item_hovered():
        now = "filtered now" if session.a.view.filter is not None else "not needed now"
        imgui.set_tooltip(
            "Filter the kernels analytically (Gaussian of half a pixel) when the view would "
            f"alias: zoomed out, fine noise fades to grey instead of moire ({now})"
        )
    if session.a.view.error:
        imgui.text_colored(imgui.ImVec4(1, 0.45, 0.4, 1), session.a.view.error)
    avail = imgui.get_content_region_avail()
    side = max(32.0, min(avail.x, avail.y))
    pos = imgui.get_cursor_screen_pos()
    session.probes.preview_rect = (pos.x, pos.y, side, side)
    ref = session.gl.ref("preview")
    tiled = flags.tile_preview
    session.probes.preview_tiles = (
        tile_rects(pos.x, pos.y, side, 2) if ref is not None and tiled else []
    )
    compare = session.compare
    ref_b = session.gl.ref("preview_b")
    b_window = compare.view.window
    shows_b = compare.shows_b and ref_b is not None and b_window is not None
    mode = compare.mode if shows_b else "a"
    splitting = False
    if not tiled and mode == "a":
        session.probes.preview_texture_drawn = "preview" if ref is not None else ""
        if ref is not None:
            imgui.image(ref, imgui.ImVec2(side, side))
        else:
            imgui.dummy(imgui.ImVec2(side, side))
    else:
        # Each square (the copies of Tile, four of them: independent of the texture's wrap
        # mode) shows A, B or both sides of the split line, which crosses all of them.
        imgui.dummy(imgui.ImVec2(side, side))
        draw = imgui.get_window_draw_list()
        squares = session.probes.preview_tiles or [(pos.x, pos.y, pos.x + side, pos.y + side)]
        uv_b = image_uv(state.shown_window, b_window) if b_window is not None else (0, 0, 1, 1)
        split_x = pos.x + compare.split * side
        refs = {"a": ref, "b": ref_b}
        drawn: list[str] = []
        for piece in compare_pieces(squares, mode, split_x, uv_b):
            texture = refs[piece.side]
            if texture is None:
                continue
            x0, y0, x1, y1 = piece.rect
            u0, v0, u1, v1 = piece.uv
            draw.add_image(
                texture,
                imgui.ImVec2(x0, y0),
                imgui.ImVec2(x1, y1),
                imgui.ImVec2(u0, v0),
                imgui.ImVec2(u1, v1),
            )
            name = "preview" if piece.side == "a" else "preview_b"
            if name not in drawn:
                drawn.append(name)
        session.probes.preview_texture_drawn = "|".join(drawn)
        if mode == "b":
            _label(draw, pos, "B (held, read-only)")
        elif mode == "split":
            splitting = _split_line(session, draw, pos, side)
    painting = session.painting
    brushing = painting.tool is not None and not tiled and mode == "a"
    if brushing and painting.overlay:
        _draw_overlay(session, pos, side)
    if brushing:
        edit = _paint(session, pos, side) or edit
    elif painting.live is not None:  # the brush was put down mid-stroke: the stroke ends there
        painting.live, painting.stroke = None, []
    hovered = imgui.is_item_hovered() and not tiled and mode == "a"
    mouse = imgui.get_io().mouse_pos
    painting.hover = _noise_point(session, pos, side, mouse.x, mouse.y) if hovered else None
    if imgui.is_item_hovered() and not tiled and not splitting:
        io = imgui.get_io()
        u = (io.mouse_pos.x - pos.x) / side
        v = 1.0 - (io.mouse_pos.y - pos.y) / side
        window = state.shown_window
        if io.mouse_wheel:
            state.preview_window = zoom_window(window, 1.15**io.mouse_wheel, (u, v))
        if imgui.is_mouse_dragging(imgui.MouseButton_.left) and not brushing:
            x0, y0, x1, y1 = window
            dx = -io.mouse_delta.x / side * (x1 - x0)
            dy = io.mouse_delta.y / side * (y1 - y0)
            state.preview_window = (x0 + dx, y0 + dy, x1 + dx, y1 + dy)
    return edit


SPLIT_GRAB = 6.0
"""Pixels either side of the A | B split line where a press grabs it."""


def _label(draw: Any, pos: Any, text: str) -> None:
    from imgui_bundle import imgui

    from designer.gui.widgets import u32

    draw.add_rect_filled(
        imgui.ImVec2(pos.x + 4, pos.y + 4),
        imgui.ImVec2(pos.x + 10 + 7.5 * len(text), pos.y + 24),
        u32(0, 0, 0, 0.6),
    )
    draw.add_text(imgui.ImVec2(pos.x + 8, pos.y + 6), u32(1, 1, 1, 1), text)


def _split_line(session: Session, draw: Any, pos: Any, side: float) -> bool:
    """The A | B split line over the preview, which a left drag on it moves; returns whether
    the split is being dragged (then the drag does not pan)."""
    from imgui_bundle import imgui

    from designer.gui.widgets import u32

    compare = session.compare
    x = pos.x + compare.split * side
    io = imgui.get_io()
    near = abs(io.mouse_pos.x - x) <= SPLIT_GRAB and pos.y <= io.mouse_pos.y <= pos.y + side
    if imgui.is_item_hovered() and near and imgui.is_mouse_clicked(imgui.MouseButton_.left):
        compare.dragging_split = True
    if compare.dragging_split:
        if imgui.is_mouse_down(imgui.MouseButton_.left):
            compare.split = move_split(compare.split, io.mouse_delta.x, side)
        else:
            compare.dragging_split = False
    if near or compare.dragging_split:
        imgui.set_mouse_cursor(imgui.MouseCursor_.resize_ew)
    x = pos.x + compare.split * side
    draw.add_line(imgui.ImVec2(x, pos.y), imgui.ImVec2(x, pos.y + side), u32(1, 1, 1, 0.9), 2.0)
    _label(draw, pos, "A")
    _label(draw, imgui.ImVec2(pos.x + side - 60, pos.y), "B")
    session.probes.preview_split_x = x
    return compare.dragging_split


OVERLAY_CELLS = 16
"""Arrows (and tint cells) per side of the preview's field overlay."""


def _noise_point(
    session: Session, pos: Any, side: float, x: float, y: float
) -> tuple[float, float]:
    x0, y0, x1, y1 = session.state.shown_window
    u = (x - pos.x) / side
    v = 1.0 - (y - pos.y) / side
    return x0 + u * (x1 - x0), y0 + v * (y1 - y0)


def _paint(session: Session, pos: Any, side: float) -> Edit | None:
    """A left drag on the preview paints one stroke with the Variation panel's brush, live:
    each move stamps the map at once (the overlay shows it), the design follows at most every
    :data:`~designer.gui.variation.LIVE_INTERVAL` seconds and at the release, all of it one
    undo step (:class:`~designer.gui.variation.LivePaint`)."""
    from imgui_bundle import imgui

    from designer.gui.state import Edit
    from designer.gui.variation import begin_live_stroke, finish_live_stroke, live_stroke_spec
    from designer.gui.widgets import u32
    from designer.spec import SpecError

    painting = session.painting
    state = session.state
    io = imgui.get_io()
    down = imgui.is_mouse_down(imgui.MouseButton_.left)
    point = _noise_point(session, pos, side, io.mouse_pos.x, io.mouse_pos.y)
    if imgui.is_item_hovered() and imgui.is_mouse_clicked(imgui.MouseButton_.left):
        region = min(max(state.selection or 0, 0), len(state.spec.regions) - 1)
        painting.stroke = [point]
        try:
            painting.live = begin_live_stroke(
                state.spec, painting.scratch, painting.brush(), region, point
            )
        except (SpecError, ValueError) as error:
            painting.live, painting.stroke = None, []
            session.notify(f"refused: {error}", "refused")
    live = painting.live
    if live is not None and down and (painting.stroke[-1] != point):
        painting.stroke.append(point)
        live.stroke.add(point)
    x0, y0, x1, y1 = state.shown_window
    draw = imgui.get_window_draw_list()
    if len(painting.stroke) > 1:
        screen = [
            imgui.ImVec2(pos.x + (x - x0) / (x1 - x0) * side, pos.y + (y1 - y) / (y1 - y0) * side)
            for x, y in painting.stroke
        ]
        for a, b in itertools.pairwise(screen):
            draw.add_line(a, b, u32(1, 0.85, 0.2, 0.9), 2.0)
    if imgui.is_item_hovered():
        r = painting.radius / (x1 - x0) * side
        draw.add_circle(io.mouse_pos, r, u32(1, 1, 1, 0.7), 32, 1.0)
    if live is None:
        return None
    label = f"{live.stroke.brush.kind} stroke"
    try:
        if down:
            if not painting.throttle.go(True):
                return None
            spec = live_stroke_spec(live, painting.scratch)
        else:
            painting.live, painting.stroke = None, []
            spec = finish_live_stroke(live, painting.scratch)
    except SpecError as error:
        painting.live, painting.stroke = None, []
        session.notify(f"refused: {error}", "refused")
        return None
    return None if spec is None else Edit(spec, label, live.undo_key)


def _draw_overlay(session: Session, pos: Any, side: float) -> None:
    """Arrows along the rotation field and a tint where the selected region's mask is low."""
    import math

    from imgui_bundle import imgui

    from designer.gui.variation import live_overlay, overlay_samples
    from designer.gui.widgets import u32
    from designer.spec import SpecError

    state = session.state
    region = min(max(state.selection or 0, 0), len(state.spec.regions) - 1)
    try:
        overlay = overlay_samples(state.spec, state.shown_window, region, OVERLAY_CELLS)
    except SpecError:
        return  # the preview's own error line says what is wrong
    if session.painting.live is not None:  # the stroke so far, at once
        overlay = live_overlay(overlay, session.painting.live, region)
    draw = imgui.get_window_draw_list()
    cell = side / OVERLAY_CELLS
    if overlay.mask is not None:
        for row in range(OVERLAY_CELLS):
            for col in range(OVERLAY_CELLS):
                shade = 1.0 - float(overlay.mask[row, col])
                if shade > 0.01:
                    draw.add_rect_filled(
                        imgui.ImVec2(pos.x + col * cell, pos.y + row * cell),
                        imgui.ImVec2(pos.x + (col + 1) * cell, pos.y + (row + 1) * cell),
                        u32(0.2, 1.0, 0.35, 0.55 * shade),
                    )
    if overlay.angles is not None:
        half = 0.4 * cell
        for row in range(OVERLAY_CELLS):
            for col in range(OVERLAY_CELLS):
                angle = float(overlay.angles[row, col])
                cx = pos.x + (col + 0.5) * cell
                cy = pos.y + (row + 0.5) * cell
                dx, dy = half * math.cos(angle), -half * math.sin(angle)
                colour = u32(0.2, 0.9, 1.0, 0.9)
                draw.add_line(
                    imgui.ImVec2(cx - dx, cy - dy), imgui.ImVec2(cx + dx, cy + dy), colour, 1.5
                )
                draw.add_circle_filled(imgui.ImVec2(cx + dx, cy + dy), 2.0, colour)
