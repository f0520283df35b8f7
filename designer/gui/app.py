"""The Gabor Designer GUI: the hello_imgui docking app, as a table of contents.

- The session (:mod:`designer.gui.session`): the :class:`~designer.gui.state.AppState` (the
  design, undo history, selection), GL resources, background workers, automation.
- The frame (:func:`_frame_tick`, hello_imgui's ``pre_new_frame``): worker results in, textures
  up, next jobs out (:mod:`designer.gui.frame`); the scripted drag (:mod:`designer.gui.replay`).
- The panels (:data:`designer.gui.panels.PANELS`): one module each under
  ``designer/gui/panels/``, each a ``gui_*(session) -> Edit | None``; the edit is applied here,
  with undo (:meth:`Session.apply`).
- Menus and shortcuts (:func:`gui_menus`, :func:`_shortcuts`), the popups
  (:mod:`designer.gui.dialogs`) and what they do (:mod:`designer.gui.actions`).
- Start-up and the runner: :func:`make_session`, GL resources made in ``post_init`` and freed
  in ``before_exit``, the docking layout built once (:func:`build_runner_params`), and
  :func:`run_gui`.

Preview backend: ``$GABOR_DESIGNER_GUI_BACKEND`` = ``auto`` (default: the GPU renderer on
imgui's context when ``designer.gpu`` provides one that works, else the CPU reference in a
worker process), ``gpu`` or ``cpu``.
"""

from __future__ import annotations

import os
import sys
import time
import traceback
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from designer.gui import files
from designer.gui.actions import (
    SHORTCUT_ACTIONS,
    confirm_exit,
    drop_files,
    export_image,
    open_file,
    quit_app,
    redo_edit,
    release_b,
    remove_region_edit,
    request_exit,
    save_file,
    undo_edit,
)
from designer.gui.dialogs import gui_popups
from designer.gui.file_actions import menu_groups, open_prompt
from designer.gui.frame import (
    finish_preview,
    update_bake,
    update_compare,
    update_fit,
    update_heat,
    update_preview,
    update_thumbnails,
    update_title,
    update_view,
)
from designer.gui.help import gui_help
from designer.gui.keys import chord_pressed
from designer.gui.metrics import print_report, report
from designer.gui.panels import PANELS, Panel
from designer.gui.replay import ReplayDrag
from designer.gui.session import BACKEND_ENV, PRESETS_ENV, Options, Session
from designer.gui.shortcuts import SHORTCUTS, shortcut_text
from designer.gui.state import AppState
from designer.gui.style import BACKGROUND, floating_background, setup_style
from designer.spec import NoiseSpec, SpecError, load_spec, parse_spec

__all__ = [
    "BACKGROUND",
    "WINDOW_SIZE",
    "Options",
    "Session",
    "build_runner_params",
    "export_image",
    "make_session",
    "open_file",
    "run_gui",
    "save_file",
]

WINDOW_SIZE = (1500, 950)
"""Initial window size, pixels."""

STATUS_COLOURS = {
    "done": (0.5, 0.9, 0.5, 1.0),
    "refused": (1.0, 0.75, 0.4, 1.0),
    "error": (1.0, 0.5, 0.45, 1.0),
}
"""Status-bar colours (RGBA) by message kind; "info" is the text colour."""


def _frame_tick(session: Session) -> None:
    now = time.perf_counter()
    cpu = time.process_time()  # all threads of this process, llvmpipe's rasterisers included
    if session.metrics.frame > 0:
        session.metrics.python_times.append(session.metrics.python_seconds)
    session.metrics.python_seconds = 0.0
    if session.metrics.last_frame_at is not None:
        interval = now - session.metrics.last_frame_at
        cpu_used = cpu - session.metrics.last_frame_cpu
        session.metrics.frame_times.append(interval)
        session.metrics.frame_cpu_times.append(cpu_used)
        if session.state.drag is not None:
            session.metrics.drag_frame_times.append(interval)
            session.metrics.drag_frame_cpu_times.append(cpu_used)
    session.metrics.last_frame_at = now
    session.metrics.last_frame_cpu = cpu
    session.metrics.frame += 1
    state = session.state
    update_preview(session)
    update_heat(session)
    update_view(session, session.a.view, state.spec)  # A's FFT estimate (B's: update_compare)
    update_thumbnails(session)
    update_bake(session)
    update_fit(session)
    update_compare(session)
    if session.dropped:  # files dropped on the window since the last frame
        paths, session.dropped = session.dropped, []
        drop_files(session, paths)
    session.autosaver.update(state.spec, state.path, state.dirty)
    update_title(session)
    if session.replay is not None:
        session.replay.step(session)
    if session.options.frames is not None and session.metrics.frame >= session.options.frames:
        request_exit()


