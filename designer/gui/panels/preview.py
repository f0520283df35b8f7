"""The Preview panel: the rendered noise; wheel zooms and left drag pans its window."""

from __future__ import annotations

from designer.gui.actions import open_material_panel
from designer.gui.preview import tile_rects, zoom_window
from designer.gui.session import Session
from designer.gui.state import Edit
from designer.gui.widgets import field_edit
from designer.spec import replace, spec_to_dict


def gui_preview(session: Session) -> Edit | None:
    """The rendered noise (colormapped); wheel zooms and left drag pans its window.

    *Tile* shows 2 x 2 copies of the spec's window (the texture a bake writes), so that a seam
    shows where the noise is not periodic over it; panning and zooming are off meanwhile.
    Returns the edit of *Use as spec window* (the shown window into ``view.window``), else None.
    """
    from imgui_bundle import imgui

    state = session.state
    shown = session.scheduler.current_shown
    size_text = f"{shown.size}^2" if shown is not None else "-"
    final = "final" if session.scheduler.is_final else "draft"
    backend = "GPU" if session.gl.gpu is not None else "CPU"
    imgui.text(f"{backend} {size_text} ({final}) {session.preview_seconds * 1000:.0f} ms")
    imgui.same_line()
    if imgui.small_button("Reset view"):
        state.preview_window = None
    imgui.same_line()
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
    imgui.same_line()
    if imgui.small_button("Material..."):
        open_material_panel()
    imgui.same_line()
    flags = state.flags
    changed, flags.tile_preview = imgui.checkbox("Tile", flags.tile_preview)
    if changed and flags.tile_preview:
        state.preview_window = None  # one period: the spec's window
    if imgui.is_item_hovered():
        periodic = "periodic: no seam expected" if state.spec.view.periodic else "not periodic"
        imgui.set_tooltip(f"2 x 2 copies of view.window ({periodic})")
    imgui.same_line()
    _, flags.antialias = imgui.checkbox("Anti-alias", flags.antialias)
    if imgui.is_item_hovered():
        now = "filtered now" if session.preview_filter is not None else "not needed now"
        imgui.set_tooltip(
            "Filter the kernels analytically (Gaussian of half a pixel) when the view would "
            f"alias: zoomed out, fine noise fades to grey instead of moire ({now})"
        )
    if session.preview_error:
        imgui.text_colored(imgui.ImVec4(1, 0.45, 0.4, 1), session.preview_error)
    avail = imgui.get_content_region_avail()
    side = max(32.0, min(avail.x, avail.y))
    pos = imgui.get_cursor_screen_pos()
    session.preview_rect = (pos.x, pos.y, side, side)
    ref = session.gl.ref("preview")
    tiled = flags.tile_preview
    session.preview_tiles = tile_rects(pos.x, pos.y, side, 2) if ref is not None and tiled else []
    if session.preview_tiles:
        # Four copies, each the whole texture: independent of the texture's wrap mode.
        imgui.dummy(imgui.ImVec2(side, side))
        draw = imgui.get_window_draw_list()
        for x0, y0, x1, y1 in session.preview_tiles:
            draw.add_image(ref, imgui.ImVec2(x0, y0), imgui.ImVec2(x1, y1))
    elif ref is not None:
        imgui.image(ref, imgui.ImVec2(side, side))
    else:
        imgui.dummy(imgui.ImVec2(side, side))
    if imgui.is_item_hovered() and not tiled:
        io = imgui.get_io()
        u = (io.mouse_pos.x - pos.x) / side
        v = 1.0 - (io.mouse_pos.y - pos.y) / side
        window = state.shown_window
        if io.mouse_wheel:
            state.preview_window = zoom_window(window, 1.15**io.mouse_wheel, (u, v))
        if imgui.is_mouse_dragging(imgui.MouseButton_.left):
            x0, y0, x1, y1 = window
            dx = -io.mouse_delta.x / side * (x1 - x0)
            dy = io.mouse_delta.y / side * (y1 - y0)
            state.preview_window = (x0 + dx, y0 + dy, x1 + dx, y1 + dy)
    return edit
