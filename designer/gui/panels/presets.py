"""The Presets panel: the preset folder with thumbnails; loading is an undoable edit."""

from __future__ import annotations

from pathlib import Path

from designer.gui import files
from designer.gui.jobs import THUMB_SIZE
from designer.gui.session import Session
from designer.gui.state import Edit
from designer.spec import SpecError, load_spec


def gui_presets(session: Session) -> Edit | None:
    """Preset browser over the presets folder, with thumbnails."""
    from imgui_bundle import imgui

    imgui.text_disabled(str(session.presets_dir))
    imgui.same_line()
    if imgui.small_button("Rescan"):
        session.presets_requested = False
    edit: Edit | None = None
    presets = session.presets
    # Only the rows in view are submitted (every row is one thumbnail high): a folder of many
    # presets costs the same per frame as the few on screen.
    clipper = imgui.ListClipper()
    clipper.begin(len(presets))
    while clipper.step():
        for preset in presets[clipper.display_start : clipper.display_end]:
            edit = _preset_row(session, preset) or edit
    clipper.end()
    return edit


def _preset_row(session: Session, preset: files.Preset) -> Edit | None:
    """One row: thumbnail, *Load* button, the preset's name (or *invalid*)."""
    from imgui_bundle import imgui

    edit: Edit | None = None
    imgui.push_id(str(preset.path))
    ref = session.gl.ref(f"thumb:{preset.path}")
    if ref is not None:
        imgui.image(ref, imgui.ImVec2(THUMB_SIZE, THUMB_SIZE))
    else:
        imgui.dummy(imgui.ImVec2(THUMB_SIZE, THUMB_SIZE))
    imgui.same_line()
    imgui.begin_group()
    if imgui.button(f"Load {preset.path.name}"):
        edit = _load_preset(session, preset.path)
    if preset.error is not None:
        imgui.text_colored(imgui.ImVec4(1, 0.45, 0.4, 1), "invalid")
    else:
        imgui.text_disabled(preset.name)
    imgui.end_group()
    imgui.pop_id()
    return edit


def _load_preset(session: Session, path: Path) -> Edit | None:
    """Load a preset as an undoable edit; a bad file shows the error popup."""
    try:
        spec = load_spec(path)
    except SpecError as error:
        session.show_error(str(error))
        return None
    session.state.fit_canvas = True
    session.state.selection = 0
    return Edit(spec, f"load preset {path.name}")