def gui_menus(session: Session) -> None:
    """File and Edit menus."""
    from imgui_bundle import imgui

    state = session.state
    session.probes.menu_window = imgui.internal.get_current_window().name  # for scripted tests
    if imgui.begin_menu("File"):
        _file_menu(session)
        imgui.end_menu()
    if imgui.begin_menu("Edit"):
        undo_label = state.history.undo_label
        redo_label = state.history.redo_label
        if imgui.menu_item_simple(
            f"Undo {undo_label or ''}".strip(),
            shortcut_text("undo"),
            False,
            undo_label is not None,
        ):
            undo_edit(session)
        if imgui.menu_item_simple(
            f"Redo {redo_label or ''}".strip(),
            shortcut_text("redo"),
            False,
            redo_label is not None,
        ):
            redo_edit(session)
        imgui.separator()
        selected = state.selection is not None
        if imgui.menu_item_simple("Delete region", shortcut_text("delete_region"), False, selected):
            session.apply(remove_region_edit(session, state.selection or 0))
        imgui.end_menu()
    if imgui.begin_menu("Canvas"):
        _, state.flags.snap = imgui.menu_item("Snap", "", state.flags.snap)
        _, state.flags.show_twins = imgui.menu_item("Show twins", "", state.flags.show_twins)
        _, state.flags.show_heatmap = imgui.menu_item("Show spectrum", "", state.flags.show_heatmap)
        if imgui.menu_item_simple("Fit view"):
            state.fit_canvas = True
        imgui.end_menu()
    _compare_menu(session)
    if imgui.begin_menu("Help"):
        if imgui.menu_item_simple("Keys and mouse", shortcut_text("help"), session.help_open):
            SHORTCUT_ACTIONS["help"](session)
        imgui.end_menu()
    imgui.text_disabled(f"   {state.title}")


def _file_menu(session: Session) -> None:
    """File: the rows of :data:`~designer.gui.file_actions.FILE_ACTIONS` by section (Recent
    after Open, Save before Save As), then Quit."""
    from imgui_bundle import imgui

    for index, (_, rows) in enumerate(menu_groups()):
        if index:
            imgui.separator()
        for row in rows:
            if row.mode == "save_as" and imgui.menu_item_simple("Save", shortcut_text("save")):
                save_file(session)
            keys = shortcut_text(row.shortcut) if row.shortcut else ""
            if imgui.menu_item_simple(row.title, keys):
                open_prompt(session, row.mode)
            if row.mode == "open":
                _recent_menu(session)
    imgui.separator()
    if imgui.menu_item_simple("Quit"):
        quit_app(session)


def _compare_menu(session: Session) -> None:
    """Compare: Hold as B, show A / B, the split, Release B (the keys from SHORTCUTS)."""
    from imgui_bundle import imgui

    compare = session.compare
    held = compare.held is not None
    if imgui.begin_menu("Compare"):
        if imgui.menu_item_simple("Hold as B", shortcut_text("hold_b")):
            SHORTCUT_ACTIONS["hold_b"](session)
        if imgui.menu_item_simple("Show B", shortcut_text("flip_ab"), compare.mode == "b", held):
            SHORTCUT_ACTIONS["flip_ab"](session)
        if imgui.menu_item_simple(
            "A | B split", shortcut_text("split_ab"), compare.mode == "split", held
        ):
            SHORTCUT_ACTIONS["split_ab"](session)
        if imgui.menu_item_simple("Release B", "", False, held):
            release_b(session)
        imgui.end_menu()


