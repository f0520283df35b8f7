"""The in-app file browser of every file action, without a window.

Every file action of the GUI (Open, Save As, Export JSON / Image / Shader / Texture Set, Import
from image) picks its path in one browser (:class:`Browser`): the folders first, then the files
of the action's type (:data:`FILTERS`; *All files* shows every file), sorted by name, size or
modification time. This module is its logic; ``designer/gui/dialogs.py`` draws it.

Keys (what :meth:`Browser.key` does):

- *Up* / *Down* move the selection in the list (a file's name goes into the name field);
- *Enter* opens the selected folder, or accepts the selected file, or, after typing, the name
  typed: a name (or relative path) of an existing folder opens it, anything else is the path
  chosen (relative to the folder shown; ``~`` and absolute paths work);
- *Backspace* with an empty name field goes up one folder (with text it deletes as usual).

A save-type action (:attr:`FileFilter.save`) whose chosen file exists asks first
(:attr:`Outcome.kind` ``"confirm"``); a typed name without an extension gets the action's
default one. The directory picker (Export Texture Set) accepts the current folder on *Enter*
with an empty name, or a new folder typed; an existing folder that holds files asks before
baking into it.

The last folder of each action is remembered in ``browser.json`` in the GUI's state directory
(:func:`designer.gui.files.state_dir`), written atomically. Pure: no imgui.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from designer.gui.files import read_state_file, state_dir, write_state_file

__all__ = [
    "ALL_FILES",
    "BROWSER_FORMAT",
    "FILTERS",
    "IMAGE_IMPORT_EXTENSIONS",
    "SORT_KEYS",
    "Browser",
    "Entry",
    "FileFilter",
    "Outcome",
    "file_kind",
    "filter_for",
    "last_folders_path",
    "list_folder",
    "read_last_folders",
    "remember_folder",
    "start_folder",
]

IMAGE_IMPORT_EXTENSIONS = (".png", ".jpg", ".jpeg", ".tif", ".tiff", ".exr", ".bmp")
"""Images that File > Import from image (and a drop on the window) reads."""

SORT_KEYS = ("name", "size", "modified")
"""How the list can be sorted (folders always come first)."""

BROWSER_FORMAT = "gabor-designer-browser"
"""``format`` field of ``browser.json``."""


@dataclass(frozen=True)
class FileFilter:
    """The files an action offers.

    Attributes
    ----------
    label : str
        Shown in the type combo, e.g. ``"Spec (*.json)"``.
    extensions : tuple of str
        Lower-case suffixes with the dot; empty: every file.
    save : bool
        The action writes its path (an existing file is confirmed before it is replaced).
    directories : bool
        The action picks a folder: its type lists folders only (the browser shows the
        files, greyed, under *All files*).
    default_extension : str
        Appended to a typed save name without an extension ("" : none).
    """

    label: str
    extensions: tuple[str, ...]
    save: bool = False
    directories: bool = False
    default_extension: str = ""

    def matches(self, name: str) -> bool:
        """Whether a file called ``name`` is of this type."""
        if not self.extensions:
            return True
        lower = name.lower()
        return any(lower.endswith(ext) for ext in self.extensions)


ALL_FILES = FileFilter("All files (*)", ())
"""The filter the type combo offers besides the action's own."""

_SPEC = (".json",)
_IMAGES_OUT = (".png", ".exr", ".tif", ".tiff")

