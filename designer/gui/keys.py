"""The one place the GUI asks imgui about keys: by a chord of the shortcut tables.

:func:`chord_pressed` presses a :class:`~designer.gui.shortcuts.Chord` and
:func:`action_pressed` any chord of a table row, so every key the app reacts to is a row of
:data:`~designer.gui.shortcuts.SHORTCUTS` (the app's keys) or
:data:`~designer.gui.shortcuts.BROWSER_KEYS` (the file browser's) and shows in the Help window
(``tests/gui/test_compare.py`` fails on a key query anywhere else).
"""

from __future__ import annotations

from designer.gui.shortcuts import Chord, imgui_key_names, shortcut

__all__ = ["action_pressed", "chord_pressed"]


def chord_pressed(chord: Chord, repeat: bool = False) -> bool:
    """Whether ``chord`` was pressed this frame.

    Without ``repeat``: its key went down with exactly its modifiers held (imgui's key-chord
    test, so ``Y`` does not fire on Ctrl+Y). With ``repeat`` (for keys without modifiers, such
    as the browser's arrows): also each auto-repeat while the key is held, whatever modifiers.
    """
    from imgui_bundle import imgui

    key_name, mod_names = imgui_key_names(chord)
    key = getattr(imgui.Key, key_name)
    if repeat and not mod_names:
        return bool(imgui.is_key_pressed(key, True))
    combined = key
    for mod in mod_names:
        combined = combined | getattr(imgui.Key, mod)
    return bool(imgui.is_key_chord_pressed(combined))


def action_pressed(action: str, repeat: bool = False) -> bool:
    """Whether any chord of the table row ``action`` was pressed this frame."""
    return any(chord_pressed(chord, repeat) for chord in shortcut(action).chords)