def _recent_menu(session: Session) -> None:
    """File > Recent: the last ten spec files opened or saved (missing ones greyed out); with
    unsaved changes the browser opens on the file instead, which says so."""
    from imgui_bundle import imgui

    from designer.gui.recent import read_recent

    if not imgui.begin_menu("Recent"):
        return
    entries = read_recent()
    if not entries:
        imgui.menu_item_simple("(none yet)", "", False, False)
    for index, entry in enumerate(entries):
        folder, name = os.path.split(entry.path)
        if imgui.menu_item_simple(f"{name}##recent{index}", folder, False, entry.exists):
            if session.state.dirty:
                open_prompt(session, "open", entry.path)
            else:
                open_file(session, entry.path)
        if not entry.exists and imgui.is_item_hovered(imgui.HoveredFlags_.allow_when_disabled):
            imgui.set_tooltip(f"{entry.path} is missing")
    imgui.end_menu()


def drop_callback(session: Session) -> Callable[[Any, list[str]], None]:
    """The callback GLFW calls when files are dropped on the window: it queues the paths for
    the next frame (:func:`designer.gui.actions.drop_files` acts on them)."""

    def on_drop(window: Any, paths: list[str]) -> None:
        session.dropped.extend(os.fspath(path) for path in paths)

    return on_drop


def _install_drop_callback(session: Session) -> None:
    """Attach :func:`drop_callback` to hello_imgui's GLFW window (``session.drop_callback``
    keeps it, for the tests to call as GLFW does)."""
    try:
        import glfw
        from imgui_bundle.glfw_utils import glfw_window_hello_imgui

        callback = drop_callback(session)
        # pyGLFW wraps it: GLFW calls (window, count, char**), the wrapper passes (window, paths);
        # its stub declares the raw signature.
        glfw.set_drop_callback(glfw_window_hello_imgui(), callback)  # type: ignore[arg-type]
        session.drop_callback = callback
    except Exception as error:  # no glfw package, or another platform backend
        session.notify(f"drag and drop unavailable: {type(error).__name__}: {error}", "error")


def handle_shortcuts(session: Session) -> str | None:
    """Run the action of the first chord of :data:`~designer.gui.shortcuts.SHORTCUTS`
    pressed this frame (none while a text field has the keyboard); returns its name."""
    from imgui_bundle import imgui

    if imgui.get_io().want_text_input:
        return None
    for row in SHORTCUTS:
        if any(chord_pressed(chord) for chord in row.chords):
            SHORTCUT_ACTIONS[row.action](session)
            return row.action
    return None


def gui_status(session: Session) -> None:
    """Status bar: frame time, then what just happened (:meth:`Session.notify`), coloured by
    its kind."""
    from imgui_bundle import imgui

    times = session.metrics.frame_times[-60:]
    mean = sum(times) / len(times) if times else 0.0
    imgui.text(f"{mean * 1000:.1f} ms/frame |")
    imgui.same_line()
    colour = STATUS_COLOURS.get(session.state.status_bar.kind)
    if colour is None:
        imgui.text(session.state.status)
    else:
        imgui.text_colored(imgui.ImVec4(*colour), session.state.status)


def make_session(spec_path: str | None, options: Options | None = None) -> Session:
    """The session for a start-up with ``spec_path`` (or the default preset).

    A bad ``spec_path`` does not stop the app: it starts with the default design and shows
    the error. A recovery file newer than the file is offered.
    """
    default_path = files.default_presets_dir() / "default.json"
    error: str | None = None
    spec: NoiseSpec | None = None
    path: str | None = None
    if spec_path is not None:
        try:
            spec = load_spec(spec_path)
            path = spec_path
        except SpecError as exc:
            error = str(exc)
    if spec is None:
        try:
            spec = load_spec(default_path)
        except SpecError:
            spec = parse_spec(
                {
                    "format": "gabor-noise-spec",
                    "version": 1,
                    "name": "untitled",
                    "regions": [{"frequency": [24, 32], "orientation": [0, 360]}],
                }
            )
    state = AppState.new(spec, path=path, saved=True)
    session = Session(state=state, options=options or Options())
    presets_override = os.environ.get(PRESETS_ENV)
    if presets_override:
        session.presets_dir = Path(presets_override)
    if error is not None:
        session.show_error(error)
    recovery = files.find_recovery(path)
    if recovery is not None and recovery.spec != spec:
        state.recovery_offer = recovery
    if session.options.replay_drag:
        session.replay = ReplayDrag()
    return session