FILTERS: dict[str, FileFilter] = {
    "open": FileFilter("Spec (*.json)", _SPEC),
    "save_as": FileFilter("Spec (*.json)", _SPEC, save=True, default_extension=".json"),
    "export_json": FileFilter("Spec (*.json)", _SPEC, save=True, default_extension=".json"),
    "export_image": FileFilter(
        "Image (*.png *.exr *.tif *.tiff)", _IMAGES_OUT, save=True, default_extension=".png"
    ),
    "export_shader:glsl": FileFilter(
        "GLSL (*.glsl)", (".glsl",), save=True, default_extension=".glsl"
    ),
    "export_shader:shadertoy": FileFilter(
        "ShaderToy (*.shadertoy.glsl)",
        (".shadertoy.glsl",),
        save=True,
        default_extension=".shadertoy.glsl",
    ),
    "export_shader:webgl": FileFilter(
        "WebGL page (*.html)", (".html",), save=True, default_extension=".html"
    ),
    "export_shader:hlsl": FileFilter(
        "HLSL (*.hlsl)", (".hlsl",), save=True, default_extension=".hlsl"
    ),
    "export_shader:wgsl": FileFilter(
        "WGSL (*.wgsl)", (".wgsl",), save=True, default_extension=".wgsl"
    ),
    "export_shader:osl": FileFilter(
        "OSL (*.osl)", (".osl",), save=True, default_extension=".osl"
    ),
    "export_shader:mtlx": FileFilter(
        "MaterialX (*.mtlx)", (".mtlx",), save=True, default_extension=".mtlx"
    ),
    "export_texture_set": FileFilter("Folders", (), save=True, directories=True),
    "import_image": FileFilter(
        "Image (*.png *.jpg *.jpeg *.tif *.tiff *.exr *.bmp)", IMAGE_IMPORT_EXTENSIONS
    ),
}
"""The file type of each action (``export_shader:TARGET`` per export target)."""


def filter_for(mode: str, target: str = "glsl") -> FileFilter:
    """The :class:`FileFilter` of dialog ``mode`` (Export Shader: of its ``target``)."""
    key = f"export_shader:{target}" if mode == "export_shader" else mode
    return FILTERS.get(key, ALL_FILES)


def file_kind(path: str | os.PathLike[str]) -> Literal["spec", "image", "other"]:
    """What a file dropped on the window is, by its extension.

    Returns
    -------
    str
        ``"spec"`` (``.json``), ``"image"`` (:data:`IMAGE_IMPORT_EXTENSIONS`) or ``"other"``.
    """
    suffix = Path(path).suffix.lower()
    if suffix == ".json":
        return "spec"
    if suffix in IMAGE_IMPORT_EXTENSIONS:
        return "image"
    return "other"


@dataclass(frozen=True)
class Entry:
    """One row of the list.

    Attributes
    ----------
    name : str
        File or folder name.
    is_dir : bool
    size : int
        Bytes (0 for folders).
    modified : float
        Modification time, seconds since the epoch.
    """

    name: str
    is_dir: bool
    size: int = 0
    modified: float = 0.0


def list_folder(
    folder: str | os.PathLike[str],
    file_filter: FileFilter,
    sort: str = "name",
    descending: bool = False,
    show_hidden: bool = False,
) -> list[Entry]:
    """The folders and the files of type ``file_filter`` in ``folder``, folders first.

    Parameters
    ----------
    folder : str or path-like
        An unreadable or missing folder lists nothing.
    file_filter : FileFilter
        Files not of its type are left out; a directory picker's type (*Folders*) lists
        folders only (its browser shows the files, greyed, under *All files*).
    sort : {"name", "size", "modified"}
        Within the folders and within the files; names compare case-insensitively (ties by
        name).
    descending : bool
        Reverse each group's order.
    show_hidden : bool
        Include names starting with ``.``.

    Returns
    -------
    list of Entry
    """
    if sort not in SORT_KEYS:
        raise ValueError(f"sort: {sort!r}; allowed: {', '.join(SORT_KEYS)}")
    folders: list[Entry] = []
    files_: list[Entry] = []
    try:
        scanned = list(os.scandir(folder))
    except OSError:
        return []
    for item in scanned:
        if not show_hidden and item.name.startswith("."):
            continue
        try:
            is_dir = item.is_dir()
            stat = item.stat()
        except OSError:  # a broken link, or gone meanwhile
            continue
        if is_dir:
            folders.append(Entry(item.name, True, 0, stat.st_mtime))
        elif not file_filter.directories and file_filter.matches(item.name):
            files_.append(Entry(item.name, False, stat.st_size, stat.st_mtime))

    def key(entry: Entry) -> tuple[Any, ...]:
        name = (entry.name.lower(), entry.name)
        if sort == "size":
            return (entry.size, *name)
        if sort == "modified":
            return (entry.modified, *name)
        return name

    return sorted(folders, key=key, reverse=descending) + sorted(
        files_, key=key, reverse=descending
    )


