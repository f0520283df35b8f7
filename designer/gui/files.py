"""Files of the GUI: the recovery (autosave) file, presets, atomic writes.

Recovery
--------
While the design has unsaved changes the app writes it, at most every few seconds, to
``recovery.json`` in the state directory (:func:`state_dir`): ``$GABOR_DESIGNER_STATE_DIR`` if
set (tests use it), else ``$XDG_CACHE_HOME/gabor-designer``, else
``~/.cache/gabor-designer``. The file is a small JSON envelope::

    {"format": "gabor-designer-recovery", "version": 1, "source": "path/or/null",
     "written_at": 1765500000.0, "spec": {...a spec...}}

It is written atomically (temporary file + rename) and removed when the design is saved or
the app closes cleanly. On the next start :func:`find_recovery` offers it when it is newer
than the file it came from (or that file is gone) and holds a different design.
"""

from __future__ import annotations

import json
import math
import os
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from designer import jsontext
from designer.atomic import write_text
from designer.resources import presets_folder
from designer.spec import NoiseSpec, SpecError, load_spec, parse_spec, spec_to_dict

__all__ = [
    "MAX_STATE_FILE_SIZE",
    "RECOVERY_FORMAT",
    "STATE_DIR_ENV",
    "Autosaver",
    "Preset",
    "Recovery",
    "clear_recovery",
    "default_presets_dir",
    "find_recovery",
    "list_presets",
    "read_recovery",
    "read_state_file",
    "recovery_path",
    "state_dir",
    "write_recovery",
    "write_state_file",
]

STATE_DIR_ENV = "GABOR_DESIGNER_STATE_DIR"
"""Environment variable overriding the state directory."""

RECOVERY_FORMAT = "gabor-designer-recovery"
"""``format`` field of the recovery envelope."""


def state_dir() -> Path:
    """Directory of the GUI's own files (recovery file); not created here.

    Returns
    -------
    Path
        ``$GABOR_DESIGNER_STATE_DIR``, else ``$XDG_CACHE_HOME/gabor-designer``, else
        ``~/.cache/gabor-designer``.
    """
    override = os.environ.get(STATE_DIR_ENV)
    if override:
        return Path(override)
    cache = os.environ.get("XDG_CACHE_HOME")
    base = Path(cache) if cache else Path.home() / ".cache"
    return base / "gabor-designer"


def write_state_file(path: Path, file_format: str, fields: dict[str, Any]) -> None:
    """Write one of the GUI's own files: ``{"format": file_format, "version": 1, **fields}``
    as JSON, atomically, creating the state directory if needed.

    Raises
    ------
    OSError
        When it cannot be written (callers for whom it is best effort suppress it).
    """
    path.parent.mkdir(parents=True, exist_ok=True)
    envelope = {"format": file_format, "version": 1, **fields}
    write_text(path, json.dumps(envelope, indent=2) + "\n")


MAX_STATE_FILE_SIZE = 8 << 20
"""Bytes of a state file read at most (8 MiB; ours are a few KiB, the recovery file at most a
spec of ``MAX_SPEC_SIZE``): a longer one is damaged and ignored unread, so a huge file cannot
stall the GUI's start (the fuzzer's case: a 500 MB browser.json)."""


def read_state_file(path: Path, file_format: str) -> dict[str, Any] | None:
    """The envelope :func:`write_state_file` wrote at ``path``, or None when it is missing,
    unreadable, longer than :data:`MAX_STATE_FILE_SIZE`, not JSON or not of ``file_format``
    (a damaged state file is ours, not the user's problem: it is ignored)."""
    try:
        with path.open("rb") as handle:
            data = handle.read(MAX_STATE_FILE_SIZE + 1)
        if len(data) > MAX_STATE_FILE_SIZE:
            return None
        envelope = jsontext.loads(data.decode("utf-8"))
    except (OSError, ValueError):
        return None
    if not isinstance(envelope, dict) or envelope.get("format") != file_format:
        return None
    return envelope


def recovery_path() -> Path:
    """Path of the recovery file, ``state_dir() / "recovery.json"``."""
    return state_dir() / "recovery.json"


@dataclass(frozen=True)
class Recovery:
    """A design found in the recovery file.

    Attributes
    ----------
    spec : NoiseSpec
    source : str or None
        The file the design was opened from or last saved to, if any.
    written_at : float
        When it was written (seconds since the epoch).
    """

    spec: NoiseSpec
    source: str | None
    written_at: float


def write_recovery(spec: NoiseSpec, source: str | None, now: float | None = None) -> Path:
    """Write the recovery file (atomically), creating the state directory if needed.

    Parameters
    ----------
    spec : NoiseSpec
    source : str or None
        The design's file, if it has one.
    now : float, optional
        Timestamp to record; default ``time.time()``.

    Returns
    -------
    Path
        The recovery file.
    """
    path = recovery_path()
    written_at = time.time() if now is None else now
    fields = {"source": source, "written_at": written_at, "spec": spec_to_dict(spec)}
    write_state_file(path, RECOVERY_FORMAT, fields)
    return path