def _post_init(session: Session) -> None:
    import moderngl

    gl = session.gl
    gl.ctx = moderngl.create_context()
    wanted = os.environ.get(BACKEND_ENV, "auto")
    gl.gpu_note = "CPU reference (worker thread)"
    if wanted in ("auto", "gpu"):
        try:
            from designer import gpu as gpu_module

            renderer = gpu_module.GpuRenderer(gl.ctx)
            renderer.render(session.state.spec, 16, 16, session.state.shown_window)
            gl.gpu = renderer
            gl.gpu_note = "GPU renderer on imgui's context"
        except Exception as error:  # no designer.gpu yet, no GL 4.3, shader failure
            gl.gpu_note = f"CPU reference (GPU unavailable: {type(error).__name__}: {error})"
            if wanted == "gpu":
                session.show_error(f"GPU preview unavailable: {error}")
        finally:
            gl.ctx.screen.use()
    try:
        from designer.gui.panels.material import MaterialPanel

        panel = MaterialPanel()
        panel.post_init(gl.ctx)
        gl.material = panel
    except Exception as error:  # no GL 4.3: the rest of the app still works
        session.notify(f"material preview unavailable: {type(error).__name__}: {error}", "error")
    finally:
        gl.ctx.screen.use()
    _install_drop_callback(session)
    session.workers.start()


def before_exit(session: Session) -> None:
    """Stop the workers, free the GL resources, keep an unsaved design in the recovery file
    (unless the user discarded it on quitting), else remove that file."""
    session.workers.stop()
    session.gl.release()
    state = session.state
    if state.dirty and not session.quit.discard:  # kept for the next start (atomic)
        try:
            files.write_recovery(state.spec, state.path)
        except OSError:
            pass
    else:
        files.clear_recovery()


def _window(session: Session, panel: Panel) -> Any:
    """The dockable window of ``panel``: its body draws the panel and applies its edit."""
    from imgui_bundle import hello_imgui

    window = hello_imgui.DockableWindow()
    window.label = panel.label
    window.dock_space_name = panel.dock_space
    window.is_visible = panel.visible

    def body() -> None:
        floating_background()
        session.apply(panel.gui(session))

    window.gui_function = _guarded(session, body)
    return window


def _shortcuts_and_popups(session: Session) -> None:
    handle_shortcuts(session)
    gui_popups(session)
    gui_help(session)


def _split(initial: str, new: str, direction: Any, ratio: float) -> Any:
    from imgui_bundle import hello_imgui

    split = hello_imgui.DockingSplit()
    split.initial_dock = initial
    split.new_dock = new
    split.direction = direction
    split.ratio = ratio
    return split


def _guarded(session: Session, gui: Callable[[], None]) -> Callable[[], None]:
    """``gui`` with exceptions reported (stderr and status line) instead of ending the app."""

    def run() -> None:
        start = time.perf_counter()
        try:
            gui()
        except Exception as error:
            traceback.print_exc()
            session.notify(f"internal error: {type(error).__name__}: {error}", "error")
        finally:
            session.metrics.python_seconds += time.perf_counter() - start

    return run


