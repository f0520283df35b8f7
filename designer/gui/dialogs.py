"""The modal popups: the file path prompt, the error message and the recovery offer."""

from __future__ import annotations

import os
import time

from designer.gui import files
from designer.gui.actions import (
    export_image,
    export_shader,
    export_texture_set,
    import_image,
    open_file,
    save_file,
)
from designer.gui.session import Session
from designer.gui.state import Edit
from designer.gui.widgets import number

_DIALOG_TITLES = {
    "open": "Open spec",
    "save_as": "Save spec as",
    "export_json": "Export JSON",
    "export_image": "Export image",
    "export_shader": "Export shader",
    "export_texture_set": "Export texture set (directory)",
    "import_image": "Import from image: fit a design to an exemplar (PNG, JPEG, TIFF, EXR, ...)",
}

TEXTURE_SIZES = (256, 512, 1024, 2048, 4096)
"""Texture sides offered by Export Texture Set, pixels."""


def _export_options(session: Session) -> None:
    """The target of Export Shader (the file name follows it), the size of Export Texture Set."""
    from imgui_bundle import imgui

    from designer.export import TARGETS, default_filename

    dialog = session.dialog
    if dialog.mode == "export_shader":
        names = [target.name for target in TARGETS]
        index = names.index(dialog.target) if dialog.target in names else 0
        changed, index = imgui.combo("target", index, [t.label for t in TARGETS])
        if changed:
            old = default_filename(session.state.spec, dialog.target)
            dialog.target = names[index]
            if dialog.text.strip() in ("", old):  # the user's own name is kept
                dialog.text = default_filename(session.state.spec, dialog.target)
    elif dialog.mode == "export_texture_set":
        labels = [f"{side} x {side}" for side in TEXTURE_SIZES]
        index = TEXTURE_SIZES.index(dialog.size) if dialog.size in TEXTURE_SIZES else 2
        changed, index = imgui.combo("size", index, labels)
        if changed:
            dialog.size = TEXTURE_SIZES[index]
        imgui.text_disabled(
            "height EXR, albedo / normal / roughness / metalness PNG, glTF; tileable"
        )
    elif dialog.mode == "import_image":
        imgui.set_next_item_width(200)
        _, dialog.regions = number(
            "import.regions", imgui.slider_int, "most regions", dialog.regions, 1, 16
        )
        imgui.text_disabled(
            "replaces the regions, bandwidth and colormap (one undo step); the fit runs in "
            "the background"
        )


def gui_popups(session: Session) -> None:
    """The modal popups: path prompt, error, recovery offer."""
    from imgui_bundle import imgui

    state = session.state
    dialog = session.dialog
    if dialog.open_requested:
        dialog.open_requested = False
        imgui.open_popup("File path")
    if imgui.begin_popup_modal("File path", None, imgui.WindowFlags_.always_auto_resize)[0]:
        imgui.text(_DIALOG_TITLES.get(dialog.mode, dialog.mode))
        if dialog.mode == "open" and state.dirty:
            imgui.text_colored(
                imgui.ImVec4(1, 0.75, 0.4, 1), "The current design has unsaved changes."
            )
        _export_options(session)
        imgui.set_next_item_width(520)
        if imgui.is_window_appearing():
            imgui.set_keyboard_focus_here()
        entered, dialog.text = imgui.input_text(
            "##path", dialog.text, imgui.InputTextFlags_.enter_returns_true
        )
        ok = imgui.button("OK") or entered
        imgui.same_line()
        if imgui.button("Cancel"):
            imgui.close_current_popup()
        elif ok and dialog.text.strip():
            imgui.close_current_popup()
            path = os.path.expanduser(dialog.text.strip())
            if dialog.mode == "open":
                open_file(session, path)
            elif dialog.mode == "save_as":
                save_file(session, path)
            elif dialog.mode == "export_json":
                save_file(session, path, export=True)
            elif dialog.mode == "export_image":
                export_image(session, path)
            elif dialog.mode == "export_shader":
                export_shader(session, path, dialog.target)
            elif dialog.mode == "export_texture_set":
                export_texture_set(session, path, dialog.size)
            elif dialog.mode == "import_image":
                import_image(session, path, dialog.regions)
        imgui.end_popup()

    if session.error_open_requested:
        session.error_open_requested = False
        imgui.open_popup("Error")
    if imgui.begin_popup_modal("Error", None, imgui.WindowFlags_.always_auto_resize)[0]:
        imgui.text_colored(imgui.ImVec4(1, 0.5, 0.45, 1), state.error or "")
        imgui.text("The current design is unchanged.")
        if imgui.button("OK"):
            state.error = None
            imgui.close_current_popup()
        imgui.end_popup()

    offer = state.recovery_offer
    if offer is not None and not imgui.is_popup_open("Restore unsaved design?"):
        imgui.open_popup("Restore unsaved design?")
    if imgui.begin_popup_modal(
        "Restore unsaved design?", None, imgui.WindowFlags_.always_auto_resize
    )[0]:
        when = time.strftime("%Y-%m-%d %H:%M:%S", time.localtime(offer.written_at)) if offer else ""
        imgui.text(f"An unsaved design '{offer.spec.name if offer else ''}' from {when} was found.")
        if imgui.button("Restore"):
            session.apply(Edit(offer.spec, "restore unsaved design"))
            state.recovery_offer = None
            state.fit_canvas = True
            imgui.close_current_popup()
        imgui.same_line()
        if imgui.button("Discard"):
            files.clear_recovery()
            state.recovery_offer = None
            imgui.close_current_popup()
        imgui.end_popup()
