"""Small helpers shared by the panels: colours, refused edits, widget gestures, error lines."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from designer.gui.fields import FIELDS, tooltip
from designer.gui.messages import refusal
from designer.gui.session import Session
from designer.gui.state import AppState, Edit
from designer.spec import NoiseSpec, SpecError

REGION_COLOURS = [  # RGB, one per region number (cycling)
    (0.30, 0.75, 1.00),
    (1.00, 0.60, 0.20),
    (0.45, 0.95, 0.45),
    (0.95, 0.40, 0.75),
    (0.95, 0.90, 0.30),
    (0.60, 0.55, 1.00),
]


def u32(r: float, g: float, b: float, a: float = 1.0) -> int:
    """An RGBA colour (floats in [0, 1]) as imgui's packed 32-bit colour."""
    from imgui_bundle import imgui

    return int(imgui.color_convert_float4_to_u32(imgui.ImVec4(r, g, b, a)))


def same_line_if_fits(label: str, checkbox: bool = False) -> None:
    """Keep the next toolbar item on this line when it fits the window, else let it wrap.

    A docked panel narrower than its toolbar would otherwise clip the last items (and a
    scripted click on them scrolls the panel sideways, off its image).

    Parameters
    ----------
    label : str
        The next item's label (a small button's, or a checkbox's with ``checkbox``).
    checkbox : bool
        The next item is a checkbox (its box and the inner spacing before the label).
    """
    from imgui_bundle import imgui

    style = imgui.get_style()
    text = imgui.calc_text_size(label.split("##")[0]).x
    if checkbox:
        width = imgui.get_frame_height() + style.item_inner_spacing.x + text
    else:
        width = text + 2 * style.frame_padding.x
    right_edge = imgui.get_window_pos().x + imgui.get_window_width() - style.window_padding.x
    if imgui.get_item_rect_max().x + style.item_spacing.x + width <= right_edge:
        imgui.same_line()


def number(key: str, widget: Callable[..., Any], *args: Any) -> Any:
    """Draw the numeric imgui widget ``widget(*args)`` with the tooltip of field ``key``.

    Every number field of the GUI is drawn through here, so that each has its unit on hover
    (:data:`designer.gui.fields.FIELDS`; ``tests/gui/test_fields.py`` checks that no numeric
    widget bypasses it). The widget stays the last item (``is_item_active`` and the like still
    refer to it).

    Parameters
    ----------
    key : str
        The field's key in :data:`~designer.gui.fields.FIELDS`.
    widget : callable
        ``imgui.drag_float``, ``imgui.slider_int``, ... (a seed's ``imgui.input_text``).
    *args
        Its arguments.

    Returns
    -------
    object
        What the widget returns (``(changed, value)``).

    Raises
    ------
    KeyError
        For a key the table does not have (before anything is drawn).
    """
    from imgui_bundle import imgui

    if key not in FIELDS:  # fails at once, not only when hovered
        raise KeyError(f"no field {key!r} in designer.gui.fields.FIELDS")
    result = widget(*args)
    if imgui.is_item_hovered(imgui.HoveredFlags_.allow_when_disabled):
        imgui.set_tooltip(tooltip(key))
    return result


def try_edit(session: Session, make: Callable[[], NoiseSpec], label: str) -> Edit | None:
    """Run an edit; a refusal (SpecError) goes to the status line, not a crash."""
    try:
        return Edit(make(), label)
    except SpecError as error:
        session.notify(f"refused: {refusal(error)}", "refused")
        return None


def field_edit(
    session: Session, key: str, make: Callable[[], NoiseSpec], label: str, active: bool
) -> Edit | None:
    """An edit from a widget: refused values record the reason under ``key``.

    The reason is worded as the panels name things (:func:`designer.gui.messages.refusal`) and
    shown under the panel by :func:`show_field_errors`; the widget keeps the valid value.
    """
    state = session.state
    try:
        spec = make()
    except SpecError as error:
        state.field_errors[key] = refusal(error)
        return None
    state.field_errors.pop(key, None)
    return Edit(spec, label, key if active else None)


def end_gesture(session: Session) -> None:
    """End the undo step of the last widget when it was released (one drag, one step)."""
    from imgui_bundle import imgui

    if imgui.is_item_deactivated():
        session.state.history.seal()


def show_field_errors(state: AppState, prefix: str) -> None:
    """Show, in red, the refusal reasons of the fields whose key starts with ``prefix``."""
    from imgui_bundle import imgui

    for key, message in list(state.field_errors.items()):
        if key.startswith(prefix):
            imgui.text_colored(imgui.ImVec4(1.0, 0.45, 0.4, 1.0), f"refused: {message}")
