"""Every file action of the GUI, one row each: what the menus, the browser and the dialogs read.

:data:`FILE_ACTIONS` is to files what :data:`designer.gui.shortcuts.SHORTCUTS` is to keys: the
File menu lists its rows (:func:`menu_groups`), opening a row's prompt
(:func:`open_prompt`) starts the in-app browser with the row's file type in the row's
default folder and name, the prompt draws the row's title and options, and the browser's choice
runs the row (:func:`run_action`). A new export is one row here.

Each ``options`` function draws the row's extra widgets in the prompt (imgui, called only
inside it); each ``run`` reports through :meth:`Session.notify` and never raises for a user's
mistake (see :mod:`designer.gui.actions`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from designer.gui.actions import (
    export_image,
    export_shader,
    export_texture_set,
    import_image,
    open_file,
    request_exit,
    save_file,
)
from designer.gui.browser import FileFilter, filter_for
from designer.gui.session import DialogState, Session

__all__ = [
    "FILE_ACTIONS",
    "TEXTURE_SIZES",
    "FileAction",
    "file_action",
    "menu_groups",
    "open_prompt",
    "run_action",
]

TEXTURE_SIZES = (256, 512, 1024, 2048, 4096)
"""Texture sides offered by Export Texture Set, pixels."""


@dataclass(frozen=True)
class FileAction:
    """One file action: its menu item, its prompt and what it does with the path chosen.

    Attributes
    ----------
    mode : str
        Its name (``session.dialog.mode`` while its prompt is open; the key of its last folder
        in ``browser.json``).
    title : str
        The File menu's item, e.g. ``"Export Image..."``.
    heading : str
        The first line of its prompt, e.g. ``"Export image"``.
    file_types : FileFilter or callable
        The files its browser lists, or a function of Export Shader's target giving them.
    default_name : callable
        ``session -> str``: the prompt's path at the start (a name, or a path whose folder the
        browser opens in when the action has no last folder).
    run : callable
        ``(session, path) -> bool``: do it (whether it succeeded).
    group : str
        The File menu's section (separators between sections, in table order).
    options : callable or None
        ``session -> None``: draw the prompt's extra widgets (target, size, regions).
    shortcut : str
        Its action in :data:`~designer.gui.shortcuts.SHORTCUTS` ("" : none), shown in the menu.
    """

    mode: str
    title: str
    heading: str
    file_types: FileFilter | Callable[[str], FileFilter]
    default_name: Callable[[Session], str]
    run: Callable[[Session, str], bool]
    group: str
    options: Callable[[Session], None] | None = None
    shortcut: str = ""

    def file_filter(self, target: str = "glsl") -> FileFilter:
        """The files its browser lists (Export Shader: for ``target``)."""
        if isinstance(self.file_types, FileFilter):
            return self.file_types
        return self.file_types(target)


def _stem(session: Session) -> str:
    from designer.baking import file_stem

    return file_stem(session.state.spec.name)


def _save_as(session: Session, path: str) -> bool:
    saved = save_file(session, path)
    if saved and session.quit.after_save:
        request_exit()  # the Save of the unsaved-changes question
    return saved


def _shader_options(session: Session) -> None:
    """Export Shader's target (the file name follows it until the user types their own)."""
    from imgui_bundle import imgui

    from designer.export import TARGETS, default_filename

    dialog = session.dialog
    names = [target.name for target in TARGETS]
    index = names.index(dialog.target) if dialog.target in names else 0
    changed, index = imgui.combo("target", index, [t.label for t in TARGETS])
    if changed:
        old = default_filename(session.state.spec, dialog.target)
        dialog.target = names[index]
        browser = dialog.browser
        if browser is not None:
            browser.target = dialog.target
            browser.refresh()
            if browser.name.strip() in ("", old):  # the user's own name is kept
                browser.name = default_filename(session.state.spec, dialog.target)
                session.browser.refocus = True
            dialog.text = browser.name


