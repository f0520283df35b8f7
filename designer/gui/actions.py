"""What menus, shortcuts and panels do to the session: files, undo/redo, exit, windows.

Each action reports through the session and never raises for a user's mistake (a bad file, an
unwritable path): the design is kept. What happened goes to the status bar through
:meth:`Session.notify` (``saved PATH``, ``exported ... to PATH``, ``refused: reason``); a refusal
also opens the error popup (:meth:`Session.refuse`).
"""

from __future__ import annotations

import os
from collections.abc import Callable

from designer.gui import files
from designer.gui.browser import IMAGE_IMPORT_EXTENSIONS, file_kind
from designer.gui.recent import add_recent
from designer.gui.session import DialogState, Session
from designer.gui.shortcuts import shortcut_text
from designer.gui.state import Edit, redo, remap_after_remove, remove_region, undo
from designer.gui.variation import save_painted_maps
from designer.gui.widgets import try_edit
from designer.spec import NoiseSpec, SpecError, load_spec, save_spec


def request_exit() -> None:
    """End the app now (no question asked: automation, or after the user answered)."""
    from imgui_bundle import hello_imgui

    hello_imgui.get_runner_params().app_shall_exit = True


def confirm_exit(session: Session) -> bool:
    """Whether a user's request to quit (File > Quit, the window's close button, Alt+F4) may
    end the app now: yes with nothing unsaved; else no, and the Save / Discard / Cancel
    question opens (:func:`designer.gui.dialogs.gui_popups`). hello_imgui calls it as
    ``callbacks.confirm_exit``; programmatic exits (``--frames``, the tests) do not ask."""
    if not session.state.dirty or session.quit.discard:
        return True
    session.quit.asked = True
    return False


def quit_app(session: Session) -> None:
    """File > Quit: exit, asking first when the design has unsaved changes."""
    if confirm_exit(session):
        request_exit()


def answer_quit(session: Session, answer: str) -> None:
    """The answer to the unsaved-changes question: ``"save"`` (then quit; without a file the
    Save As browser opens and quits once it has saved), ``"discard"`` (quit, the changes and
    the recovery file dropped) or ``"cancel"`` (keep working)."""
    quit = session.quit
    quit.asked = False
    if answer == "save":
        if session.state.path is None:
            quit.after_save = True
        if save_file(session):
            request_exit()
    elif answer == "discard":
        quit.discard = True
        request_exit()
    else:
        quit.after_save = False
        session.notify("quit cancelled; the design is kept")


def remove_region_edit(session: Session, index: int) -> Edit | None:
    state = session.state
    edit = try_edit(session, lambda: remove_region(state.spec, index), f"remove region {index + 1}")
    if edit is not None:
        remap_after_remove(state, index)
    return edit


def _load_or_refuse(session: Session, path: str) -> NoiseSpec | None:
    """The spec in ``path``, or None after refusing it on the status line (the error's line)."""
    try:
        return load_spec(path)
    except SpecError as error:
        session.refuse(str(error))
        return None


def open_file(session: Session, path: str) -> bool:
    """Open a spec file; on failure show the error and keep the current design."""
    spec = _load_or_refuse(session, path)
    if spec is None:
        return False
    state = session.state
    state.history.reset(spec, saved=True)
    state.path = path
    state.selection = 0
    state.disabled_weights.clear()
    state.field_errors.clear()
    state.preview_window = None
    state.fit_canvas = True
    add_recent(path)
    session.notify(f"opened {path}", "done")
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
        # painted maps are written beside the spec (<stem>_maps/) and read from there
        save_spec(save_painted_maps(state.spec, target, session.painting.scratch), target)
    except OSError as error:
        session.refuse(f"{target}: cannot write: {error.strerror or error}")
        return False
    if export:
        session.notify(f"exported JSON to {target}", "done")
        return True
    state.path = target
    state.history.mark_saved()
    files.clear_recovery()
    add_recent(target)
    session.notify(f"saved {target}", "done")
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
        session.refuse(f"{path}: {error}")
        return False
    session.notify(f"exported image to {path}", "done")
    return True


def export_shader(session: Session, path: str, target: str) -> bool:
    """Write the design as a shader (``designer.export``: any of its targets), atomically.

    Returns False (the error shown, nothing written) for a bad path or a design that cannot be
    exported. A design with image fields exported to a target that takes textures also writes
    its field texture beside the file (``designer.export.field_texture_file``); the message
    names it.
    """
    from designer.export import field_texture_file, write_shader

    state = session.state
    try:
        write_shader(state.spec, path, target)
        texture = field_texture_file(state.spec, target)
    except (OSError, ValueError) as error:  # the file that failed (the texture, say) named
        failed = getattr(error, "filename", None) or path
        reason = getattr(error, "strerror", None)
        session.refuse(f"{failed}: {reason}" if reason else f"{path}: {error}")
        return False
    beside = f" and its field texture {texture} beside it" if texture else ""
    session.notify(f"exported {target} shader to {path}{beside}", "done")
    return True


def export_texture_set(session: Session, directory: str, size: int) -> bool:
    """Start baking the texture set and glTF (``designer.bake``) into ``directory`` in a
    worker process; :func:`designer.gui.frame.update_bake` reports the result."""
    from designer.gui.jobs import BakeJob

    worker = session.workers.bake
    if worker is None:
        session.refuse("texture-set export is unavailable (no worker process)")
        return False
    worker.submit(BakeJob(session.state.spec, directory, int(size)))
    session.notify(f"baking a {size}x{size} texture set to {directory} ...")
    return True