def read_recovery() -> Recovery | None:
    """The recovery file's design, or None when there is none or it is unreadable.

    A damaged recovery file is not an error for the user (it is ours, not theirs): it is
    ignored.
    """
    path = recovery_path()
    envelope = read_state_file(path, RECOVERY_FORMAT)
    if envelope is None:
        return None
    try:
        spec = parse_spec(envelope.get("spec"), str(path))  # type: ignore[arg-type]
    except SpecError:
        return None
    source = envelope.get("source")
    return Recovery(
        spec, source if isinstance(source, str) else None, _timestamp(envelope.get("written_at"))
    )


def _timestamp(value: object) -> float:
    """``written_at`` as seconds since the epoch; 0.0 (unknown, so older than any file) for
    anything but a finite number (an integer too large for a float included)."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        return 0.0
    try:
        seconds = float(value)
    except OverflowError:
        return 0.0
    return seconds if math.isfinite(seconds) else 0.0


def clear_recovery() -> None:
    """Remove the recovery file if present."""
    try:
        recovery_path().unlink()
    except FileNotFoundError:
        pass


def find_recovery(source: str | None) -> Recovery | None:
    """The recovery worth offering at start-up, if any.

    Parameters
    ----------
    source : str or None
        The file the app is about to open (None: none).

    Returns
    -------
    Recovery or None
        The recovery when it exists and is not stale: newer than ``source``'s modification
        time (or ``source`` is missing / not given) and with a design different from
        ``source``'s (a recovery equal to the file on disk has nothing to recover).
    """
    recovery = read_recovery()
    if recovery is None:
        return None
    if source is None:
        return recovery
    try:
        mtime = os.stat(source).st_mtime
    except OSError:
        return recovery
    if recovery.written_at <= mtime:
        return None
    try:
        on_disk = load_spec(source)
    except SpecError:
        return recovery
    return None if on_disk == recovery.spec else recovery


class Autosaver:
    """Throttled autosave to the recovery file.

    Parameters
    ----------
    interval : float
        Least seconds between two writes.
    clock : callable, optional
        Returns the time in seconds; default ``time.monotonic``.
    """

    def __init__(self, interval: float = 3.0, clock: Callable[[], float] | None = None) -> None:
        self.interval = interval
        self._clock = clock or time.monotonic
        self._last_write = -float("inf")
        self._last_spec: NoiseSpec | None = None
        self.writes = 0

    def update(self, spec: NoiseSpec, source: str | None, dirty: bool) -> bool:
        """Call every frame; writes when the design is dirty, changed and not written lately.

        Parameters
        ----------
        spec : NoiseSpec
            The current design.
        source : str or None
            Its file.
        dirty : bool
            Whether it has unsaved changes; a clean design removes the recovery file.

        Returns
        -------
        bool
            Whether the recovery file was written.
        """
        if not dirty:
            if self._last_spec is not None:
                clear_recovery()
                self._last_spec = None
            return False
        now = self._clock()
        if spec == self._last_spec or now - self._last_write < self.interval:
            return False
        try:
            write_recovery(spec, source)
        except OSError:
            return False  # best effort: never disturb the user over a cache file
        self._last_write = now
        self._last_spec = spec
        self.writes += 1
        return True


@dataclass(frozen=True)
class Preset:
    """A spec file in a preset folder.

    Attributes
    ----------
    path : Path
    spec : NoiseSpec or None
        The spec, or None when the file is not a valid spec.
    error : str or None
        The one-line :class:`SpecError` message when it is not.
    """

    path: Path
    spec: NoiseSpec | None
    error: str | None

    @property
    def name(self) -> str:
        """Display name: the spec's name, else the file stem."""
        return self.spec.name if self.spec is not None else self.path.stem


def default_presets_dir() -> Path:
    """The bundled presets' folder (``presets/`` of a checkout, ``designer/presets`` installed)."""
    return presets_folder()


def list_presets(folder: str | os.PathLike[str]) -> list[Preset]:
    """All ``*.json`` files of ``folder``, sorted by file name, each loaded (or its error).

    Parameters
    ----------
    folder : str or path-like
        A missing folder gives an empty list.

    Returns
    -------
    list of Preset
    """
    root = Path(folder)
    if not root.is_dir():
        return []
    presets: list[Preset] = []
    for path in sorted(root.glob("*.json")):
        try:
            presets.append(Preset(path, load_spec(path), None))
        except SpecError as error:
            presets.append(Preset(path, None, str(error)))
    return presets
