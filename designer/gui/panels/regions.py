"""The Regions panel: one table row per region, every number editable."""

from __future__ import annotations

from functools import partial

from designer.gui.actions import remove_region_edit
from designer.gui.canvas import Sector
from designer.gui.messages import refusal
from designer.gui.session import Session
from designer.gui.state import (
    Edit,
    duplicate_region,
    move_region,
    remap_after_move,
    set_region_enabled,
    set_region_field,
)
from designer.gui.widgets import end_gesture, field_edit, number, show_field_errors, try_edit
from designer.spec import SpecError


def gui_regions(session: Session) -> Edit | None:
    """The region list: numbers, enable, reorder, duplicate, remove, add."""
    from imgui_bundle import imgui

    state = session.state
    spec = state.spec
    edit: Edit | None = None
    solid = spec.dimension != "2d"
    columns = 10 if solid else 9
    table_flags = imgui.TableFlags_.borders_inner_h | imgui.TableFlags_.row_bg
    if imgui.begin_table("regions", columns, table_flags):
        for name, width in (
            [
                ("#", 22),
                ("on", 24),
                ("F min", 0),
                ("F max", 0),
                ("theta min", 0),
                ("theta max", 0),
                ("weight", 0),
            ]
            + ([("elevation", 0)] if solid else [])
            + [("", 150)]
        ):
            if width:
                imgui.table_setup_column(name, imgui.TableColumnFlags_.width_fixed, width)
            else:
                imgui.table_setup_column(name, imgui.TableColumnFlags_.width_stretch)
        imgui.table_headers_row()
        for i, region in enumerate(spec.regions):
            imgui.push_id(i)
            imgui.table_next_row()
            imgui.table_next_column()
            if imgui.selectable(str(i + 1), state.selection == i)[0]:
                state.selection = i
            imgui.table_next_column()
            changed, on = imgui.checkbox("##on", region.weight > 0)
            if changed:
                try:
                    new = set_region_enabled(state, i, on)
                except SpecError as error:
                    state.field_errors["regions"] = refusal(error)
                else:
                    state.field_errors.pop("regions", None)
                    if new is not None:
                        edit = Edit(new, f"{'enable' if on else 'disable'} region {i + 1}")
            pairs = [
                ("fmin", "frequency", 0, region.frequency, 0.1),
                ("fmax", "frequency", 1, region.frequency, 0.1),
                ("tmin", "orientation", 0, region.orientation, 0.5),
                ("tmax", "orientation", 1, region.orientation, 0.5),
            ]
            for wid, name, slot, pair, speed in pairs:
                imgui.table_next_column()
                imgui.set_next_item_width(-1)
                changed, value = number(
                    f"regions.{name}",
                    imgui.drag_float,
                    f"##{wid}{i}",
                    float(pair[slot]),
                    speed,
                    0,
                    0,
                    "%.4g",
                )
                session.probes.widget_ids[f"{wid}{i}"] = imgui.get_item_id()
                active = imgui.is_item_active()
                if changed:
                    new_pair = [float(pair[0]), float(pair[1])]
                    new_pair[slot] = value
                    edit = (
                        field_edit(
                            session,
                            f"regions[{i}].{name}",
                            partial(set_region_field, state.spec, i, name, new_pair),
                            f"region {i + 1} {name}",
                            active,
                        )
                        or edit
                    )
                end_gesture(session)
            imgui.table_next_column()
            imgui.set_next_item_width(-1)
            changed, weight = number(
                "regions.weight",
                imgui.drag_float,
                f"##w{i}",
                float(region.weight),
                0.01,
                0,
                0,
                "%.3g",
            )
            active = imgui.is_item_active()
            if changed:
                edit = (
                    field_edit(
                        session,
                        f"regions[{i}].weight",
                        partial(set_region_field, state.spec, i, "weight", weight),
                        f"region {i + 1} weight",
                        active,
                    )
                    or edit
                )
            end_gesture(session)
            if solid:
                imgui.table_next_column()
                imgui.set_next_item_width(-1)
                changed, values = number(
                    "regions.elevation",
                    imgui.drag_float2,
                    f"##el{i}",
                    [float(v) for v in region.elevation],
                    0.5,
                    -90,
                    90,
                    "%.3g",
                )
                active = imgui.is_item_active()
                if changed:
                    edit = (
                        field_edit(
                            session,
                            f"regions[{i}].elevation",
                            partial(set_region_field, state.spec, i, "elevation", list(values)),
                            f"region {i + 1} elevation",
                            active,
                        )
                        or edit
                    )
                end_gesture(session)
            imgui.table_next_column()
            if imgui.small_button("up") and i > 0:
                edit = try_edit(session, partial(move_region, state.spec, i, -1), "reorder")
                if edit is not None:
                    remap_after_move(state, i, i - 1)
            imgui.same_line()
            if imgui.small_button("down") and i < len(spec.regions) - 1:
                edit = try_edit(session, partial(move_region, state.spec, i, 1), "reorder")
                if edit is not None:
                    remap_after_move(state, i, i + 1)
            imgui.same_line()
            if imgui.small_button("dup"):
                edit = try_edit(session, partial(duplicate_region, state.spec, i), "duplicate")
            imgui.same_line()
            if imgui.small_button("del"):
                edit = remove_region_edit(session, i) or edit
            imgui.pop_id()
        imgui.end_table()
    if imgui.button("Add region"):
        from designer.gui.state import add_region

        f_hi = max(r.frequency[1] for r in spec.regions)
        edit = try_edit(
            session,
            lambda: add_region(state.spec, Sector((f_hi * 0.5, f_hi * 0.75), (0.0, 45.0))),
            "add region",
        )
    show_field_errors(state, "regions")
    return edit
