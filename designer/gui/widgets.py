"""Small helpers shared by the panels: colours, refused edits, widget gestures, error lines."""

from __future__ import annotations

from collections.abc import Callable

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


def try_edit(session: Session, make: Callable[[], NoiseSpec], label: str) -> Edit | None:
    """Run an edit; a refusal (SpecError) goes to the status line, not a crash."""
    try:
        return Edit(make(), label)
    except SpecError as error:
        session.state.status = f"refused: {refusal(error)}"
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
