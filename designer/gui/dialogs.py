"""The modal popups: the file browser of every file action, the error message and the
recovery offer. The browser's logic (listing, filters, keys, overwrite) is
:mod:`designer.gui.browser`; this draws it."""

from __future__ import annotations

import os
import time
from pathlib import Path

from designer.gui import files
from designer.gui.actions import answer_quit
from designer.gui.browser import (
    ALL_FILES,
    SORT_KEYS,
    Browser,
    Entry,
    Outcome,
    remember_folder,
    start_folder,
)
from designer.gui.file_actions import FileAction, file_action, run_action
from designer.gui.keys import action_pressed
from designer.gui.session import Session
from designer.gui.state import Edit

SYSTEM_DIALOGS_ENV = "GABOR_DESIGNER_SYSTEM_DIALOGS"
"""Set to 1 to offer the desktop's own file dialog (imgui-bundle's portable-file-dialogs, which
needs zenity, kdialog, matedialog or qarma on Linux) beside the in-app browser."""

_OK = (0.45, 0.85, 0.45, 1.0)
_WARN = (1.0, 0.75, 0.4, 1.0)


def _initial_name(session: Session, row: FileAction | None, text: str) -> str:
    """The name field at the start: the file name of the prompt's text for an action that
    writes (else empty), or the row's default name."""
    if row is None or not row.file_filter(session.dialog.target).save:
        return ""
    name = os.path.basename(text.rstrip("/")) if text else ""
    if not name:
        name = os.path.basename(row.default_name(session).rstrip("/"))
    return name


def start_browser(session: Session) -> Browser:
    """The browser of the prompt just requested (``session.dialog``): it lists the files of the
    action's row (:data:`~designer.gui.file_actions.FILE_ACTIONS`) and opens in the action's
    last folder, else the folder of the prompt's path (or of the design's file)."""
    dialog = session.dialog
    row = file_action(dialog.mode)
    file_types = row.file_filter if row is not None else None
    text = os.path.expanduser(dialog.text.strip())
    if dialog.mode == "open" and os.path.isfile(text):  # File > Recent with unsaved changes
        return Browser("open", Path(text).parent, os.path.basename(text), file_types=file_types)
    hint = text if os.path.isabs(text) else session.state.path
    folder = start_folder(dialog.mode, hint)
    name = _initial_name(session, row, text)
    return Browser(dialog.mode, folder, name, dialog.target, file_types=file_types)


def _run_action(session: Session, path: Path) -> None:
    """Remember the folder and do the prompt's action on ``path``."""
    mode = session.dialog.mode
    remember_folder(mode, path.parent)
    run_action(session, mode, str(path))


def _size_text(entry: Entry) -> str:
    if entry.is_dir:
        return ""
    size = float(entry.size)
    for unit in ("B", "KiB", "MiB", "GiB"):
        if size < 1024 or unit == "GiB":
            return f"{size:.0f} {unit}" if unit == "B" else f"{size:.1f} {unit}"
        size /= 1024
    return ""


def _browser_list(session: Session, browser: Browser) -> Outcome:
    """The folder's list (a click selects, a double click opens / chooses)."""
    from imgui_bundle import imgui

    outcome = Outcome("none")
    imgui.begin_child("##entries", imgui.ImVec2(640, 280), imgui.ChildFlags_.borders)
    session.browser.rows = []
    if not browser.entries:
        imgui.text_disabled("(no folders or files of this type here)")
    for index, entry in enumerate(browser.entries):
        label = f"[{entry.name}]" if entry.is_dir else entry.name
        greyed = not entry.is_dir and browser.file_filter.directories
        if greyed:
            imgui.begin_disabled()
        clicked, _ = imgui.selectable(
            f"{label}##row{index}",
            browser.selected == index,
            imgui.SelectableFlags_.allow_double_click,
            imgui.ImVec2(400, 0),
        )
        session.browser.rows.append(imgui.get_item_id())
        if browser.selected == index and session.browser.scroll:
            imgui.set_scroll_here_y()
        hovered = imgui.is_item_hovered(imgui.HoveredFlags_.allow_when_blocked_by_active_item)
        if hovered and imgui.is_mouse_double_clicked(0):  # the name field may be active
            outcome = browser.activate(index)
            session.browser.refocus = True
        elif clicked:
            browser.select(index)
            session.browser.refocus = True
        imgui.same_line(420)
        imgui.text_disabled(_size_text(entry))
        imgui.same_line(510)
        imgui.text_disabled(time.strftime("%Y-%m-%d %H:%M", time.localtime(entry.modified)))
        if greyed:
            imgui.end_disabled()
    session.browser.scroll = False
    imgui.end_child()
    return outcome


