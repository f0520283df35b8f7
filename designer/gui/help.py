"""The Help window (F1): every key and mouse gesture, drawn from the shortcut tables.

The rows come from :data:`designer.gui.shortcuts.SHORTCUTS`,
:data:`designer.gui.shortcuts.BROWSER_KEYS` and :data:`designer.gui.shortcuts.GESTURES` (the
tables the key handling and the menus read), and
the units of the number fields from :data:`designer.gui.fields.FIELDS`; nothing is written
twice. The lines drawn are kept in ``session.probes.drawn_lines["Help"]`` for the end-to-end test.
"""

from __future__ import annotations

from designer.gui.fields import FIELDS
from designer.gui.session import Session
from designer.gui.shortcuts import BROWSER_KEYS, GESTURES, SHORTCUTS, chord_text

HELP_WINDOW = "Help"
"""The window's title (and imgui ID)."""


def help_rows() -> list[tuple[str, str, str]]:
    """The Help window's rows: (section, keys or gesture, what it does), in table order."""
    rows = []
    for row in SHORTCUTS:
        keys = ", ".join(chord_text(chord) for chord in row.chords)
        what = f"{row.label} ({row.when})" if row.when else row.label
        rows.append(("Keys", keys, what))
    for row in BROWSER_KEYS:
        keys = ", ".join(chord_text(chord) for chord in row.chords)
        what = f"{row.label} ({row.when})" if row.when else row.label
        rows.append(("Keys: file browser", keys, what))
    rows += [(f"Mouse: {g.panel}", g.gesture, g.effect) for g in GESTURES]
    rows += [("Units", info.label, info.unit) for info in FIELDS.values()]
    return rows


def gui_help(session: Session) -> None:
    """The Help window, while ``session.help_open`` (F1 or Help > Keys and mouse)."""
    from imgui_bundle import imgui

    if not session.help_open:
        session.probes.drawn_lines.pop(HELP_WINDOW, None)
        return
    imgui.set_next_window_size(imgui.ImVec2(620, 640), imgui.Cond_.first_use_ever)
    imgui.set_next_window_bg_alpha(1.0)  # the theme's WindowBg is see-through (docked panels)
    expanded, still_open = imgui.begin(HELP_WINDOW, session.help_open)
    session.help_open = bool(still_open)
    lines: list[str] = []
    if expanded:
        imgui.text_disabled("Keys work while no text field has the keyboard.")
        section = ""
        flags = imgui.TableFlags_.borders_inner_h | imgui.TableFlags_.row_bg
        table_open = False
        for where, keys, what in help_rows():
            if where != section:
                if table_open:
                    imgui.end_table()
                section = where
                imgui.separator_text(section)
                table_open = imgui.begin_table(f"help-{section}", 2, flags)
                if table_open:
                    imgui.table_setup_column("keys", imgui.TableColumnFlags_.width_fixed, 240)
                    imgui.table_setup_column("what", imgui.TableColumnFlags_.width_stretch)
            if table_open:
                imgui.table_next_row()
                imgui.table_next_column()
                imgui.text(keys)
                imgui.table_next_column()
                imgui.text_wrapped(what)
                lines.append(f"{where}: {keys}: {what}")
        if table_open:
            imgui.end_table()
    imgui.end()
    session.probes.drawn_lines[HELP_WINDOW] = lines
