"""Undo/redo history: order, redo branch, coalescing, limits, saved state."""

from __future__ import annotations

import pytest

from designer.gui.history import History


def test_undo_redo_walk() -> None:
    h = History("a")
    assert not h.can_undo and not h.can_redo
    assert h.push("b", "edit b")
    assert h.push("c", "edit c")
    assert h.current == "c"
    assert h.undo_label == "edit c"
    assert h.undo() == "b"
    assert h.redo_label == "edit c"
    assert h.undo() == "a"
    assert h.undo() is None
    assert h.current == "a"
    assert h.redo() == "b"
    assert h.redo() == "c"
    assert h.redo() is None


def test_push_of_same_value_records_nothing() -> None:
    h = History("a")
    assert not h.push("a", "noop")
    assert len(h) == 1


def test_new_edit_drops_redo_branch() -> None:
    h = History("a")
    h.push("b", "b")
    h.undo()
    h.push("x", "x")
    assert not h.can_redo
    assert h.labels == ["start", "x"]


def test_coalescing_makes_one_entry_per_gesture() -> None:
    h = History(0)
    for value in range(1, 20):
        h.push(value, "drag", coalesce="drag region 0")
    assert len(h) == 2
    assert h.current == 19
    assert h.undo() == 0


def test_seal_ends_the_gesture() -> None:
    h = History(0)
    h.push(1, "drag", coalesce="k")
    h.push(2, "drag", coalesce="k")
    h.seal()
    h.push(3, "drag", coalesce="k")
    h.push(4, "drag", coalesce="k")
    assert h.labels == ["start", "drag", "drag"]
    assert h.undo() == 2
    assert h.undo() == 0


def test_different_keys_do_not_coalesce() -> None:
    h = History(0)
    h.push(1, "a", coalesce="a")
    h.push(2, "b", coalesce="b")
    assert len(h) == 3


def test_gesture_back_to_start_is_dropped() -> None:
    h = History(0)
    h.push(1, "drag", coalesce="k")
    h.push(0, "drag", coalesce="k")
    assert len(h) == 1 and not h.can_undo


def test_undo_seals_the_gesture() -> None:
    h = History(0)
    h.push(1, "a", coalesce="k")
    h.push(2, "a", coalesce="k")
    h.undo()
    h.push(5, "a", coalesce="k")
    assert h.labels == ["start", "a"]
    assert h.current == 5 and h.undo() == 0


def test_limit_drops_oldest() -> None:
    h = History(0, limit=5)
    for value in range(1, 11):
        h.push(value, f"v{value}")
    assert len(h) == 5
    values = []
    while (v := h.undo()) is not None:
        values.append(v)
    assert values == [9, 8, 7, 6]
    assert h.current == 6


def test_limit_must_allow_an_undo() -> None:
    with pytest.raises(ValueError, match="limit"):
        History(0, limit=1)


def test_dirty_follows_saved_value() -> None:
    h = History("a")
    assert not h.dirty
    h.push("b", "b")
    assert h.dirty
    h.undo()
    assert not h.dirty  # back at what is on disk
    h.redo()
    h.mark_saved()
    assert not h.dirty
    h.undo()
    assert h.dirty


def test_reset() -> None:
    h = History("a")
    h.push("b", "b")
    h.reset("z", saved=False)
    assert h.current == "z" and not h.can_undo and h.dirty
    h.reset("y")
    assert not h.dirty