def _browser_keys(session: Session, browser: Browser, name_before: str) -> Outcome:
    """Up / Down / Backspace (Enter in the name field is handled by the field itself)."""
    from imgui_bundle import imgui

    if not imgui.is_window_focused(imgui.FocusedFlags_.root_and_child_windows):
        return Outcome("none")
    up, down = action_pressed("browser_up", repeat=True), action_pressed("browser_down", True)
    for pressed, name in ((up, "up"), (down, "down")):
        if pressed:
            browser.key(name)  # type: ignore[arg-type]
            session.browser.refocus = session.browser.scroll = True
    if action_pressed("browser_parent") and not name_before:
        session.browser.refocus = True
        return browser.key("backspace")
    return Outcome("none")


def _system_dialog(session: Session, browser: Browser) -> Outcome:
    """The desktop's dialog (opt-in, :data:`SYSTEM_DIALOGS_ENV`): started by a button, polled."""
    import shutil

    from imgui_bundle import imgui
    from imgui_bundle import portable_file_dialogs as pfd

    if os.environ.get(SYSTEM_DIALOGS_ENV) != "1" or not any(
        shutil.which(tool) for tool in ("zenity", "kdialog", "matedialog", "qarma")
    ):
        return Outcome("none")
    pending = session.browser.system_dialog
    if pending is None:
        imgui.same_line()
        if imgui.button("System dialog..."):
            shown = browser.file_filter
            filters = [shown.label, " ".join(f"*{e}" for e in shown.extensions) or "*"]
            start = str(browser.folder / browser.name)
            if shown.directories:
                session.browser.system_dialog = pfd.select_folder(
                    "Gabor Designer", str(browser.folder)
                )
            elif shown.save:
                session.browser.system_dialog = pfd.save_file("Gabor Designer", start, filters)
            else:
                session.browser.system_dialog = pfd.open_file("Gabor Designer", start, filters)
        return Outcome("none")
    imgui.same_line()
    imgui.text_disabled("(waiting for the system dialog)")
    if not pending.ready(0):
        return Outcome("none")
    session.browser.system_dialog = None
    result = pending.result()
    chosen = result[0] if isinstance(result, list) and result else result
    if not chosen or not isinstance(chosen, str):
        return Outcome("none")
    return Outcome("accept", Path(chosen))  # the system dialog asked about overwriting


