"""What menus, shortcuts and panels do to the session: files, undo/redo, exit, windows.

Each action reports through the session (status line or error popup) and never raises for a
user's mistake (a bad file, an unwritable path): the design is kept.
"""

from __future__ import annotations

from designer.gui import files
from designer.gui.session import DialogState, Session
from designer.gui.state import Edit, redo, remap_after_remove, remove_region, undo
from designer.gui.widgets import try_edit
from designer.spec import SpecError, load_spec, save_spec


def request_exit() -> None:
    from imgui_bundle import hello_imgui

    hello_imgui.get_runner_params().app_shall_exit = True


def remove_region_edit(session: Session, index: int) -> Edit | None:
    state = session.state
    edit = try_edit(session, lambda: remove_region(state.spec, index), f"remove region {index + 1}")
    if edit is not None:
        remap_after_remove(state, index)
    return edit


def open_file(session: Session, path: str) -> bool:
    """Open a spec file; on failure show the error and keep the current design."""
    try:
        spec = load_spec(path)
    except SpecError as error:
        session.show_error(str(error))
        return False
    state = session.state
    state.spec = spec
    state.history.reset(spec, saved=True)
    state.path = path
    state.selection = 0
    state.disabled_weights.clear()
    state.field_errors.clear()
    state.preview_window = None
    state.fit_canvas = True
    return True


def save_file(session: Session, path: str | None = None, export: bool = False) -> bool:
    """Save the design (atomically) to ``path`` or its own file.

    Parameters
    ----------
    session : Session
    path : str, optional
        Destination; default the design's file.
    export : bool
        Export a copy: the design's file and unsaved mark are left alone.
    """
    state = session.state
    target = path or state.path
    if target is None:
        session.dialog = DialogState("save_as", "", True)
        return False
    try:
        save_spec(state.spec, target)
    except OSError as error:
        session.show_error(f"{target}: cannot write: {error.strerror or error}")
        return False
    if not export:
        state.path = target
        state.history.mark_saved()
        files.clear_recovery()
    state.status = f"saved {target}"
    return True


def export_image(session: Session, path: str, size: int = 512) -> bool:
    """Render the design at ``size`` pixels and write it (PNG/EXR/TIFF by extension)."""
    from designer.api import render
    from designer.imageio import write_image

    state = session.state
    try:
        n = render(state.spec, size, size, state.shown_window, backend="cpu")
        write_image(path, n, state.spec)
    except Exception as error:  # unsupported extension, I/O or renderer failure
        session.show_error(f"{path}: {error}")
        return False
    state.status = f"exported {path}"
    return True


def undo_edit(session: Session) -> None:
    if not undo(session.state):
        session.state.status = "nothing to undo"


def redo_edit(session: Session) -> None:
    if not redo(session.state):
        session.state.status = "nothing to redo"


def open_material_panel() -> None:
    """Show and focus the (initially hidden) Material window from the next frame on."""
    from imgui_bundle import hello_imgui

    window = hello_imgui.get_runner_params().docking_params.dockable_window_of_name("Material")
    if window is not None:
        window.focus_window_at_next_frame = True
