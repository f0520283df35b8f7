"""The Variation panel: procedural fields of the design and the brushes that paint maps.

Three fields, each *none* or a procedural kind (constant, linear, radial, vortex for rotation)
with its numbers, or a painted / file map: the rotation, the frequency scale, and the selected
region's mask. Below them the brushes that a left drag on the preview paints with (*Comb*: the
rotation follows the stroke; *Mask*: paint or erase the selected region's mask; *Scale*), each
stroke one undo step, and the overlay toggle. The logic is :mod:`designer.gui.variation` and
:mod:`designer.gui.brushes`.
"""

from __future__ import annotations

from typing import Any

from designer.gui.session import Session
from designer.gui.state import Edit
from designer.gui.variation import (
    FIELD_CHOICES,
    procedural_field,
    set_region_mask,
    set_variation_field,
)
from designer.gui.widgets import end_gesture, field_edit, number, show_field_errors
from designer.spec import NoiseSpec

_TOOLS = (("Pan", None), ("Comb", "comb"), ("Mask", "mask"), ("Scale", "scale"))


def _apply(spec: NoiseSpec, role: str, region: int, value: Any) -> NoiseSpec:
    if role == "mask":
        return set_region_mask(spec, region, value)
    return set_variation_field(spec, role, value)


def _field_row(session: Session, role: str, title: str, current: Any, region: int) -> Edit | None:
    """One field: its kind (combo) and its numbers."""
    from imgui_bundle import imgui

    spec = session.state.spec
    key = f"variation.{role}"
    where = f"regions[{region}].mask" if role == "mask" else key
    kinds = list(FIELD_CHOICES[role])
    kind = "none" if current is None else current.kind
    if kind == "image":
        kinds.append("image")
    imgui.push_id(role)
    imgui.text(title)
    imgui.same_line()
    imgui.set_next_item_width(110)
    edit: Edit | None = None
    changed, chosen = imgui.combo("##kind", kinds.index(kind), kinds)
    if changed and kinds[chosen] != kind and kinds[chosen] != "image":
        value = procedural_field(kinds[chosen], role, tuple(spec.view.window)[:4])  # type: ignore[arg-type]
        edit = field_edit(
            session,
            where,
            lambda: _apply(spec, role, region, value),
            f"{title.lower()} {kinds[chosen]}",
            False,
        )
    if current is not None and kind != "image":
        data = current.model_dump(mode="json")
        new = _numbers(session, role, kind, data)
        if new is not None:
            new_data, active = new
            edit = (
                field_edit(
                    session,
                    where,
                    lambda: _apply(spec, role, region, new_data),
                    f"{title.lower()} field",
                    active,
                )
                or edit
            )
    elif kind == "image":
        imgui.same_line()
        imgui.text_disabled(str(current.image).rsplit("/", 1)[-1])
    imgui.pop_id()
    return edit


def _numbers(
    session: Session, role: str, kind: str, data: dict[str, Any]
) -> tuple[dict[str, Any], bool] | None:
    """The numbers of a procedural field; the changed field and whether a drag goes on."""
    from imgui_bundle import imgui

    value_key = role
    speed = 0.5 if role == "rotation" else 0.01
    changed_data: dict[str, Any] | None = None
    active = False

    def scalar(key: str, label: str, value: float, step: float) -> float | None:
        nonlocal active
        imgui.set_next_item_width(80)
        changed, new = number(
            f"variation.{key}", imgui.drag_float, label, float(value), step, 0, 0, "%.4g"
        )
        active = active or imgui.is_item_active()
        end_gesture(session)
        return new if changed else None

    if kind == "constant":
        new = scalar(value_key, "value", data["constant"], speed)
        if new is not None:
            changed_data = {"constant": new}
    else:
        body = dict(data[kind])
        points = [name for name in ("from", "to", "center") if name in body]
        for name in points:
            point = list(body[name])
            for axis, label in enumerate(("x", "y")):
                if axis:
                    imgui.same_line()
                new = scalar("point", f"{name} {label}##{name}{axis}", point[axis], 0.01)
                if new is not None:
                    point[axis] = new
                    body[name] = point
                    changed_data = {kind: body}
        if "radius" in body:
            new = scalar("radius", "radius", body["radius"], 0.01)
            if new is not None:
                body["radius"] = new
                changed_data = {kind: body}
        if "values" in body:
            values = list(body["values"])
            for slot, label in enumerate(("v0", "v1")):
                if slot:
                    imgui.same_line()
                new = scalar(value_key, label, values[slot], speed)
                if new is not None:
                    values[slot] = new
                    body["values"] = values
                    changed_data = {kind: body}
    if changed_data is None:
        return None
    return changed_data, active


def gui_variation(session: Session) -> Edit | None:
    """The fields (rotation, frequency scale, the selected region's mask) and the brushes."""
    from imgui_bundle import imgui

    state = session.state
    spec = state.spec
    painting = session.painting
    edit: Edit | None = None
    if spec.dimension != "2d":
        imgui.text_wrapped("Variation needs a 2D design (version 4 allows it in 2D only).")
        return None
    variation = spec.variation
    region = min(max(state.selection or 0, 0), len(spec.regions) - 1)
    rows = (
        ("rotation", "Rotation", None if variation is None else variation.rotation),
        (
            "frequency_scale",
            "Scale",
            None if variation is None else variation.frequency_scale,
        ),
        ("mask", f"Mask of region {region + 1}", spec.regions[region].mask),
    )
    for role, title, current in rows:
        edit = _field_row(session, role, title, current, region) or edit
    show_field_errors(state, "variation")
    show_field_errors(state, "regions[")
    imgui.separator()
    imgui.text("Brush (left drag on the preview)")
    for index, (label, tool) in enumerate(_TOOLS):
        if index:
            imgui.same_line()
        if imgui.radio_button(label, painting.tool == tool):
            painting.tool = tool
            painting.stroke.clear()
    imgui.set_next_item_width(90)
    _, radius = number(
        "brush.radius", imgui.drag_float, "radius", painting.radius, 0.002, 1e-4, 1e4, "%.3g"
    )
    painting.radius = max(1e-4, radius)
    imgui.same_line()
    imgui.set_next_item_width(90)
    _, hardness = number(
        "brush.hardness", imgui.slider_float, "hardness", painting.hardness, 0.0, 1.0
    )
    painting.hardness = min(1.0, max(0.0, hardness))
    imgui.set_next_item_width(90)
    _, strength = number(
        "brush.strength", imgui.slider_float, "strength", painting.strength, 0.01, 1.0
    )
    painting.strength = min(1.0, max(0.01, strength))
    imgui.same_line()
    if painting.tool == "mask":
        _, painting.erase = imgui.checkbox("erase", painting.erase)
    elif painting.tool == "scale":
        imgui.set_next_item_width(90)
        _, factor = number(
            "brush.factor", imgui.drag_float, "scale", painting.factor, 0.01, 0.01, 100.0, "%.3g"
        )
        painting.factor = max(0.01, factor)
    _, painting.overlay = imgui.checkbox("Overlay on the preview", painting.overlay)
    return edit