def _gui_browser(session: Session) -> None:
    """The body of the "File path" popup: the file browser of the prompt's action."""
    from imgui_bundle import imgui

    dialog = session.dialog
    browser = dialog.browser
    if browser is None:
        return
    browser.target = dialog.target
    if imgui.button("Up"):
        browser.up()
    imgui.same_line()
    imgui.set_next_item_width(480)
    changed, folder_text = imgui.input_text(
        "folder", str(browser.folder), imgui.InputTextFlags_.enter_returns_true
    )
    if changed and os.path.isdir(os.path.expanduser(folder_text)):
        browser.navigate(folder_text)
    own = browser.file_filter
    imgui.set_next_item_width(300)
    changed, index = imgui.combo("type", int(browser.show_all), [own.label, ALL_FILES.label])
    if changed:
        browser.show_all = index == 1
        browser.refresh()
    imgui.same_line()
    imgui.set_next_item_width(110)
    changed, index = imgui.combo("sort", SORT_KEYS.index(browser.sort), list(SORT_KEYS))
    if changed:
        browser.sort = SORT_KEYS[index]
        browser.refresh()
    imgui.same_line()
    changed, browser.descending = imgui.checkbox("descending", browser.descending)
    if changed:
        browser.refresh()
    outcome = _browser_list(session, browser)
    if browser.pending is not None:
        imgui.text_colored(imgui.ImVec4(*_WARN), f"{browser.pending} exists. Replace it?")
        if imgui.button("Replace"):
            outcome = browser.confirm(True)
        imgui.same_line()
        if imgui.button("Keep"):
            session.notify(f"not replaced: {browser.pending} is kept")
            outcome = browser.confirm(False)
            session.browser.refocus = True
    else:
        name_before = browser.name
        label = "folder name" if own.directories else "file name"
        imgui.set_next_item_width(520)
        if imgui.is_window_appearing() or session.browser.refocus:
            if session.browser.refocus:
                imgui.internal.clear_active_id()  # reload the field from browser.name
            imgui.set_keyboard_focus_here()
            session.browser.refocus = False
        entered, text = imgui.input_text(
            "##path", browser.name, imgui.InputTextFlags_.enter_returns_true
        )
        imgui.same_line()
        imgui.text(label)
        if text != browser.name:
            browser.type_name(text)
            dialog.text = text
        enter = entered or (
            not imgui.is_item_active()
            and imgui.is_window_focused(imgui.FocusedFlags_.root_and_child_windows)
            and action_pressed("browser_enter", repeat=True)
        )
        if enter:
            outcome = browser.enter()
        elif outcome.kind == "none":
            outcome = _browser_keys(session, browser, name_before)
        ok = imgui.button("Use this folder" if own.directories else "OK")
        if ok:
            outcome = browser.enter()
        imgui.same_line()
        if imgui.button("Cancel"):
            dialog.browser = None
            imgui.close_current_popup()
            return
        outcome = _system_dialog(session, browser) if outcome.kind == "none" else outcome
    if outcome.kind == "navigated":
        session.browser.refocus = True
    elif outcome.kind == "confirm":
        session.notify(f"{outcome.path} exists: replace it? (Replace / Keep)")
    elif outcome.kind == "accept" and outcome.path is not None:
        dialog.browser = None
        imgui.close_current_popup()
        _run_action(session, outcome.path)


def _opaque_body() -> None:
    """Fill the current popup's body with an opaque background: the theme's popup background
    lets the panels show through, which makes the browser's list hard to read."""
    from imgui_bundle import imgui

    colour = imgui.get_style_color_vec4(imgui.Col_.popup_bg)
    pos, size = imgui.get_window_pos(), imgui.get_window_size()
    top = pos.y + imgui.get_frame_height()  # below the title bar
    imgui.get_window_draw_list().add_rect_filled(
        imgui.ImVec2(pos.x, top),
        imgui.ImVec2(pos.x + size.x, pos.y + size.y),
        imgui.get_color_u32(imgui.ImVec4(colour.x, colour.y, colour.z, 1.0)),
    )


QUIT_QUESTION = "Unsaved changes"
"""The title of the question asked on quitting with unsaved changes."""


def _quit_question(session: Session) -> None:
    """Save / Discard / Cancel before quitting with unsaved changes (:func:`confirm_exit`)."""
    from imgui_bundle import imgui

    if session.quit.asked and not imgui.is_popup_open(QUIT_QUESTION):
        imgui.open_popup(QUIT_QUESTION)
    if not imgui.begin_popup_modal(QUIT_QUESTION, None, imgui.WindowFlags_.always_auto_resize)[0]:
        return
    name = os.path.basename(session.state.path) if session.state.path else "the design"
    imgui.text(f"Save the changes to {name} before quitting?")
    answer = ""
    if imgui.button("Save"):
        answer = "save"
    imgui.same_line()
    if imgui.button("Discard"):
        answer = "discard"
    imgui.same_line()
    if imgui.button("Cancel"):
        answer = "cancel"
    if answer:
        imgui.close_current_popup()
        answer_quit(session, answer)
    imgui.end_popup()


def gui_popups(session: Session) -> None:
    """The modal popups: file browser, error, recovery offer."""
    from imgui_bundle import imgui

    state = session.state
    dialog = session.dialog
    if dialog.open_requested:
        dialog.open_requested = False
        dialog.browser = start_browser(session)
        imgui.open_popup("File path")
    flags = imgui.WindowFlags_.always_auto_resize | imgui.WindowFlags_.no_nav_inputs
    if imgui.begin_popup_modal("File path", None, flags)[0]:
        _opaque_body()
        row = file_action(dialog.mode)
        imgui.text(row.heading if row is not None else dialog.mode)
        if dialog.mode == "open" and state.dirty:
            imgui.text_colored(imgui.ImVec4(*_WARN), "The current design has unsaved changes.")
        if row is not None and row.options is not None:
            row.options(session)
        _gui_browser(session)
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

    _quit_question(session)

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