def import_image(session: Session, path: str, regions: int = 8) -> bool:
    """Start fitting a design to the exemplar image at ``path`` (``designer.fit``) in a worker
    process; :func:`designer.gui.frame.update_fit` applies it as one undoable edit."""
    from designer.gui.jobs import FitJob

    worker = session.workers.fit
    if worker is None:
        session.refuse("import from image is unavailable (no worker process)")
        return False
    worker.submit(FitJob(path, int(regions), session.state.spec.seed))
    session.notify(f"fitting a design to {path} ...")
    return True


def drop_files(session: Session, paths: list[str]) -> bool:
    """Files dropped on the window: a spec opens as one undoable edit, an image starts File >
    Import from image, anything else is refused on the status bar.

    A dropped spec replaces the design like Presets > Load (undo label ``open NAME``); the
    design's own file (where Save writes) is unchanged, so the design shows as unsaved. Only
    the first of several files is taken (the status bar says so).

    Parameters
    ----------
    session : Session
    paths : list of str
        As GLFW's drop callback gives them.

    Returns
    -------
    bool
        Whether the drop was taken (a spec loaded, or an import started).
    """
    if not paths:
        return False
    path = paths[0]
    more = f" (took the first of {len(paths)} files)" if len(paths) > 1 else ""
    name = os.path.basename(path)
    kind = file_kind(path)
    if kind == "spec":
        spec = _load_or_refuse(session, path)
        if spec is None:
            return False
        state = session.state
        session.apply(Edit(spec, f"open {name}"))
        state.preview_window = None
        state.fit_canvas = True
        add_recent(path)
        session.notify(f"opened {path} (dropped; Ctrl+Z undoes it){more}", "done")
        return True
    if kind == "image":
        started = import_image(session, path, session.dialog.regions)
        if started and more:
            session.notify(session.state.status + more)
        return started
    session.notify(
        f"refused: {name}: not a spec (.json) or an image "
        f"({' '.join(IMAGE_IMPORT_EXTENSIONS)}); nothing opened",
        "refused",
    )
    return False


def undo_edit(session: Session) -> None:
    if not undo(session.state):
        session.notify("nothing to undo")


def redo_edit(session: Session) -> None:
    if not redo(session.state):
        session.notify("nothing to redo")


def open_material_panel() -> None:
    """Show and focus the (initially hidden) Material window from the next frame on."""
    open_window("Material")


def open_window(label: str) -> None:
    """Show and focus the dockable window ``label`` from the next frame on (nothing when no
    app is running, as in the unit tests)."""
    from imgui_bundle import hello_imgui

    try:
        params = hello_imgui.get_runner_params()
    except RuntimeError:  # "would return null": hello_imgui.run is not running
        return
    window = params.docking_params.dockable_window_of_name(label)
    if window is not None:
        window.is_visible = True
        window.focus_window_at_next_frame = True


def hold_as_b(session: Session) -> None:
    """Compare > Hold as B: snapshot the current design as B (rendered once, then cached)."""
    session.compare.hold(session.state.spec)
    open_window("Compare")
    session.notify(
        f"held the design as B; {shortcut_text('flip_ab')} shows A / B, "
        f"{shortcut_text('split_ab')} splits"
    )


def release_b(session: Session) -> None:
    """Compare > Release B: only A is shown again."""
    session.compare.release()
    session.notify("released B")


def _needs_b(session: Session) -> bool:
    if session.compare.held is None:
        session.notify(f"nothing held as B: Hold as B ({shortcut_text('hold_b')}) first")
        return False
    return True


def flip_ab(session: Session) -> None:
    """Show B if A (or the split) is shown, else A."""
    if _needs_b(session):
        mode = session.compare.flip()
        session.notify("showing B (read-only; edits act on A)" if mode == "b" else "A")


def split_ab(session: Session) -> None:
    """Show A and B side by side (split line), or A again."""
    if _needs_b(session):
        mode = session.compare.toggle_split()
        session.notify("A | B split" if mode == "split" else "showing A")


def toggle_help(session: Session) -> None:
    """Show or hide the Help window (keys and mouse gestures)."""
    session.help_open = not session.help_open


def _save(session: Session) -> None:
    save_file(session)


def _save_as_prompt(session: Session) -> None:
    # The browser starts from the file_actions row's default name (a cycle to import it here).
    session.dialog = DialogState("save_as", session.state.path or "", True)


def _open_prompt(session: Session) -> None:
    session.dialog = DialogState("open", "", True)


def _delete_selected(session: Session) -> None:
    if session.state.selection is not None:
        session.apply(remove_region_edit(session, session.state.selection))


SHORTCUT_ACTIONS: dict[str, Callable[[Session], None]] = {
    "undo": undo_edit,
    "redo": redo_edit,
    "save": _save,
    "save_as": _save_as_prompt,
    "open": _open_prompt,
    "delete_region": _delete_selected,
    "hold_b": hold_as_b,
    "flip_ab": flip_ab,
    "split_ab": split_ab,
    "help": toggle_help,
}
"""What each action of :data:`designer.gui.shortcuts.SHORTCUTS` does (keys and menus)."""
