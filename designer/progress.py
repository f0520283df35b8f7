"""Progress bars of the batch commands (rich), which leave nothing behind when a command fails.

A failed command's stderr is its one ``error:`` line: a bar that stops because of an exception
is cleared (transient) instead of leaving its last frame, which rich would otherwise print
once more when stderr is not a terminal. A bar that completes stays, as before.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator
from typing import Any

from rich.progress import Progress, ProgressColumn

__all__ = ["progress_bar"]


@contextlib.contextmanager
def progress_bar(*columns: str | ProgressColumn, **options: Any) -> Iterator[Progress]:
    """A :class:`rich.progress.Progress` that clears itself when its block raises.

    Parameters
    ----------
    *columns : str or rich.progress.ProgressColumn
        As for :class:`~rich.progress.Progress`.
    **options
        Keyword arguments of :class:`~rich.progress.Progress` (``console``, ``disable``, ...).

    Yields
    ------
    rich.progress.Progress
        Started; stopped when the block ends.
    """
    with Progress(*columns, **options) as bar:
        try:
            yield bar
        except BaseException:
            bar.live.transient = True
            raise
