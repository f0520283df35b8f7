"""The keyboard shortcuts and mouse gestures of the designer: one table each, read by all.

:data:`SHORTCUTS` is the single source of the app's keys: the key handling
(:func:`designer.gui.app.handle_shortcuts` presses each chord through :func:`imgui_key_names`),
the shortcut text beside the menu items (:func:`chord_text` of :func:`shortcut`) and the Help
window (F1, :mod:`designer.gui.panels.help`) all read it, and the docs page
``docs/guide/mouse-and-keys.md`` is checked against it. :data:`GESTURES` lists the mouse
gestures of every panel (and the modifier keys held with them) for the Help window.

Pure: no imgui (the imgui key of a name is looked up by the caller).
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = [
    "BROWSER_KEYS",
    "GESTURES",
    "SHORTCUTS",
    "Chord",
    "Gesture",
    "Shortcut",
    "chord_text",
    "gestures_of",
    "imgui_key_names",
    "shortcut",
    "shortcut_text",
]

MODIFIERS = ("Ctrl", "Shift", "Alt")
"""Modifier names a chord may hold, in the order they are written."""


@dataclass(frozen=True)
class Chord:
    """One key with its modifiers, e.g. Ctrl+Shift+Z.

    Attributes
    ----------
    key : str
        The key as printed on it: a letter, ``F1``, ``Delete``, ``\\`` (backslash).
    mods : tuple of str
        Modifiers held, a subset of :data:`MODIFIERS` in that order.
    """

    key: str
    mods: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        bad = [m for m in self.mods if m not in MODIFIERS]
        if bad or list(self.mods) != [m for m in MODIFIERS if m in self.mods]:
            raise ValueError(f"chord {self.key}: modifiers {self.mods}; allowed: {MODIFIERS}")


_KEY_NAMES = {
    "\\": "backslash",
    "Delete": "delete",
    "Up": "up_arrow",
    "Down": "down_arrow",
    "Enter": "enter",
    "Keypad Enter": "keypad_enter",
    "Backspace": "backspace",
}
"""imgui ``Key`` names of keys whose printed name is not the lower-cased imgui name."""


@dataclass(frozen=True)
class Shortcut:
    """One action of the app with its keys.

    Attributes
    ----------
    action : str
        The action's name (:data:`designer.gui.actions.SHORTCUT_ACTIONS` runs it).
    label : str
        What it does, as the menu item and the Help window say it.
    chords : tuple of Chord
        Keys that run it (the first is shown beside the menu item).
    when : str
        When it applies, shown in Help ("" for always).
    """

    action: str
    label: str
    chords: tuple[Chord, ...]
    when: str = ""


SHORTCUTS: tuple[Shortcut, ...] = (
    Shortcut("undo", "Undo", (Chord("Z", ("Ctrl",)),)),
    Shortcut("redo", "Redo", (Chord("Z", ("Ctrl", "Shift")), Chord("Y", ("Ctrl",)))),
    Shortcut("save", "Save", (Chord("S", ("Ctrl",)),), "Save As when the design has no file"),
    Shortcut("save_as", "Save As...", (Chord("S", ("Ctrl", "Shift")),)),
    Shortcut("open", "Open...", (Chord("O", ("Ctrl",)),)),
    Shortcut("delete_region", "Delete region", (Chord("Delete"),), "a region is selected"),
    Shortcut("hold_b", "Hold as B", (Chord("B", ("Ctrl",)),), "snapshot the design as B"),
    Shortcut("flip_ab", "Show A / B", (Chord("\\"),), "B is held: flip between A and B"),
    Shortcut("split_ab", "A | B split", (Chord("Y"),), "B is held: A and B side by side"),
    Shortcut("help", "Help: keys and mouse", (Chord("F1"),)),
)
"""Every key the app handles (while no text field has the keyboard)."""

BROWSER_KEYS: tuple[Shortcut, ...] = (
    Shortcut(
        "browser_up", "Select the previous row", (Chord("Up"),), "its name fills the name field"
    ),
    Shortcut(
        "browser_down", "Select the next row", (Chord("Down"),), "its name fills the name field"
    ),
    Shortcut(
        "browser_enter",
        "Open the folder / accept the file",
        (Chord("Enter"), Chord("Keypad Enter")),
        "after typing: act on the name typed",
    ),
    Shortcut("browser_parent", "Go up one folder", (Chord("Backspace"),), "name field empty"),
)
"""The keys of the file browser (:mod:`designer.gui.dialogs`), while it is open."""


@dataclass(frozen=True)
class Gesture:
    """One mouse gesture (or a key held during one) of a panel.

    Attributes
    ----------
    panel : str
        The window it works in (its title).
    gesture : str
        What the hand does ("left drag on empty space").
    effect : str
        What happens.
    """

    panel: str
    gesture: str
    effect: str


GESTURES: tuple[Gesture, ...] = (
    Gesture("Spectrum", "left drag on empty space", "paint a region from press to release"),
    Gesture("Spectrum", "Shift held at the press", "the painted region is a full ring [0, 360]"),
    Gesture("Spectrum", "left drag on a region (or its twin)", "move it; sizes kept"),
    Gesture("Spectrum", "left drag on an edge", "move F min, F max, theta min or theta max"),
    Gesture("Spectrum", "left click", "select the region under the mouse"),
    Gesture("Spectrum", "Ctrl held (or Snap)", "snap F to round steps, theta to 5 degrees"),
    Gesture("Spectrum", "mouse wheel", "zoom about the mouse"),
    Gesture("Spectrum", "middle drag", "pan"),
    Gesture("Spectrum", "right click", "menu: delete, duplicate, fit view"),
    Gesture("Preview", "mouse wheel", "zoom the preview window about the mouse"),
    Gesture("Preview", "left drag", "pan the preview window"),
    Gesture("Preview", "left drag on the A | B split line", "move the split"),
    Gesture("Material", "left drag", "orbit the camera"),
    Gesture("Material", "mouse wheel", "zoom (positive: closer)"),
    Gesture("any number field", "drag or Ctrl+click to type", "change it; hover for its unit"),
)
"""The mouse gestures of every panel, for the Help window."""


def chord_text(chord: Chord) -> str:
    """A chord as written in menus and Help, e.g. ``Ctrl+Shift+Z``."""
    return "+".join([*chord.mods, chord.key])


def shortcut(action: str) -> Shortcut:
    """The table row of ``action`` (:data:`SHORTCUTS`, then :data:`BROWSER_KEYS`).

    Raises
    ------
    KeyError
        When the table has no such action.
    """
    for row in (*SHORTCUTS, *BROWSER_KEYS):
        if row.action == action:
            return row
    raise KeyError(f"no shortcut for action {action!r}")


def shortcut_text(action: str) -> str:
    """The keys of ``action`` as shown beside its menu item (its first chord)."""
    return chord_text(shortcut(action).chords[0])


def imgui_key_names(chord: Chord) -> tuple[str, tuple[str, ...]]:
    """The imgui names of a chord: the ``imgui.Key`` attribute of the key (``z``, ``f1``,
    ``backslash``) and of each modifier (``mod_ctrl``, ...)."""
    key = _KEY_NAMES.get(chord.key, chord.key.lower())
    return key, tuple(f"mod_{m.lower()}" for m in chord.mods)


def gestures_of(panel: str) -> tuple[Gesture, ...]:
    """The gestures of one panel, in table order."""
    return tuple(g for g in GESTURES if g.panel == panel)
