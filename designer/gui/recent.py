"""File > Recent: the last spec files opened or saved, kept in the GUI's state directory.

``recent.json`` in :func:`designer.gui.files.state_dir` holds at most :data:`MAX_RECENT`
absolute paths, newest first::

    {"format": "gabor-designer-recent", "version": 1, "paths": ["/abs/a.json", ...]}

It is written atomically; an unreadable or damaged file is an empty list (it is ours, not the
user's). A path whose file is gone stays listed (the menu greys it out) until ten newer ones
push it off. Pure: no imgui.
"""

from __future__ import annotations

import contextlib
import os
from dataclasses import dataclass
from pathlib import Path

from designer.gui.files import read_state_file, state_dir, write_state_file

__all__ = ["MAX_RECENT", "RECENT_FORMAT", "RecentFile", "add_recent", "read_recent", "recent_path"]

MAX_RECENT = 10
"""How many files File > Recent lists."""

RECENT_FORMAT = "gabor-designer-recent"
"""``format`` field of ``recent.json``."""


@dataclass(frozen=True)
class RecentFile:
    """One entry of File > Recent.

    Attributes
    ----------
    path : str
        Absolute path.
    exists : bool
        Whether the file is there now (missing ones are shown greyed out).
    """

    path: str
    exists: bool

    @property
    def label(self) -> str:
        """Menu text: the file name, then its folder."""
        folder, name = os.path.split(self.path)
        return f"{name}  ({folder})"


def recent_path() -> Path:
    """``recent.json`` in the state directory."""
    return state_dir() / "recent.json"


def _read_paths() -> list[str]:
    data = read_state_file(recent_path(), RECENT_FORMAT)
    if data is None:
        return []
    paths = data.get("paths")
    if not isinstance(paths, list):
        return []
    return [p for p in paths if isinstance(p, str)][:MAX_RECENT]


def read_recent() -> list[RecentFile]:
    """The recent files, newest first, each with whether it exists now."""
    return [RecentFile(path, os.path.isfile(path)) for path in _read_paths()]


def add_recent(path: str | os.PathLike[str]) -> list[str]:
    """Put ``path`` (made absolute) first in the list, dropping its older entry and any beyond
    :data:`MAX_RECENT`; written atomically, best effort (an unwritable state directory is
    ignored).

    Returns
    -------
    list of str
        The new list, newest first.
    """
    entry = os.path.abspath(os.fspath(path))
    paths = [entry, *(p for p in _read_paths() if p != entry)][:MAX_RECENT]
    with contextlib.suppress(OSError):
        write_state_file(recent_path(), RECENT_FORMAT, {"paths": paths})
    return paths