def _texture_set_options(session: Session) -> None:
    """Export Texture Set's texture side."""
    from imgui_bundle import imgui

    dialog = session.dialog
    labels = [f"{side} x {side}" for side in TEXTURE_SIZES]
    index = TEXTURE_SIZES.index(dialog.size) if dialog.size in TEXTURE_SIZES else 2
    changed, index = imgui.combo("size", index, labels)
    if changed:
        dialog.size = TEXTURE_SIZES[index]
    imgui.text_disabled("height EXR, albedo / normal / roughness / metalness PNG, glTF; tileable")


def _import_options(session: Session) -> None:
    """Import from image: the most regions of the fitted design."""
    from imgui_bundle import imgui

    from designer.gui.widgets import number

    dialog = session.dialog
    imgui.set_next_item_width(200)
    _, dialog.regions = number(
        "import.regions", imgui.slider_int, "most regions", dialog.regions, 1, 16
    )
    imgui.text_disabled(
        "replaces the regions, bandwidth and colormap (one undo step); the fit runs in "
        "the background"
    )


def _shader_name(session: Session) -> str:
    from designer.export import default_filename

    return default_filename(session.state.spec, session.dialog.target)


FILE_ACTIONS: tuple[FileAction, ...] = (
    FileAction(
        "open",
        "Open...",
        "Open spec",
        filter_for("open"),
        lambda session: "",
        open_file,
        "file",
        shortcut="open",
    ),
    FileAction(
        "save_as",
        "Save As...",
        "Save spec as",
        filter_for("save_as"),
        lambda session: session.state.path or f"{_stem(session)}.json",
        _save_as,
        "file",
        shortcut="save_as",
    ),
    FileAction(
        "import_image",
        "Import from image...",
        "Import from image: fit a design to an exemplar (PNG, JPEG, TIFF, EXR, ...)",
        filter_for("import_image"),
        lambda session: "",
        lambda session, path: import_image(session, path, session.dialog.regions),
        "import",
        _import_options,
    ),
    FileAction(
        "export_json",
        "Export JSON...",
        "Export JSON",
        filter_for("export_json"),
        lambda session: f"{_stem(session)}.json",
        lambda session, path: save_file(session, path, export=True),
        "export",
    ),
    FileAction(
        "export_image",
        "Export Image...",
        "Export image",
        filter_for("export_image"),
        lambda session: "noise.png",
        export_image,
        "export",
    ),
    FileAction(
        "export_shader",
        "Export Shader...",
        "Export shader",
        lambda target: filter_for("export_shader", target),
        _shader_name,
        lambda session, path: export_shader(session, path, session.dialog.target),
        "export",
        _shader_options,
    ),
    FileAction(
        "export_texture_set",
        "Export Texture Set...",
        "Export texture set (directory)",
        filter_for("export_texture_set"),
        lambda session: f"{_stem(session)}-textures",
        lambda session, path: export_texture_set(session, path, session.dialog.size),
        "export",
        _texture_set_options,
    ),
)
"""Every file action, in the File menu's order (Save, Recent and Quit are items of their own)."""


def file_action(mode: str) -> FileAction | None:
    """The row of ``mode`` (looked up in :data:`FILE_ACTIONS` as it is now), or None."""
    for row in FILE_ACTIONS:
        if row.mode == mode:
            return row
    return None


def menu_groups() -> list[tuple[str, list[FileAction]]]:
    """The rows of :data:`FILE_ACTIONS` by menu section, sections in the order they first
    appear."""
    groups: dict[str, list[FileAction]] = {}
    for row in FILE_ACTIONS:
        groups.setdefault(row.group, []).append(row)
    return list(groups.items())


def open_prompt(session: Session, mode: str, text: str | None = None) -> None:
    """Ask for the path of action ``mode`` next frame: its browser, starting from ``text`` or
    the row's default name."""
    row = file_action(mode)
    if row is None:
        raise KeyError(f"no file action {mode!r}")
    session.dialog = DialogState(mode, "", True)  # the prompt's options at their defaults
    session.dialog.text = row.default_name(session) if text is None else text


def run_action(session: Session, mode: str, path: str) -> bool:
    """Run the action ``mode`` on the path chosen; False for an unknown action."""
    row = file_action(mode)
    if row is None:
        session.notify(f"refused: no file action {mode!r}", "refused")
        return False
    return row.run(session, path)
