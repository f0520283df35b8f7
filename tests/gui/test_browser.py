"""The file browser's logic, File > Recent and the drop classification (no window)."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from designer.gui import browser as br
from designer.gui import recent
from designer.gui.files import STATE_DIR_ENV


@pytest.fixture(autouse=True)
def state_dir(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    folder = tmp_path / "state"
    monkeypatch.setenv(STATE_DIR_ENV, str(folder))
    return folder


@pytest.fixture
def tree(tmp_path: Path) -> Path:
    """A folder with sub-folders, specs, images and other files, with distinct sizes/times."""
    root = tmp_path / "work"
    (root / "b-folder").mkdir(parents=True)
    (root / "A-folder").mkdir()
    (root / ".hidden").mkdir()
    files = {"zeta.json": 30, "Alpha.json": 10, "mid.json": 20, "noise.png": 5, "n.EXR": 7}
    for index, (name, size) in enumerate(files.items()):
        path = root / name
        path.write_bytes(b"x" * size)
        os.utime(path, (1_000_000 + index, 1_000_000 + index))
    (root / "notes.txt").write_text("x")
    return root


def names(entries: list[br.Entry]) -> list[str]:
    return [e.name for e in entries]


def test_folders_first_then_the_actions_type_by_name(tree: Path) -> None:
    listed = br.list_folder(tree, br.FILTERS["open"])
    assert names(listed) == ["A-folder", "b-folder", "Alpha.json", "mid.json", "zeta.json"]
    assert [e.is_dir for e in listed] == [True, True, False, False, False]
    images = br.list_folder(tree, br.FILTERS["export_image"])
    assert names(images) == ["A-folder", "b-folder", "n.EXR", "noise.png"]  # case-blind suffix
    assert "notes.txt" in names(br.list_folder(tree, br.ALL_FILES))
    assert ".hidden" in names(br.list_folder(tree, br.ALL_FILES, show_hidden=True))


def test_sorting_by_size_and_time_keeps_folders_first(tree: Path) -> None:
    spec = br.FILTERS["open"]
    by_size = br.list_folder(tree, spec, sort="size")
    assert names(by_size)[2:] == ["Alpha.json", "mid.json", "zeta.json"]  # 10, 20, 30 bytes
    by_time = br.list_folder(tree, spec, sort="modified", descending=True)
    assert names(by_time)[2:] == ["mid.json", "Alpha.json", "zeta.json"]  # newest first
    assert all(e.is_dir for e in by_time[:2])
    with pytest.raises(ValueError, match="sort: 'colour'; allowed: name, size, modified"):
        br.list_folder(tree, spec, sort="colour")


def test_shader_filter_follows_the_target(tree: Path) -> None:
    (tree / "a.glsl").write_text("")
    (tree / "b.shadertoy.glsl").write_text("")
    (tree / "c.html").write_text("")
    files_of = {
        target: [e.name for e in br.list_folder(tree, br.filter_for("export_shader", target))][2:]
        for target in ("glsl", "shadertoy", "webgl")
    }
    assert files_of == {
        "glsl": ["a.glsl", "b.shadertoy.glsl"],
        "shadertoy": ["b.shadertoy.glsl"],
        "webgl": ["c.html"],
    }


def test_every_export_target_has_its_file_type(tree: Path) -> None:
    from designer.export import TARGETS

    for target in TARGETS:
        chosen = br.filter_for("export_shader", target.name)
        assert chosen is br.FILTERS[f"export_shader:{target.name}"]
        assert chosen.default_extension == target.suffix
    (tree / "d.osl").write_text("")
    (tree / "e.mtlx").write_text("")
    names_of = [e.name for e in br.list_folder(tree, br.filter_for("export_shader", "mtlx"))]
    assert names_of[2:] == ["e.mtlx"]


def test_keyboard_navigation_opens_folders_and_goes_back_up(tree: Path) -> None:
    (tree / "b-folder" / "inner.json").write_text("{}")
    b = br.Browser("open", tree)
    b.key("down")  # A-folder
    b.key("down")  # b-folder
    assert b.entries[b.selected or 0].name == "b-folder" and b.focus == "list"
    assert b.key("enter").kind == "navigated"
    assert b.folder == tree / "b-folder"
    assert names(b.entries) == ["inner.json"]
    b.key("down")
    assert b.name == "inner.json"  # a file's name fills the name field
    outcome = b.key("enter")
    assert outcome == br.Outcome("accept", tree / "b-folder" / "inner.json")
    b.type_name("")
    assert b.key("backspace").kind == "navigated"  # empty name: Backspace goes up
    assert b.folder == tree
    assert b.entries[b.selected or 0].name == "b-folder"  # the folder left is selected
    b.type_name("x")
    assert b.key("backspace").kind == "none"  # with text, Backspace edits the name
    assert b.folder == tree


def test_typed_names_open_folders_or_choose_paths(tree: Path) -> None:
    b = br.Browser("open", tree)
    b.type_name("A-folder")
    assert b.enter().kind == "navigated" and b.folder == tree / "A-folder" and b.name == ""
    b.type_name("../zeta.json")
    assert b.enter() == br.Outcome("accept", tree / "zeta.json")
    b.type_name(str(tree / "mid.json"))  # absolute paths work from anywhere
    assert b.enter() == br.Outcome("accept", tree / "mid.json")
    assert br.Browser("open", tree).enter().kind == "none"  # nothing typed or selected


def test_save_confirms_before_replacing_and_adds_the_extension(tree: Path) -> None:
    b = br.Browser("save_as", tree, "new-design")
    assert b.enter() == br.Outcome("accept", tree / "new-design.json")
    b.type_name("zeta.json")
    assert b.enter() == br.Outcome("confirm", tree / "zeta.json")
    assert b.pending == tree / "zeta.json"
    assert b.confirm(False).kind == "none" and b.pending is None  # Keep: back to the browser
    b.enter()
    assert b.confirm(True) == br.Outcome("accept", tree / "zeta.json")
    # Opening never asks; an image export keeps the extension typed.
    assert br.Browser("open", tree, "zeta.json").enter().kind == "accept"
    shot = br.Browser("export_image", tree, "noise.exr").enter()
    assert shot == br.Outcome("accept", tree / "noise.exr")


def test_directory_picker(tree: Path) -> None:
    b = br.Browser("export_texture_set", tree, "maps")
    assert "notes.txt" in names(b.entries)  # files shown for orientation
    assert b.enter() == br.Outcome("accept", tree / "maps")  # a new folder
    b.type_name("")
    assert b.enter() == br.Outcome("confirm", tree)  # the folder shown holds files: ask
    empty = br.Browser("export_texture_set", tree / "A-folder")
    assert empty.enter() == br.Outcome("accept", tree / "A-folder")
    b.select(names(b.entries).index("zeta.json"))
    assert b.name == ""  # a file does not become the folder's name


def test_directory_picker_type_lists_only_folders(tree: Path) -> None:
    """Export Texture Set's type, *Folders*, lists no files (it listed the specs); the
    browser opens on *All files*, which shows them (greyed when drawn) for orientation."""
    assert br.list_folder(tree, br.FILTERS["export_texture_set"]) == [
        e for e in br.list_folder(tree, br.ALL_FILES) if e.is_dir
    ]
    b = br.Browser("export_texture_set", tree, "maps")
    assert b.show_all and "zeta.json" in names(b.entries)
    b.show_all = False
    b.refresh()
    assert names(b.entries) == ["A-folder", "b-folder"]
    assert b.enter() == br.Outcome("accept", tree / "maps")


def test_last_folder_per_action_is_remembered(tree: Path, state_dir: Path) -> None:
    assert br.start_folder("open", None) == Path.cwd()
    assert br.start_folder("open", str(tree / "zeta.json")) == tree  # the design's folder
    br.remember_folder("open", tree / "b-folder")
    br.remember_folder("export_image", tree / "A-folder")
    assert br.start_folder("open", str(tree / "zeta.json")) == tree / "b-folder"
    assert br.start_folder("export_image", None) == tree / "A-folder"
    assert (state_dir / "browser.json").is_file()
    (tree / "A-folder").rmdir()  # a remembered folder that is gone is skipped
    assert br.start_folder("export_image", None) == Path.cwd()
    (state_dir / "browser.json").write_text("{broken")
    assert br.read_last_folders() == {}


def test_file_kind_of_drops() -> None:
    assert br.file_kind("/a/b/design.JSON") == "spec"
    assert [br.file_kind(f"x{e}") for e in (".png", ".tif", ".exr", ".jpg")] == ["image"] * 4
    assert br.file_kind("notes.txt") == "other" and br.file_kind("Makefile") == "other"


def test_recent_keeps_ten_newest_first_and_marks_missing(tmp_path: Path, state_dir: Path) -> None:
    assert recent.read_recent() == []
    paths = [tmp_path / f"d{i}.json" for i in range(12)]
    for path in paths:
        path.write_text("{}")
        recent.add_recent(path)
    recent.add_recent(paths[5])  # again: moves to the top, no duplicate
    listed = [Path(r.path) for r in recent.read_recent()]
    assert listed == [
        paths[5],
        paths[11],
        paths[10],
        paths[9],
        paths[8],
        paths[7],
        paths[6],
        paths[4],
        paths[3],
        paths[2],
    ]
    paths[11].unlink()
    flags = {Path(r.path): r.exists for r in recent.read_recent()}
    assert flags[paths[11]] is False and flags[paths[5]] is True
    assert (state_dir / "recent.json").is_file()
    recent.add_recent("relative.json")  # stored absolute
    assert recent.read_recent()[0].path == os.path.abspath("relative.json")
    (state_dir / "recent.json").write_text('{"format": "other"}')
    assert recent.read_recent() == []


def test_drop_opens_a_spec_as_one_undo_step_and_refuses_other_files(tmp_path: Path) -> None:
    from designer.gui.actions import drop_files
    from designer.gui.session import Session
    from designer.gui.state import AppState, undo
    from designer.spec import load_spec, replace, save_spec

    base = load_spec(Path(__file__).resolve().parents[2] / "presets" / "default.json")
    session = Session(state=AppState.new(base, path=None))
    other = replace(base, name="dropped", seed=7)
    dropped = tmp_path / "dropped.json"
    save_spec(other, dropped)
    assert drop_files(session, [str(dropped), str(tmp_path / "second.json")])
    assert session.state.spec == other
    assert session.state.history.undo_label == "open dropped.json"
    assert session.state.status_bar.kind == "done" and str(dropped) in session.state.status
    assert "first of 2 files" in session.state.status
    assert recent.read_recent()[0].path == str(dropped)
    assert undo(session.state) and session.state.spec == base

    assert not drop_files(session, [str(tmp_path / "notes.txt")])
    assert session.state.status.startswith("refused: notes.txt: not a spec (.json) or an image")
    assert session.state.status_bar.kind == "refused" and session.state.error is None
    bad = tmp_path / "bad.json"
    bad.write_text('{"format": "gabor-noise-spec", "version": 1, "name": "x", "regions": []}')
    assert not drop_files(session, [str(bad)])
    assert session.state.status.startswith(f"refused: {bad}")  # names the file and the field
    assert "regions" in (session.state.error or "")
    assert session.state.spec == base
    with pytest.raises(ValueError, match="status kind 'loud'"):
        session.notify("x", "loud")


def test_where_each_prompt_starts(tree: Path) -> None:
    from designer.gui.dialogs import start_browser
    from designer.gui.session import DialogState, Session
    from designer.gui.state import AppState
    from designer.spec import load_spec

    spec = load_spec(Path(__file__).resolve().parents[2] / "presets" / "default.json")
    session = Session(state=AppState.new(spec, path=str(tree / "zeta.json")))
    session.dialog = DialogState("save_as", str(tree / "zeta.json"), True)
    b = start_browser(session)
    assert (b.folder, b.name) == (tree, "zeta.json")  # the design's folder and file name
    session.dialog = DialogState("export_json", "", True)
    assert start_browser(session).name == "default.json"  # from the spec's name
    session.dialog = DialogState("open", str(tree / "b-folder" / ".." / "mid.json"), True)
    b = start_browser(session)  # File > Recent with unsaved changes: on that file
    assert (b.folder, b.name) == (tree, "mid.json")
    br.remember_folder("open", tree / "A-folder")
    session.dialog = DialogState("open", "", True)
    assert start_browser(session).folder == tree / "A-folder"
