"""Atomic file writes: a reader sees the old file or the new one, never half of either.

Every file the tool writes (specs, the schema, images, gallery pages, the GUI's recovery file)
goes through here: it is written to a temporary file beside the destination (same directory,
so the rename cannot cross file systems; same extension, so writers that go by it still
work), flushed to disk, given the destination's permissions (or the umask's for a new file)
and renamed over it; the directory is then synced so that the rename itself survives a crash
(best effort). On any error the temporary file is removed and the destination is untouched.

A process killed between the two steps (``kill -9``, a crash, power loss) leaves its
temporary file behind, never a half-written destination. Each temporary name records its
writer, ``.<stem>.<random>.<pid>@<host>.tmp<suffix>``, and the first time a process stages a
file in a directory it removes the temporary files there that a process of this host which no
longer runs left (:func:`remove_stale_temporaries`), so rerunning the command that was killed
cleans up after it. A live writer's temporary file, or one written on another host (a shared
output folder on a cluster), is never touched.

Test hook: with the environment variable ``GABOR_DESIGNER_TEST_PAUSE_AT=commit``, every
:func:`commit` writes ``paused at commit: TEMP -> PATH`` to stderr and stops the process
(``SIGSTOP``) with the temporary file complete and the destination not yet replaced (a commit
onto another staged file, as a writer inside :func:`staged` makes, does not stop), so that a
test can ``SIGKILL`` it at exactly that point (or ``SIGCONT`` it on to the next commit). Not
for use outside tests.
"""

from __future__ import annotations

import contextlib
import errno
import os
import re
import signal
import socket
import sys
import tempfile
from collections.abc import Iterator

__all__ = [
    "OUTPUT_ERRNOS",
    "PAUSE_VARIABLE",
    "atomic_output",
    "commit",
    "output_error_line",
    "remove_stale_temporaries",
    "staged",
    "write_bytes",
    "write_text",
]

PAUSE_VARIABLE = "GABOR_DESIGNER_TEST_PAUSE_AT"
"""Test hook (module docstring): ``commit`` stops the process before each rename."""

OUTPUT_ERRNOS = frozenset(
    code
    for code in (
        errno.ENOSPC,
        getattr(errno, "EDQUOT", None),
        errno.EROFS,
        errno.EACCES,
        errno.EPERM,
        errno.EFBIG,
    )
    if code is not None
)
"""``errno`` values that mean the output cannot be written at all (full disk or quota,
read-only file system, no permission, file too large): a batch stops at the first one."""

_TEMP_NAME = re.compile(r"^\..*\.[A-Za-z0-9_]+\.(?P<pid>[0-9]+)@(?P<host>[A-Za-z0-9-]+)\.tmp")
_swept_directories: set[str] = set()


def _host_tag() -> str:
    """This host's name as it appears in temporary names (letters, digits and ``-``)."""
    tag = re.sub(r"[^A-Za-z0-9-]", "-", socket.gethostname())[:48]
    return tag or "host"


def _running(pid: int) -> bool:
    """Whether a process ``pid`` exists on this host (a zombie counts: it is not reaped yet)."""
    if pid <= 0:
        return True  # not a writer's pid: leave the file alone
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # PermissionError: it runs, as another user
        return True
    return True


def remove_stale_temporaries(directory: str | os.PathLike[str]) -> list[str]:
    """Remove the temporary files in ``directory`` that a killed writer of this host left.

    Only names of the form :func:`staged` makes are considered, and of those only the ones
    whose writer (the pid and host in the name) is a process of this host that no longer
    exists. Errors (a vanished file, a read-only directory) are ignored.

    Parameters
    ----------
    directory : str or path-like

    Returns
    -------
    removed : list of str
        Paths of the files removed.
    """
    host, own = _host_tag(), os.getpid()
    removed: list[str] = []
    try:
        names = os.listdir(directory)
    except OSError:
        return removed
    for name in names:
        match = _TEMP_NAME.match(name)
        if match is None or match["host"] != host:
            continue
        pid = int(match["pid"])
        if pid == own or _running(pid):
            continue
        path = os.path.join(os.fspath(directory), name)
        with contextlib.suppress(OSError):
            os.unlink(path)
            removed.append(path)
    return removed


def output_error_line(error: OSError) -> str | None:
    """``PATH: reason`` for an error of :data:`OUTPUT_ERRNOS`, else None.

    Parameters
    ----------
    error : OSError
        As :func:`staged` lets it out (its ``filename`` is the destination, not the
        temporary file).

    Returns
    -------
    str or None
        One line naming the file and the reason (``out/a.png: No space left on device``).
    """
    if error.errno not in OUTPUT_ERRNOS:
        return None
    if error.filename is not None and error.strerror:
        return f"{os.fsdecode(error.filename)}: {error.strerror}"
    return " ".join(str(error).split())


def _pause_for_tests(temp: str, target: str) -> None:
    """The test hook of the module docstring."""
    if os.environ.get(PAUSE_VARIABLE, "") != "commit" or not hasattr(signal, "SIGSTOP"):
        return
    if _TEMP_NAME.match(os.path.basename(target)):  # a writer's file inside a staged one
        return
    sys.stderr.write(f"paused at commit: {temp} -> {target}\n")
    sys.stderr.flush()
    os.kill(os.getpid(), signal.SIGSTOP)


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
        ``.<stem>.<random>.<pid>@<host>.tmp<suffix>`` in the destination's directory. The
        first call for a directory in a process removes the temporary files there that dead
        processes of this host left (:func:`remove_stale_temporaries`).

    Raises
    ------
    OSError
        If the temporary file cannot be created (e.g. the directory is missing or read-only).
        An OSError from the block that names no file or the temporary file is given the
        destination as its ``filename`` (what a user can act on).
    """
    target = os.path.realpath(os.fspath(path))
    directory, name = os.path.split(target)
    stem, suffix = os.path.splitext(name)
    if directory not in _swept_directories:
        remove_stale_temporaries(directory)
        _swept_directories.add(directory)
    owner = f"{os.getpid()}@{_host_tag()}"
    fd, temp = tempfile.mkstemp(prefix=f".{stem}.", suffix=f".{owner}.tmp{suffix}", dir=directory)
    os.close(fd)
    try:
        yield temp
    except BaseException as error:
        with contextlib.suppress(OSError):
            os.unlink(temp)
        if isinstance(error, OSError) and error.filename in (None, temp) and error.strerror:
            error.filename = target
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
    _pause_for_tests(temp, target)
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
