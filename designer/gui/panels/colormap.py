"""The Colormap panel: gradient bar, named colormaps and editable stops."""

from __future__ import annotations

import itertools
from functools import partial

from designer.gui.session import Session
from designer.gui.state import Edit
from designer.gui.widgets import end_gesture, field_edit, number, show_field_errors, u32
from designer.spec import NAMED_COLORMAPS, NoiseSpec, replace


def gui_colormap(session: Session) -> Edit | None:
    """Colormap: gradient bar, named maps, stops with colour pickers."""
    from imgui_bundle import imgui

    state = session.state
    spec = state.spec
    stops = [(float(p), [float(c) for c in rgb]) for p, rgb in spec.colormap.resolved_stops()]
    draw = imgui.get_window_draw_list()
    pos = imgui.get_cursor_screen_pos()
    width = max(imgui.get_content_region_avail().x, 32.0)
    height = 18.0
    for (pa, ca), (pb, cb) in itertools.pairwise(stops):
        xa, xb = pos.x + pa * width, pos.x + pb * width
        if xb > xa:
            draw.add_rect_filled_multi_color(
                imgui.ImVec2(xa, pos.y),
                imgui.ImVec2(xb, pos.y + height),
                u32(*ca),
                u32(*cb),
                u32(*cb),
                u32(*ca),
            )
    if stops[0][0] > 0:
        draw.add_rect_filled(
            imgui.ImVec2(pos.x, pos.y),
            imgui.ImVec2(pos.x + stops[0][0] * width, pos.y + height),
            u32(*stops[0][1]),
        )
    if stops[-1][0] < 1:
        draw.add_rect_filled(
            imgui.ImVec2(pos.x + stops[-1][0] * width, pos.y),
            imgui.ImVec2(pos.x + width, pos.y + height),
            u32(*stops[-1][1]),
        )
    imgui.dummy(imgui.ImVec2(width, height))

    edit: Edit | None = None
    names = list(NAMED_COLORMAPS)
    current = spec.colormap.name
    preview = current if current is not None else "(custom stops)"
    if imgui.begin_combo("named", preview):
        for name in names:
            if imgui.selectable(name, name == current)[0]:
                edit = field_edit(
                    session,
                    "colormap",
                    partial(replace, state.spec, colormap={"name": name}),
                    f"colormap {name}",
                    False,
                )
        imgui.end_combo()

    def with_stops(new: list[tuple[float, list[float]]]) -> NoiseSpec:
        hexes = [
            [p, "#{:02x}{:02x}{:02x}".format(*(round(c * 255) for c in rgb))] for p, rgb in new
        ]
        return replace(state.spec, colormap={"stops": hexes})

    for i, (position, rgb) in enumerate(stops):
        imgui.push_id(i)
        imgui.set_next_item_width(70)
        changed, p = number(
            "colormap.position", imgui.drag_float, "##pos", position, 0.005, 0.0, 1.0, "%.3f"
        )
        active = imgui.is_item_active()
        if changed:
            new = list(stops)
            new[i] = (p, rgb)
            edit = (
                field_edit(
                    session, "colormap.stops", partial(with_stops, new), "colormap stop", active
                )
                or edit
            )
        end_gesture(session)
        imgui.same_line()
        changed, colour = imgui.color_edit3("##col", rgb, imgui.ColorEditFlags_.no_inputs)
        if changed:
            new = list(stops)
            new[i] = (position, [float(c) for c in colour])
            edit = (
                field_edit(
                    session,
                    "colormap.stops",
                    partial(with_stops, new),
                    "colormap colour",
                    imgui.is_item_active(),
                )
                or edit
            )
        imgui.same_line()
        if imgui.small_button("x") and len(stops) > 2:
            new = stops[:i] + stops[i + 1 :]
            edit = (
                field_edit(
                    session, "colormap.stops", partial(with_stops, new), "remove stop", False
                )
                or edit
            )
        imgui.pop_id()
    if imgui.button("Add stop"):
        widest = max(range(len(stops) - 1), key=lambda k: stops[k + 1][0] - stops[k][0])
        (pa, ca), (pb, cb) = stops[widest], stops[widest + 1]
        mid = (0.5 * (pa + pb), [0.5 * (a + b) for a, b in zip(ca, cb, strict=True)])
        new = [*stops[: widest + 1], mid, *stops[widest + 1 :]]
        edit = (
            field_edit(session, "colormap.stops", lambda: with_stops(new), "add stop", False)
            or edit
        )
    show_field_errors(state, "colormap")
    return edit
