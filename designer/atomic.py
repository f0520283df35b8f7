"""Atomic file writes: a reader sees the old file or the new one, never half of either.

Every file the tool writes (specs, the schema, images, gallery pages, the GUI's recovery file)
goes through here: it is written to a temporary file beside the destination (same directory,
so the rename cannot cross file systems; same extension, so writers that go by it still
work), flushed to disk, given the destination's permissions (or the umask's for a new file)
and renamed over it; the directory is then synced so that the rename itself survives a crash
(best effort). On any error the temporary file is removed and the destination is untouched.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator

__all__ = ["atomic_output", "commit", "staged", "write_bytes", "write_text"]


def _file_mode(target: str) -> int:
    """Permissions for ``target``: its own if it exists, else 0o666 less the umask."""
    try:
        return os.stat(target).st_mode & 0o7777
    except OSError:
        umask = os.umask(0)
        os.umask(umask)
        return 0o666 & ~umask


def _sync_directory(directory: str) -> None:
    if os.name != "posix":
        return
    try:
        fd = os.open(directory, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


@contextlib.contextmanager
def staged(path: str | os.PathLike[str]) -> Iterator[str]:
    """Yield a new empty temporary file beside ``path``; remove it if the block fails.

    Use with :func:`commit` inside the block (several files can be staged and then committed
    together, all or nothing).

    Parameters
    ----------
    path : str or path-like
        The destination; its directory must exist.

    Yields
    ------
    temp : str
        ``.<stem>.<random>.tmp<suffix>`` in the destination's directory.

    Raises
    ------
    OSError
        If the temporary file cannot be created (e.g. the directory is missing or read-only).
    """
    target = os.path.realpath(os.fspath(path))
    directory, name = os.path.split(target)
    stem, suffix = os.path.splitext(name)
    fd, temp = tempfile.mkstemp(prefix=f".{stem}.", suffix=f".tmp{suffix}", dir=directory)
    os.close(fd)
    try:
        yield temp
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(temp)
        raise


def commit(temp: str, path: str | os.PathLike[str]) -> None:
    """Rename the finished ``temp`` over ``path`` with the destination's permissions.

    Parameters
    ----------
    temp : str
        A file from :func:`staged` (already written and closed).
    path : str or path-like
        The destination.
    """
    target = os.path.realpath(os.fspath(path))
    with open(temp, "rb") as handle:  # the data on disk before the name points at it
        os.fsync(handle.fileno())
    os.chmod(temp, _file_mode(target))
    os.replace(temp, target)
    _sync_directory(os.path.dirname(target))


@contextlib.contextmanager
def atomic_output(path: str | os.PathLike[str]) -> Iterator[str]:
    """Write a file atomically through a temporary path with the same extension.

    Yields a temporary path in ``path``'s directory; when the ``with`` block completes, the
    temporary file is renamed over ``path``, and on any exception it is removed (``path`` is
    then untouched).

    Parameters
    ----------
    path : str or path-like
        Destination; its directory must exist.

    Yields
    ------
    temp : str
        Where to write (the file exists, empty).

    Examples
    --------
    >>> with atomic_output("plot.png") as temp:  # doctest: +SKIP
    ...     figure.savefig(temp, format="png")
    """
    with staged(path) as temp:
        yield temp
        commit(temp, path)


def write_bytes(path: str | os.PathLike[str], data: bytes) -> None:
    """Write ``data`` to ``path`` atomically.

    Parameters
    ----------
    path : str or path-like
        Destination file; replaced only once ``data`` is completely written.
    data : bytes
        The file's content.
    """
    with atomic_output(path) as temp, open(temp, "wb") as handle:
        handle.write(data)


def write_text(path: str | os.PathLike[str], text: str) -> None:
    """Write ``text`` to ``path`` atomically, UTF-8 with ``\\n`` line ends.

    Parameters
    ----------
    path : str or path-like
        Destination file; replaced only once ``text`` is completely written.
    text : str
        The file's content.
    """
    write_bytes(path, text.encode("utf-8"))