@dataclass(frozen=True)
class Outcome:
    """What a key or a click in the browser led to.

    Attributes
    ----------
    kind : {"none", "navigated", "confirm", "accept"}
        Nothing to do; the folder changed; the chosen ``path`` exists and the action would
        replace it (ask, then :meth:`Browser.confirm`); ``path`` is the choice.
    path : Path or None
        The chosen path (``confirm``, ``accept``).
    """

    kind: Literal["none", "navigated", "confirm", "accept"]
    path: Path | None = None


@dataclass
class Browser:
    """The state of one browser dialog.

    Parameters
    ----------
    mode : str
        The action (a key of :data:`FILTERS`, ``export_shader`` with ``target``).
    folder : Path
        The folder shown (made absolute).
    name : str
        The name field.
    target : str
        Export Shader's target (picks the file type).
    file_types : callable, optional
        ``target -> FileFilter``: the action's file type (its row of
        ``designer.gui.file_actions.FILE_ACTIONS``); None: :func:`filter_for` of ``mode``.

    Attributes
    ----------
    entries : list of Entry
        The list shown (:meth:`refresh`).
    selected : int or None
        Index into ``entries``.
    focus : {"name", "list"}
        What *Enter* acts on: the name typed, or the selected entry (the last one touched).
    show_all : bool
        List every file, not only the action's type.
    pending : Path or None
        A path waiting for the overwrite confirmation.

    A directory picker (Export Texture Set) opens on *All files*: the folders and, greyed for
    orientation, the files; its own type, *Folders*, lists the folders only.
    """

    mode: str
    folder: Path
    name: str = ""
    target: str = "glsl"
    sort: str = "name"
    descending: bool = False
    show_all: bool = False
    entries: list[Entry] = field(default_factory=list)
    selected: int | None = None
    focus: Literal["name", "list"] = "name"
    pending: Path | None = None
    file_types: Callable[[str], FileFilter] | None = field(default=None, repr=False, compare=False)

    def __post_init__(self) -> None:
        self.folder = Path(os.path.abspath(self.folder))
        if self.file_filter.directories:
            self.show_all = True  # the files, greyed, for orientation
        self.refresh()

    @property
    def file_filter(self) -> FileFilter:
        """The action's file type."""
        if self.file_types is not None:
            return self.file_types(self.target)
        return filter_for(self.mode, self.target)

    def refresh(self) -> None:
        """Re-read the folder (keeps the selected name when it is still there)."""
        shown = self.file_filter
        if self.show_all:
            shown = FileFilter(ALL_FILES.label, (), shown.save)
        keep = self.entries[self.selected].name if self.selected is not None else None
        self.entries = list_folder(self.folder, shown, self.sort, self.descending)
        names = [entry.name for entry in self.entries]
        self.selected = names.index(keep) if keep in names else None

    def navigate(self, folder: str | os.PathLike[str]) -> Outcome:
        """Show ``folder`` (absolute, or relative to the folder shown)."""
        self.folder = Path(os.path.abspath(self.folder / Path(folder).expanduser()))
        self.selected = None
        self.pending = None
        self.refresh()
        return Outcome("navigated")

    def up(self) -> Outcome:
        """Go to the parent folder (selecting the folder left)."""
        child = self.folder.name
        if self.folder.parent == self.folder:
            return Outcome("none")
        self.navigate(self.folder.parent)
        names = [entry.name for entry in self.entries]
        if child in names:
            self.selected = names.index(child)
        return Outcome("navigated")

    def type_name(self, text: str) -> None:
        """The name field was edited."""
        self.name = text
        self.focus = "name"

    def move(self, offset: int) -> None:
        """Move the selection by ``offset`` rows (clamped); a file's name fills the name field."""
        if not self.entries:
            return
        if self.selected is None:
            index = 0 if offset > 0 else len(self.entries) - 1
        else:
            index = max(0, min(len(self.entries) - 1, self.selected + offset))
        self.select(index)

    def select(self, index: int) -> None:
        """Select row ``index`` (a click); a file's name fills the name field."""
        self.selected = index
        self.focus = "list"
        entry = self.entries[index]
        if not entry.is_dir and not self.file_filter.directories:
            self.name = entry.name

    def activate(self, index: int) -> Outcome:
        """A double click on row ``index``: open the folder, or choose the file."""
        self.select(index)
        return self.enter()

    def enter(self) -> Outcome:
        """*Enter*: open a folder or choose a path (see the module docstring)."""
        if self.focus == "list" and self.selected is not None:
            entry = self.entries[self.selected]
            if entry.is_dir:
                return self.navigate(entry.name)
            if not self.file_filter.directories:
                return self._choose(self.folder / entry.name)
        text = self.name.strip()
        if not text:
            if self.file_filter.directories:
                return self._choose(self.folder)
            return Outcome("none")
        target = Path(os.path.abspath(self.folder / Path(text).expanduser()))
        if target.is_dir():
            self.name = ""
            return self.navigate(target)
        shown = self.file_filter
        if shown.save and shown.default_extension and not Path(text).suffix:
            target = target.with_name(target.name + shown.default_extension)
        return self._choose(target)

    def key(self, key: Literal["up", "down", "enter", "backspace"]) -> Outcome:
        """A navigation key (see the module docstring); Backspace only with an empty name."""
        if key == "up":
            self.move(-1)
        elif key == "down":
            self.move(1)
        elif key == "enter":
            return self.enter()
        elif key == "backspace" and not self.name:
            return self.up()
        return Outcome("none")

    def _choose(self, path: Path) -> Outcome:
        if self.file_filter.save and _would_replace(path, self.file_filter.directories):
            self.pending = path
            return Outcome("confirm", path)
        return Outcome("accept", path)

    def confirm(self, replace: bool) -> Outcome:
        """The answer to the overwrite question: replace (accept the path) or not (back)."""
        path, self.pending = self.pending, None
        if replace and path is not None:
            return Outcome("accept", path)
        return Outcome("none")


