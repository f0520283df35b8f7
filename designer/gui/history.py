"""Undo/redo history of specs, with coalescing of continuous edits.

Specs are immutable values, so the history simply stores them. Every edit pushes the new spec
with a label ("move region 2", "bandwidth", ...). A continuous gesture (a mouse drag on the
canvas, dragging a slider) passes a ``coalesce`` key: consecutive pushes with the same key
replace the newest entry instead of adding one, so the whole gesture is one undo step. Call
:meth:`History.seal` when the gesture ends (mouse released) so the next gesture with the same
key starts a new entry.

The "unsaved" state is derived by comparing the current spec with the one last marked saved
(:meth:`History.mark_saved`), so undoing back to the saved design clears the unsaved mark.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Generic, TypeVar

__all__ = ["Entry", "History"]

T = TypeVar("T")


@dataclass(frozen=True)
class Entry(Generic[T]):
    """One state in the history.

    Attributes
    ----------
    value : T
        The spec (any immutable, comparable value).
    label : str
        What the edit that produced it did.
    coalesce : str or None
        Key of the gesture it belongs to, while that gesture is open.
    """

    value: T
    label: str
    coalesce: str | None = None


class History(Generic[T]):
    """A linear undo/redo stack.

    Parameters
    ----------
    initial : T
        The starting value (undo never goes past it, except when the limit drops it).
    limit : int
        Most entries kept, the current one included (>= 2); the oldest go first.

    Examples
    --------
    >>> h = History("a")
    >>> h.push("b", "edit")
    True
    >>> h.undo()
    'a'
    >>> h.redo()
    'b'
    """

    def __init__(self, initial: T, limit: int = 200) -> None:
        if limit < 2:
            raise ValueError(f"limit: {limit} is out of range; allowed: >= 2")
        self.limit = limit
        self._entries: list[Entry[T]] = [Entry(initial, "start")]
        self._index = 0
        self._saved: T | None = initial
        self._has_saved = True

    # -- queries --------------------------------------------------------------------------------

    @property
    def current(self) -> T:
        """The value now shown."""
        return self._entries[self._index].value

    @property
    def can_undo(self) -> bool:
        """Whether :meth:`undo` has somewhere to go."""
        return self._index > 0

    @property
    def can_redo(self) -> bool:
        """Whether :meth:`redo` has somewhere to go."""
        return self._index < len(self._entries) - 1

    @property
    def undo_label(self) -> str | None:
        """Label of the edit :meth:`undo` would revert."""
        return self._entries[self._index].label if self.can_undo else None

    @property
    def redo_label(self) -> str | None:
        """Label of the edit :meth:`redo` would re-apply."""
        return self._entries[self._index + 1].label if self.can_redo else None

    @property
    def labels(self) -> list[str]:
        """Labels of all entries, oldest first."""
        return [entry.label for entry in self._entries]

    @property
    def index(self) -> int:
        """Position of the current entry in :attr:`labels`."""
        return self._index

    def __len__(self) -> int:
        return len(self._entries)

    @property
    def dirty(self) -> bool:
        """Whether the current value differs from the one last marked saved."""
        return not self._has_saved or self.current != self._saved

    # -- edits ----------------------------------------------------------------------------------

    def push(self, value: T, label: str, coalesce: str | None = None) -> bool:
        """Record a new value.

        Parameters
        ----------
        value : T
        label : str
            What the edit did.
        coalesce : str, optional
            Gesture key: if the newest entry carries the same (unsealed) key, it is replaced
            rather than a new entry added.

        Returns
        -------
        bool
            False when nothing was recorded because ``value`` equals the current value.
        """
        top = self._entries[self._index]
        if value == top.value:
            return False
        del self._entries[self._index + 1 :]  # a new edit drops the redo branch
        if coalesce is not None and top.coalesce == coalesce and self._index > 0:
            self._entries[self._index] = Entry(value, label, coalesce)
            if value == self._entries[self._index - 1].value:  # gesture came back: no-op
                del self._entries[self._index]
                self._index -= 1
            return True
        self._seal_top()
        self._entries.append(Entry(value, label, coalesce))
        self._index += 1
        overflow = len(self._entries) - self.limit
        if overflow > 0:
            del self._entries[:overflow]
            self._index -= overflow
        return True

    def _seal_top(self) -> None:
        top = self._entries[self._index]
        if top.coalesce is not None:
            self._entries[self._index] = Entry(top.value, top.label, None)

    def seal(self) -> None:
        """End the open gesture: the next push starts a new entry whatever its key."""
        self._seal_top()

    def undo(self) -> T | None:
        """Step back; returns the value now current, or None when there is nothing to undo."""
        self._seal_top()
        if not self.can_undo:
            return None
        self._index -= 1
        return self.current

    def redo(self) -> T | None:
        """Step forward; returns the value now current, or None when there is nothing to redo."""
        if not self.can_redo:
            return None
        self._index += 1
        return self.current

    def reset(self, value: T, saved: bool = True) -> None:
        """Forget everything and start again from ``value`` (after opening a file).

        Parameters
        ----------
        value : T
        saved : bool
            Whether ``value`` is what is on disk (so not dirty).
        """
        self._entries = [Entry(value, "open")]
        self._index = 0
        self._saved = value if saved else None
        self._has_saved = saved

    def mark_saved(self) -> None:
        """Record that the current value is what is on disk."""
        self._saved = self.current
        self._has_saved = True