def build_runner_params(session: Session) -> Any:
    """hello_imgui RunnerParams for ``session``: docking layout, menus, callbacks."""
    from imgui_bundle import hello_imgui, imgui

    params = hello_imgui.RunnerParams()
    params.app_window_params.window_title = session.state.title
    params.app_window_params.window_geometry.size = WINDOW_SIZE
    params.app_window_params.restore_previous_geometry = False
    params.imgui_window_params.default_imgui_window_type = (
        hello_imgui.DefaultImGuiWindowType.provide_full_screen_dock_space
    )
    params.imgui_window_params.show_menu_bar = True
    params.imgui_window_params.show_menu_app = False
    params.imgui_window_params.show_status_bar = True
    params.imgui_window_params.show_status_fps = False
    params.ini_disable = True
    # An interactive session idles (hello_imgui: 9 frames a second after 3 s without input,
    # woken by any event) instead of keeping both cores busy redrawing a still window; the
    # automation flags measure frames, so they keep the full rate.
    automated = session.options.frames is not None or session.options.replay_drag
    params.fps_idling.enable_idling = not automated
    # hello_imgui asks GLFW for 8x MSAA by default. ImGui anti-aliases its own shapes and text,
    # so multisampling adds nothing visible, but on llvmpipe it multiplies the cost of every
    # pixel: 8x MSAA took the frame from ~14 ms to ~40 ms at this window size.
    params.renderer_backend_options.open_gl_options.anti_aliasing_samples = 0
    params.imgui_window_params.background_color = imgui.ImVec4(*BACKGROUND)
    theme_style = params.callbacks.setup_imgui_style

    def app_style() -> None:
        theme_style()
        setup_style()

    params.callbacks.setup_imgui_style = app_style

    def plain(gui: Callable[[Session], None]) -> Callable[[], None]:
        return _guarded(session, lambda: gui(session))

    params.docking_params.docking_splits = [
        _split("MainDockSpace", "RightSpace", imgui.Dir.right, 0.46),
        _split("MainDockSpace", "RegionsSpace", imgui.Dir.down, 0.34),
        _split("RightSpace", "PresetsSpace", imgui.Dir.down, 0.26),
        _split("RightSpace", "KernelSpace", imgui.Dir.down, 0.42),
        _split("RightSpace", "FftSpace", imgui.Dir.right, 0.5),
        _split("KernelSpace", "ColormapSpace", imgui.Dir.right, 0.5),
    ]
    params.docking_params.dockable_windows = [_window(session, panel) for panel in PANELS]
    params.docking_params.layout_condition = hello_imgui.DockingLayoutCondition.application_start
    params.callbacks.show_menus = plain(gui_menus)
    params.callbacks.show_gui = plain(_shortcuts_and_popups)
    params.callbacks.show_status = plain(gui_status)
    params.callbacks.post_init = lambda: _post_init(session)
    params.callbacks.before_exit = lambda: before_exit(session)
    # The close button (and Alt+F4) asks Save / Discard / Cancel with unsaved changes.
    params.callbacks.confirm_exit = lambda: confirm_exit(session)
    params.callbacks.pre_new_frame = _guarded(session, lambda: _frame_tick(session))
    params.callbacks.before_imgui_render = _guarded(session, lambda: finish_preview(session))
    return params


def _save_screenshot(path: str) -> bool:
    from imgui_bundle import hello_imgui
    from PIL import Image

    pixels = hello_imgui.final_app_window_screenshot()
    if pixels is None or pixels.size == 0:
        return False
    Image.fromarray(np.ascontiguousarray(pixels)).save(path)
    return True


def run_session(session: Session, params: Any) -> int:
    """Run the app until it exits; print the frame-time report; write the screenshot."""
    from imgui_bundle import hello_imgui

    hello_imgui.run(params)
    status = 0
    options = session.options
    if options.screenshot:
        if _save_screenshot(options.screenshot):
            print(f"screenshot: {options.screenshot}")
        else:
            print("screenshot: no frame to save", file=sys.stderr)
            status = 1
    metrics = report(session.metrics)
    print_report(metrics)
    if options.metrics_path:
        import json

        Path(options.metrics_path).write_text(json.dumps(metrics, indent=2) + "\n")
    return status


def run_gui(
    spec_path: str | None,
    frames: int | None = None,
    screenshot: str | None = None,
    replay_drag: bool = False,
    metrics_path: str | None = None,
) -> int:
    """Run the designer GUI.

    Parameters
    ----------
    spec_path : str or None
        Spec file to open; None starts from the default preset.
    frames : int, optional
        Exit after this many frames.
    screenshot : str, optional
        Write the final frame as PNG to this path.
    replay_drag : bool
        Replay a scripted drag of region 1 and exit once the full-resolution preview of the
        result is shown (prints drag frame times and the time to the full preview).
    metrics_path : str, optional
        Also write the frame-time figures as JSON here.

    Returns
    -------
    int
        Exit status: 0, or 1 when the screenshot could not be written.
    """
    options = Options(frames, screenshot, replay_drag, metrics_path)
    session = make_session(spec_path, options)
    return run_session(session, build_runner_params(session))
