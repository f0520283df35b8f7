"""The house of the GUI's state, without a window: the A | B pieces of the preview (Tile
included), quitting with unsaved changes, the file-action table and the status line."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from designer.gui import file_actions, files
from designer.gui.actions import answer_quit, confirm_exit, quit_app
from designer.gui.app import make_session
from designer.gui.browser import FileFilter
from designer.gui.compare import FULL_UV, compare_pieces
from designer.gui.file_actions import FileAction
from designer.gui.preview import tile_rects
from designer.gui.shortcuts import shortcut_text
from designer.gui.state import apply_edit
from designer.spec import replace


@pytest.fixture(autouse=True)
def state_dir(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    folder = tmp_path / "state"
    monkeypatch.setenv(files.STATE_DIR_ENV, str(folder))
    return folder


# -- the A | B split over the Tile view ------------------------------------------------------


def test_split_over_tiles_shows_b_right_of_the_line() -> None:
    tiles = tile_rects(0.0, 0.0, 100.0, 2)  # four 50-pixel copies
    uv_b = (0.1, 0.2, 0.9, 0.8)
    pieces = compare_pieces(tiles, "split", 25.0, uv_b)
    b_pieces = [p for p in pieces if p.side == "b"]
    a_pieces = [p for p in pieces if p.side == "a"]
    # Both rows: the left copy is cut at x = 25, the right copy is all B.
    assert sorted(p.rect for p in a_pieces) == [(0.0, 0.0, 25.0, 50.0), (0.0, 50.0, 25.0, 100.0)]
    assert sorted(p.rect for p in b_pieces) == [
        (25.0, 0.0, 50.0, 50.0),
        (25.0, 50.0, 50.0, 100.0),
        (50.0, 0.0, 100.0, 50.0),
        (50.0, 50.0, 100.0, 100.0),
    ]
    # Each copy shows the whole image: a cut copy shows half of A's and half of B's part.
    assert {p.uv for p in b_pieces if p.rect[0] == 50.0} == {uv_b}
    assert {p.uv for p in a_pieces} == {(0.0, 0.0, 0.5, 1.0)}
    assert {p.uv for p in b_pieces if p.rect[0] == 25.0} == {(0.5, 0.2, 0.9, 0.8)}


def test_pieces_of_a_and_b_alone_and_of_one_square() -> None:
    square = [(10.0, 10.0, 110.0, 110.0)]
    assert [(p.side, p.uv) for p in compare_pieces(square, "a", 60.0, (0, 0, 1, 1))] == [
        ("a", FULL_UV)
    ]
    tiles = tile_rects(0.0, 0.0, 100.0, 2)
    assert {p.side for p in compare_pieces(tiles, "b", 50.0, FULL_UV)} == {"b"}
    halves = compare_pieces(square, "split", 60.0, FULL_UV)
    assert [(p.side, p.rect) for p in halves] == [
        ("a", (10.0, 10.0, 60.0, 110.0)),
        ("b", (60.0, 10.0, 110.0, 110.0)),
    ]


# -- quitting with unsaved changes -----------------------------------------------------------


def _dirty_session() -> object:
    session = make_session(None)
    state = session.state
    apply_edit(state, replace(state.spec, seed=state.spec.seed + 1), "seed")
    assert state.dirty
    return session


def test_quit_with_nothing_unsaved_does_not_ask() -> None:
    session = make_session(None)
    assert confirm_exit(session)
    assert not session.quit.asked


def test_quit_and_the_close_button_ask_with_unsaved_changes() -> None:
    session = _dirty_session()
    assert not confirm_exit(session)  # the close button: the window stays
    assert session.quit.asked
    answer_quit(session, "cancel")
    assert not session.quit.asked and session.state.dirty
    quit_app(session)  # File > Quit asks too (and exits nothing meanwhile)
    assert session.quit.asked


def test_save_answer_without_a_file_opens_save_as_and_quits_after_it() -> None:
    session = _dirty_session()
    quit_app(session)
    answer_quit(session, "save")  # no file yet: Save As opens; nothing exits yet
    assert session.dialog.mode == "save_as" and session.dialog.open_requested
    assert session.quit.after_save


def test_discard_drops_the_recovery_file(tmp_path: Path) -> None:
    from designer.gui.app import before_exit

    session = _dirty_session()
    files.write_recovery(session.state.spec, None)
    session.quit.discard = True  # what answer_quit(session, "discard") sets before exiting
    assert confirm_exit(session)  # the exit it requests is not asked again
    before_exit(session)
    assert files.read_recovery() is None
    kept = _dirty_session()  # without Discard the last design is kept for the next start
    before_exit(kept)
    assert files.read_recovery() is not None


# -- the file-action table -------------------------------------------------------------------


NOTES = FileFilter("Notes (*.txt)", (".txt",), save=True, default_extension=".txt")


def _notes_row(written: list[str]) -> FileAction:
    def run(session: Any, path: str) -> bool:
        written.append(path)
        return True

    return FileAction(
        "export_notes", "Export Notes...", "Export notes", NOTES, lambda s: "notes.txt", run, "x"
    )


def test_every_file_action_is_one_row_in_the_menu() -> None:
    modes = [row.mode for row in file_actions.FILE_ACTIONS]
    assert len(modes) == len(set(modes))
    assert [row.mode for _, rows in file_actions.menu_groups() for row in rows] == modes
    assert {"open", "save_as", "export_image", "export_texture_set", "import_image"} <= set(modes)
    for row in file_actions.FILE_ACTIONS:  # the keys shown beside an item are a SHORTCUTS row
        assert not row.shortcut or shortcut_text(row.shortcut)


def test_the_guide_lists_the_file_menu_as_drawn() -> None:
    """docs/guide/mouse-and-keys.md names the File menu's items in the menu's order: the rows
    of FILE_ACTIONS by section, Recent after Open, Save before Save As, Quit last (as
    ``app._file_menu`` draws them)."""
    import re

    drawn: list[str] = []
    for _, rows in file_actions.menu_groups():
        for row in rows:
            if row.mode == "save_as":
                drawn.append("Save")
            drawn.append(row.title.removesuffix("..."))
            if row.mode == "open":
                drawn.append("Recent")
    drawn.append("Quit")
    guide = (Path(__file__).parents[2] / "docs" / "guide" / "mouse-and-keys.md").read_text()
    found = re.search(r"\*File\* \(([^)]*)\)", guide)
    assert found is not None, "the guide does not list the File menu"
    listed = [item.strip() for item in " ".join(found.group(1).split()).split(",")]
    assert listed == drawn


def test_a_row_added_shows_in_the_menu_the_browser_and_runs(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from designer.gui.dialogs import start_browser

    written: list[str] = []
    row = _notes_row(written)
    monkeypatch.setattr(file_actions, "FILE_ACTIONS", (*file_actions.FILE_ACTIONS, row))
    assert file_actions.menu_groups()[-1] == ("x", [row])  # its own menu section
    (tmp_path / "a.txt").write_text("")
    (tmp_path / "b.json").write_text("{}")
    (tmp_path / "sub").mkdir()
    monkeypatch.chdir(tmp_path)
    session = make_session(None)
    file_actions.open_prompt(session, "export_notes")
    assert session.dialog.mode == "export_notes" and session.dialog.open_requested
    browser = start_browser(session)
    assert [e.name for e in browser.entries] == ["sub", "a.txt"]  # the row's file type
    assert browser.name == "notes.txt"
    assert browser.file_filter == NOTES
    browser.type_name("mine")
    outcome = browser.enter()
    assert outcome.path == tmp_path / "mine.txt"  # the row's default extension
    assert file_actions.run_action(session, "export_notes", str(outcome.path))
    assert written == [str(tmp_path / "mine.txt")]


def test_an_unknown_action_is_refused_not_raised() -> None:
    session = make_session(None)
    assert not file_actions.run_action(session, "no_such_action", "/tmp/x")
    assert "no file action" in session.state.status
    with pytest.raises(KeyError):
        file_actions.open_prompt(session, "no_such_action")


# -- one status line, written only by notify; the spec derived from the history --------------

GUI = Path(__file__).resolve().parents[2] / "designer" / "gui"


def test_only_notify_writes_the_status_line() -> None:
    """No module of the GUI assigns a status (``x.status = ...``, ``x.status_kind``, the
    Status's own fields, or a new ``status_bar``) except :meth:`Status.notify` itself."""
    import ast

    offenders = []
    for path in sorted(GUI.rglob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        writers = {
            id(node)
            for cls in ast.walk(tree)
            if isinstance(cls, ast.ClassDef) and cls.name == "Status"
            for func in cls.body
            if isinstance(func, ast.FunctionDef) and func.name in ("notify", "__init__")
            for node in ast.walk(func)
        }
        for node in ast.walk(tree):
            targets: list[ast.expr] = []
            if isinstance(node, ast.Assign):
                targets = list(node.targets)
            elif isinstance(node, ast.AugAssign | ast.AnnAssign):
                targets = [node.target]
            for target in targets:
                for sub in ast.walk(target):
                    if (
                        isinstance(sub, ast.Attribute)
                        and sub.attr in ("status", "status_kind", "status_bar", "_text", "_kind")
                        and id(sub) not in writers
                    ):
                        offenders.append(f"{path.name}:{node.lineno} {ast.unparse(target)}")
    assert offenders == []


def test_status_is_read_only_and_notify_checks_the_kind() -> None:
    session = make_session(None)
    session.notify("saved x", "done")
    assert session.state.status == "saved x" and session.state.status_bar.kind == "done"
    with pytest.raises(AttributeError):
        session.state.status = "written around notify"  # type: ignore[misc]
    with pytest.raises(ValueError, match="status kind 'loud'"):
        session.notify("x", "loud")
    assert session.state.status == "saved x"


def test_the_spec_is_the_historys_current_entry() -> None:
    from designer.gui.state import redo, undo

    session = make_session(None)
    state = session.state
    first = state.spec
    apply_edit(state, replace(first, seed=first.seed + 7), "seed")
    assert state.spec is state.history.current and state.spec.seed == first.seed + 7
    assert undo(state) and state.spec == first
    assert redo(state) and state.spec.seed == first.seed + 7
    with pytest.raises(AttributeError):
        state.spec = first  # type: ignore[misc]


# -- one DesignView pipeline for A and B -----------------------------------------------------


def test_a_and_b_views_go_through_the_same_steps() -> None:
    """``update_view`` gives B's view (the same design, the same image) the same measured and
    expected spectra and fidelity as A's, in B's own textures."""
    import time

    from designer.api import render
    from designer.gui.frame import show_image, update_view
    from designer.gui.jobs import expected_spectrum, measure_coloured
    from designer.gui.worker import LatestWorker

    session = make_session(None)
    state, workers = session.state, session.workers
    workers.measure = LatestWorker(measure_coloured, "test-measure")
    workers.expected = LatestWorker(expected_spectrum, "test-expected")
    workers.compare_measure = LatestWorker(measure_coloured, "test-measure-b")
    workers.compare_expected = LatestWorker(expected_spectrum, "test-expected-b")
    try:
        spec, window, size = state.spec, state.shown_window, session.a.scheduler.full
        image = render(spec, size, size, window, backend="cpu")
        scheduler = session.a.scheduler
        for _ in range(100):  # a draft, then the full render once the design is still
            request = scheduler.want((spec, window), dragging=False, finished=False)
            if request is not None:
                scheduler.shown(request)
            if scheduler.is_final:
                break
            time.sleep(0.02)
        assert scheduler.is_final  # A is still: B's figures may be asked for
        session.compare.hold(spec)
        a_view, b_view = session.a.view, session.compare.view
        for view in (a_view, b_view):
            show_image(session, view, spec, window, image)
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and (a_view.fidelity is None or b_view.fidelity is None):
            update_view(session, a_view, spec)
            update_view(session, b_view, spec)
            time.sleep(0.05)
        assert a_view.fidelity is not None and b_view.fidelity == a_view.fidelity
        assert a_view.measured is not None and b_view.measured is not None
        assert a_view.measured[:3] == b_view.measured[:3] == b_view.spectrum_key()
        assert a_view.texture("fft_measured") == "fft_measured"
        assert b_view.texture("fft_measured") == "fft_measured_b"
        assert (a_view.key, b_view.key) == ((spec, window, size, False),) * 2
    finally:
        workers.stop()


def test_a_b_render_that_fails_is_reported_once_not_retried() -> None:
    import time

    from designer.gui.frame import update_compare
    from designer.gui.jobs import PreviewJob
    from designer.gui.worker import LatestWorker

    calls: list[PreviewJob] = []

    def failing(job: PreviewJob) -> Any:
        calls.append(job)
        raise RuntimeError("no renderer")

    session = make_session(None)
    state, scheduler = session.state, session.a.scheduler
    session.workers.compare = LatestWorker(failing, "test-b-render")
    try:
        for _ in range(100):  # A's full preview on screen: B may render
            request = scheduler.want((state.spec, state.shown_window), False, False)
            if request is not None:
                scheduler.shown(request)
            if scheduler.is_final:
                break
            time.sleep(0.02)
        session.compare.hold(replace(state.spec, seed=state.spec.seed + 1))
        for _ in range(40):
            update_compare(session)
            time.sleep(0.02)
        assert len(calls) == 1
        assert "B: render failed" in session.state.status
        assert session.state.status_bar.kind == "error"
        assert session.compare.view.image is None and session.compare.view.error
    finally:
        session.workers.stop()