def _would_replace(path: Path, directories: bool) -> bool:
    if directories:
        try:
            return path.is_dir() and any(path.iterdir())
        except OSError:
            return False
    return path.exists()


def last_folders_path() -> Path:
    """``browser.json`` in the state directory."""
    return state_dir() / "browser.json"


def read_last_folders() -> dict[str, str]:
    """The last folder of each action (``{mode: folder}``); ``{}`` when none or unreadable."""
    data = read_state_file(last_folders_path(), BROWSER_FORMAT)
    if data is None:
        return {}
    folders = data.get("folders")
    if not isinstance(folders, dict):
        return {}
    return {str(k): v for k, v in folders.items() if isinstance(v, str)}


def remember_folder(mode: str, folder: str | os.PathLike[str]) -> None:
    """Record ``folder`` as the last folder of action ``mode`` (best effort: a state directory
    that cannot be written is not the user's problem)."""
    folders = read_last_folders()
    folders[mode] = os.path.abspath(folder)
    with contextlib.suppress(OSError):
        write_state_file(last_folders_path(), BROWSER_FORMAT, {"folders": folders})


def start_folder(mode: str, path_hint: str | None) -> Path:
    """Where the browser of ``mode`` opens: its last folder if it still exists, else the folder
    of ``path_hint`` (the design's file), else the working directory."""
    last = read_last_folders().get(mode)
    if last and os.path.isdir(last):
        return Path(last)
    if path_hint:
        parent = Path(os.path.abspath(Path(path_hint).expanduser())).parent
        if parent.is_dir():
            return parent
    return Path.cwd()
