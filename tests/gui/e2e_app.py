"""End-to-end driver: runs the real app under the imgui test engine (started by pytest).

Usage: ``python tests/gui/e2e_app.py MODE RESULTS.json SCREENSHOT.png [PRESET.json]``

MODE ``main`` runs the editing tests; ``recovery`` (run afterwards with the same state
directory) checks that the unsaved design left by ``main`` is offered and restored; ``house``
(``test_house_e2e.py``) runs the A | B split over *Tile*, the unsaved-changes question on
quitting, a file action added to ``FILE_ACTIONS`` by the test, the browser's drawn rows (found
by their labels through the test engine) and the split's pixels (screenshots of the preview,
with and without *Tile*, against A's and B's own renders).

The tests below drive the mouse and keyboard through the test engine, check the design after
each step, and the app exits by itself when the queue is empty. Results (test statuses, the
failed checks, the screen rectangles of the canvas and preview) go to RESULTS.json for
``test_app_e2e.py`` to assert on; a crash shows up there as a missing file.
"""

from __future__ import annotations

import json
import sys
import traceback
from collections.abc import Callable
from pathlib import Path
from typing import Any

from imgui_bundle import hello_imgui, imgui

from designer.gui.app import Options, build_runner_params, make_session
from designer.gui.canvas import from_polar
from designer.spec import load_spec

TestFunc = Callable[[Any], None]


class Recorder:
    """Checks and outcomes of the e2e tests."""

    def __init__(self) -> None:
        self.failures: list[str] = []
        self.done: list[str] = []
        self.errors: dict[str, str] = {}
        self.notes: dict[str, Any] = {}
        self.current = ""

    def check(self, condition: bool, message: str) -> None:
        if not condition:
            self.failures.append(f"{self.current}: {message}")


def main(argv: list[str]) -> int:
    import os

    if os.environ.get("E2E_DEBUG"):
        import designer.gui.panels.spectrum_canvas as app_module

        original = app_module.canvas_step

        def logged(state: Any, pointer: Any) -> Any:
            if pointer.pressed or pointer.down or pointer.released:
                print("canvas", pointer, file=sys.stderr)
            return original(state, pointer)

        app_module.canvas_step = logged
    mode = argv[0]
    results_path, screenshot_path = Path(argv[1]), Path(argv[2])
    good_preset = Path(argv[3]) if len(argv) > 3 else None
    save_path = results_path.with_name("saved.json")
    from designer.gui import files

    recovery_before = files.read_recovery()
    notes_written: list[str] = []
    if mode == "house":  # a file action added by the test: one row, no other change
        from designer.gui import file_actions
        from designer.gui.browser import FileFilter

        def write_notes(session: Any, path: str) -> bool:
            Path(path).write_text(session.state.spec.name + "\n")
            notes_written.append(path)
            session.notify(f"exported notes to {path}", "done")
            return True

        notes = file_actions.FileAction(
            "export_notes",
            "Export Notes...",
            "Export notes (a test's row)",
            FileFilter("Notes (*.txt)", (".txt",), save=True, default_extension=".txt"),
            lambda session: "notes.txt",
            write_notes,
            "export",
        )
        file_actions.FILE_ACTIONS = (*file_actions.FILE_ACTIONS, notes)
    session = make_session(None, Options())
    params = build_runner_params(session)
    params.use_imgui_test_engine = True
    params.fps_idling.enable_idling = False  # the engine's simulated input is not an OS event
    rec = Recorder()
    registered: list[Any] = []

    def screen(freq: float, theta: float) -> Any:
        return imgui.ImVec2(*session.state.canvas.to_screen(*from_polar(freq, theta)))

    def drag(
        ctx: Any, start: tuple[float, float], end: tuple[float, float], steps: int = 8
    ) -> None:
        ctx.mouse_move_to_pos(screen(*start))
        ctx.mouse_down(0)
        for i in range(1, steps + 1):
            f = start[0] + (end[0] - start[0]) * i / steps
            t = start[1] + (end[1] - start[1]) * i / steps
            ctx.mouse_move_to_pos(screen(f, t))
        ctx.mouse_up(0)
        ctx.yield_(2)

    def wait_preview(ctx: Any, frames: int = 400) -> None:
        for _ in range(frames):
            if session.a.scheduler.is_final and session.a.view.heat_bounds is not None:
                return
            ctx.yield_()

    gl_calls: list[tuple[Callable[[], Any], list[Any]]] = []

    def on_gl_thread(ctx: Any, func: Callable[[], Any]) -> Any:
        """Run ``func`` on the app's thread (the GL context's; test functions run on the
        engine's own thread) before the next render, and return its result."""
        box: list[Any] = []
        gl_calls.append((func, box))
        for _ in range(100):
            if box:
                break
            ctx.yield_()
        if not box:
            raise RuntimeError("the GL call did not run")
        if isinstance(box[0], BaseException):
            raise box[0]
        return box[0]

    def run_gl_calls() -> None:
        while gl_calls:
            func, box = gl_calls.pop(0)
            try:
                box.append(func())
            except Exception as error:  # handed to the test thread
                box.append(error)
            finally:
                if session.gl.ctx is not None:
                    session.gl.ctx.screen.use()

    def near(a: tuple[float, ...], b: tuple[float, ...], tol: float) -> bool:
        return all(abs(x - y) <= tol for x, y in zip(a, b, strict=True))

    # -- the tests ----------------------------------------------------------------------------

    def t_paint(ctx: Any) -> None:
        wait_preview(ctx)
        tol_f = 2.0 / session.state.canvas.scale  # two pixels
        drag(ctx, (35.0, 20.0), (40.0, 60.0))
        regions = session.state.spec.regions
        rec.check(len(regions) == 2, f"expected 2 regions, got {len(regions)}")
        if len(regions) == 2:
            r = regions[1]
            rec.check(near(r.frequency, (35.0, 40.0), tol_f), f"frequency {r.frequency}")
            rec.check(near(r.orientation, (20.0, 60.0), 1.0), f"orientation {r.orientation}")
        rec.check(session.state.selection == 1, f"selection {session.state.selection}")
        rec.check(session.state.dirty, "design not marked unsaved")
        rec.check(session.state.title.startswith("*"), f"title {session.state.title!r}")

    def t_screenshot(ctx: Any) -> None:
        wait_preview(ctx)
        ctx.yield_(3)
        ctx.capture_reset()
        ctx.capture_set_filename(str(screenshot_path))
        ok = ctx.capture_screenshot(0)
        rec.check(bool(ok), "capture_screenshot failed")
        canvas = session.state.canvas
        rec.notes["canvas_rect"] = [canvas.x, canvas.y, canvas.width, canvas.height]
        rec.notes["preview_rect"] = list(session.probes.preview_rect or ())
        rec.notes["framebuffer_scale"] = hello_imgui.final_app_window_screenshot_framebuffer_scale()

    def t_edge(ctx: Any) -> None:
        tol_f = 2.0 / session.state.canvas.scale
        drag(ctx, (32.0, 120.0), (36.0, 120.0))  # the ring's F_max edge, away from region 2
        f = session.state.spec.regions[0].frequency
        rec.check(near(f, (24.0, 36.0), tol_f), f"region 1 frequency {f}")
        rec.check(
            session.state.history.undo_label == "region 1 F_max",
            f"undo label {session.state.history.undo_label!r}",
        )

    def t_undo(ctx: Any) -> None:
        ctrl, shift = imgui.Key.mod_ctrl, imgui.Key.mod_shift
        ctx.key_press(ctrl | imgui.Key.z)
        ctx.yield_(2)
        f = session.state.spec.regions[0].frequency
        rec.check(f == (24.0, 32.0), f"after undo: {f}")
        ctx.key_press(ctrl | shift | imgui.Key.z)
        ctx.yield_(2)
        f = session.state.spec.regions[0].frequency
        rec.check(abs(f[1] - 36.0) < 0.5, f"after redo: {f}")
        ctx.key_press(ctrl | imgui.Key.y)  # nothing left to redo: no change
        ctx.key_press(ctrl | imgui.Key.z)
        ctx.yield_(2)
        f = session.state.spec.regions[0].frequency
        rec.check(f == (24.0, 32.0), f"after second undo: {f}")
        rec.check(len(session.state.spec.regions) == 2, "undo went too far")

    def t_edit_number(ctx: Any) -> None:
        def ref(name: str) -> Any:
            return imgui.test_engine.TestRef(session.probes.widget_ids.get(name, 0))

        ctx.item_input_value(ref("fmax1"), 45.0)
        ctx.yield_(2)
        f = session.state.spec.regions[1].frequency
        rec.check(abs(f[1] - 45.0) < 1e-6, f"region 2 frequency after typing 45: {f}")
        before = session.state.spec
        ctx.item_input_value(ref("fmin1"), 50.0)  # F_min > F_max: refused
        ctx.yield_(2)
        rec.check(session.state.spec == before, "an invalid value changed the design")
        errors = session.state.field_errors
        rec.check(
            any("F min" in m and "F max" in m and "region #2" in m for m in errors.values()),
            f"no refusal reason shown: {errors}",
        )
        ctx.item_input_value(ref("fmin1"), 36.0)
        ctx.yield_(2)
        rec.check(not session.state.field_errors, f"stale refusal: {session.state.field_errors}")

    def t_save(ctx: Any) -> None:
        ctx.key_press(imgui.Key.mod_ctrl | imgui.Key.mod_shift | imgui.Key.s)
        ctx.yield_(2)
        rec.check(ctx.item_exists("//File path/##path"), "Save As prompt not shown")
        ctx.item_input_value("//File path/##path", str(save_path))  # typed + Enter confirms
        ctx.yield_(3)
        rec.check(not ctx.item_exists("//File path/##path"), "prompt still open")
        rec.check(save_path.is_file(), f"{save_path} not written")
        if save_path.is_file():
            saved = load_spec(save_path)
            rec.check(saved == session.state.spec, "saved file differs from the design")
            data = json.loads(save_path.read_text())
            rec.check(data.get("format") == "gabor-noise-spec", "format field")
        rec.check(not session.state.dirty, "still marked unsaved after saving")
        rec.check(session.state.path == str(save_path), f"path {session.state.path}")
        rec.check(not session.state.title.startswith("*"), f"title {session.state.title!r}")

    def t_load_preset(ctx: Any) -> None:
        if good_preset is None:
            rec.check(False, "no preset given")
            return
        before = session.state.spec
        ctx.set_ref("//Presets")
        ctx.item_click(f"**/Load {good_preset.name}")
        ctx.yield_(3)
        rec.check(session.state.spec == load_spec(good_preset), "preset not loaded")
        ctx.key_press(imgui.Key.mod_ctrl | imgui.Key.z)
        ctx.yield_(2)
        rec.check(session.state.spec == before, "undo did not restore the design")

    def t_bad_preset(ctx: Any) -> None:
        before = session.state.spec
        ctx.set_ref("//Presets")
        ctx.item_click("**/Load broken.json")
        ctx.yield_(3)
        error = session.state.error or ""
        rec.check("broken.json" in error, f"error popup message {error!r}")
        rec.check(ctx.item_exists("//Error/OK"), "error popup not shown")
        rec.notes["bad_preset_error"] = error
        ctx.item_click("//Error/OK")
        ctx.yield_(3)
        rec.check(session.state.error is None, "error popup not dismissed")
        rec.check(session.state.spec == before, "design changed by a bad preset")
        # The app still works: paint another region.
        n = len(session.state.spec.regions)
        drag(ctx, (10.0, 100.0), (14.0, 130.0))
        rec.check(len(session.state.spec.regions) == n + 1, "app not responsive after error")

    def t_delete_key(ctx: Any) -> None:
        n = len(session.state.spec.regions)
        session.state.selection = n - 1
        ctx.key_press(imgui.Key.delete)
        ctx.yield_(2)
        rec.check(len(session.state.spec.regions) == n - 1, "Delete did not remove the region")

    def t_colormap(ctx: Any) -> None:
        ctx.set_ref("//Colormap")
        ctx.combo_click("named/viridis")
        ctx.yield_(3)
        rec.check(
            session.state.spec.colormap.name == "viridis", f"colormap {session.state.spec.colormap}"
        )

    def t_measured_heatmap(ctx: Any) -> None:
        from designer.gui.jobs import measured_heat_segment

        def wait_heat(source: str) -> None:
            for _ in range(300):
                key = session.a.view.heat_key
                if key is not None and key[0] == source and session.workers.heat_idle():
                    return
                ctx.yield_()

        wait_preview(ctx)
        ctx.item_click("//Spectrum/Measured")
        ctx.yield_(2)
        rec.check(session.state.flags.heatmap_measured, "Measured checkbox did not switch")
        wait_heat("measured")
        ctx.yield_(3)
        image, window = session.a.view.image, session.a.view.window
        rec.check(image is not None and window is not None, "no preview image")
        if image is not None and window is not None and session.a.view.heat_bounds is not None:
            # The texture spans the preview's frequency grid: +-Nyquist of its pixel spacing.
            nyquist = image.shape[1] / (2.0 * (window[2] - window[0]))
            step = 2.0 * nyquist / measured_heat_segment(min(image.shape))
            expected = (-nyquist - step / 2, -nyquist - step / 2, nyquist - step / 2)
            got = session.a.view.heat_bounds
            rec.check(
                near((got[0], got[1], got[2]), expected, 1e-6),
                f"measured heat bounds {got}, expected {expected}",
            )
            rec.check(session.gl.textures["heat"].size[0] == measured_heat_segment(512), "size")
        ctx.item_click("//Spectrum/Measured")
        ctx.yield_(2)
        wait_heat("analytic")
        ctx.yield_(3)
        bounds = session.a.view.heat_bounds or (0.0, 0.0, 0.0, 0.0)
        visible = session.state.canvas.bounds()
        rec.check(near(bounds, visible, 1e-3), f"analytic heat bounds {bounds} vs {visible}")

    def t_export_image(ctx: Any) -> None:
        target = results_path.with_name("export.png")
        rec.notes["menu_window"] = session.probes.menu_window
        ctx.set_ref(f"//{session.probes.menu_window}")
        ctx.menu_click("File/Export Image...")
        ctx.yield_(2)
        rec.check(ctx.item_exists("//File path/##path"), "export prompt not shown")
        ctx.item_input_value("//File path/##path", str(target))
        for _ in range(100):  # the export renders 512^2 on the CPU
            if target.is_file():
                break
            ctx.yield_()
        rec.check(target.is_file(), f"{target} not written")
        if target.is_file():
            from PIL import Image

            with Image.open(target) as image:
                rec.check(image.size == (512, 512), f"exported size {image.size}")

    def t_export_shader(ctx: Any) -> None:
        target = results_path.with_name("export-page.html")
        ctx.set_ref(f"//{session.probes.menu_window}")
        ctx.menu_click("File/Export Shader...")
        ctx.yield_(2)
        ctx.set_ref("//File path")
        ctx.combo_click("target/Standalone WebGL2 page with pan and zoom")
        ctx.yield_(2)
        rec.check(session.dialog.target == "webgl", f"target {session.dialog.target}")
        rec.check(session.dialog.text.endswith(".html"), f"file name {session.dialog.text!r}")
        ctx.item_input_value("//File path/##path", str(target))
        ctx.yield_(3)
        rec.check(target.is_file(), f"{target} not written")
        if target.is_file():
            text = target.read_text()
            rec.check(text.startswith("<!DOCTYPE html>"), "not the WebGL page")
            rec.check(session.state.spec.name in text, "the page does not embed the spec")
        rec.check("exported webgl shader" in session.state.status, session.state.status)

    def t_export_texture_set(ctx: Any) -> None:
        directory = results_path.with_name("texture-set")
        ctx.set_ref(f"//{session.probes.menu_window}")
        ctx.menu_click("File/Export Texture Set...")
        ctx.yield_(2)
        ctx.set_ref("//File path")
        ctx.combo_click("size/256 x 256")
        ctx.yield_(2)
        rec.check(session.dialog.size == 256, f"size {session.dialog.size}")
        ctx.item_input_value("//File path/##path", str(directory))
        for _ in range(600):  # baked in a worker process
            if "exported texture set" in session.state.status:
                break
            ctx.yield_()
        rec.check("exported texture set" in session.state.status, session.state.status)
        gltf = sorted(directory.glob("*.gltf")) if directory.is_dir() else []
        rec.check(len(gltf) == 1, f"glTF files {gltf}")
        maps = sorted(p.name for p in directory.glob("*_*.*")) if directory.is_dir() else []
        for kind in ("height.exr", "albedo.png", "normal.png", "roughness.png", "metalness.png"):
            rec.check(any(name.endswith(kind) for name in maps), f"no {kind} in {maps}")

    def t_tile(ctx: Any) -> None:
        ctx.set_ref("//Preview")
        ctx.item_click("Tile")
        ctx.yield_(3)
        rec.check(session.state.flags.tile_preview, "Tile not on")
        rec.check(
            len(session.probes.preview_tiles) == 4, f"tiles drawn: {session.probes.preview_tiles}"
        )
        rec.check("internal error" not in session.state.status, session.state.status)
        ctx.item_click("Tile")
        ctx.yield_(3)
        rec.check(not session.state.flags.tile_preview, "Tile not off")
        rec.check(
            session.probes.preview_tiles == [], f"tiles still drawn: {session.probes.preview_tiles}"
        )

    def t_seed(ctx: Any) -> None:
        seed_ref = imgui.test_engine.TestRef(session.probes.widget_ids.get("seed", 0))
        ctx.item_input_value(seed_ref, "4000000000")  # above 2**31: a text field
        ctx.yield_(3)
        rec.check(session.state.spec.seed == 4_000_000_000, f"seed {session.state.spec.seed}")
        ctx.item_input_value(seed_ref, "99999999999")  # above 2**32 - 1: refused
        ctx.yield_(3)
        rec.check(session.state.spec.seed == 4_000_000_000, "out-of-range seed accepted")
        reason = session.state.field_errors.get("seed", "")
        rec.check("out of range" in reason, f"refusal reason {reason!r}")
        ctx.yield_(3)  # the widget must keep drawing (no exception with a large seed)
        rec.check("internal error" not in session.state.status, session.state.status)

    def write_exemplar() -> Path:
        import OpenImageIO as oiio
        from skimage import data

        exemplar = results_path.with_name("gravel.png")
        pixels = data.gravel()[:256, :320]  # 8-bit grey, not square
        output = oiio.ImageOutput.create(str(exemplar))
        output.open(str(exemplar), oiio.ImageSpec(320, 256, 1, oiio.UINT8))
        output.write_image(pixels[:, :, None].copy())
        output.close()
        return exemplar

    def t_import_image(ctx: Any) -> None:
        from designer.spectrum import display_extent

        exemplar = write_exemplar()
        before = session.state.spec
        ctx.set_ref(f"//{session.probes.menu_window}")
        ctx.menu_click("File/Import from image...")
        ctx.yield_(2)
        rec.check(session.dialog.mode == "import_image", f"dialog {session.dialog.mode}")
        ctx.item_input_value("//File path/##path", str(exemplar))
        for _ in range(3000):  # fitted in a worker process (a few seconds)
            if "imported" in session.state.status:
                break
            ctx.yield_()
        rec.check("imported" in session.state.status, session.state.status)
        fitted = session.state.spec
        rec.check(fitted != before, "design unchanged by the import")
        rec.check(1 <= len(fitted.regions) <= 8, f"{len(fitted.regions)} regions")
        rec.check(fitted.view.window == (0.0, 0.0, 1.0, 0.8), f"window {fitted.view.window}")
        rec.check(fitted.name == "gravel", f"name {fitted.name!r}")
        label = session.state.history.undo_label
        rec.check(label == "import from image", f"undo label {label!r}")
        texture = session.gl.textures.get("exemplar")
        rec.check(texture is not None and texture.size == (320, 256), f"texture {texture}")
        ctx.yield_(3)
        rec.check(ctx.window_info("//Exemplar").window is not None, "Exemplar window not shown")
        flags = session.state.flags
        rec.check(flags.heatmap_exemplar and not flags.heatmap_measured, "Exemplar not shown")
        ctx.item_click("//Spectrum/Exemplar")  # off: the analytic spectrum again
        ctx.yield_(3)
        rec.check(not flags.heatmap_exemplar, "Exemplar not unticked")
        for _ in range(300):
            if session.a.view.heat_key is not None and session.a.view.heat_key[0] == "analytic":
                break
            ctx.yield_()
        rec.check(
            session.a.view.heat_key is not None and session.a.view.heat_key[0] == "analytic", "heat"
        )
        ctx.item_click("//Spectrum/Exemplar")  # on again
        ctx.yield_(3)
        rec.check(flags.heatmap_exemplar, "Exemplar not ticked")
        key = session.a.view.heat_key
        rec.check(key is not None and key[0] == "exemplar", f"heat key {key}")
        if session.exemplar is not None and session.a.view.heat_bounds is not None:
            left, right, bottom, top = display_extent(session.exemplar.fx, session.exemplar.fy)
            got = session.a.view.heat_bounds
            rec.check(near(got, (left, bottom, right, top), 1e-9), f"heat bounds {got}")
            size = session.gl.textures["heat"].size
            rec.check(size == (session.exemplar.segment,) * 2, f"heat texture {size}")
        ctx.yield_(3)
        ctx.capture_reset()
        ctx.capture_set_filename(str(results_path.with_name("e2e-import.png")))
        rec.check(bool(ctx.capture_screenshot(0)), "capture_screenshot failed")
        ctrl, shift = imgui.Key.mod_ctrl, imgui.Key.mod_shift
        ctx.key_press(ctrl | imgui.Key.z)  # the import is one undo step
        ctx.yield_(2)
        rec.check(session.state.spec == before, "undo did not restore the design")
        ctx.key_press(ctrl | shift | imgui.Key.z)
        ctx.yield_(2)
        rec.check(session.state.spec == fitted, "redo did not re-apply the import")
        ctx.item_click("//Spectrum/Exemplar")
        ctx.yield_(2)
        rec.check(not session.state.flags.heatmap_exemplar, "Exemplar not unticked")

    def t_randomise_seed(ctx: Any) -> None:
        # Leaves the design unsaved on purpose: the "recovery" run expects it to be offered.
        before = session.state.spec.seed
        ctx.item_click("//Kernel/Randomise")
        ctx.yield_(2)
        rec.check(session.state.spec.seed != before, "seed unchanged")
        rec.check(session.state.dirty, "randomised design not marked unsaved")

    def t_material(ctx: Any) -> None:
        ctx.item_click("//Preview/Material...")  # also in hello_imgui's View menu
        ctx.yield_(4)
        rec.check(ctx.window_info("//Material").window is not None, "Material window not open")
        rec.check(session.gl.material is not None, "material panel not created")
        ctx.set_ref("//Material")
        ctx.combo_click("Mapping/solid")
        ctx.yield_(3)
        mapping = session.state.spec.material.mapping
        rec.check(mapping == "solid", f"material mapping {mapping}")
        for _ in range(200):  # first draft preview on llvmpipe
            if session.gl.material._textures:
                break
            ctx.yield_()
        rec.check(bool(session.gl.material._textures), "material preview never drawn")
        rec.check(session.gl.material.error is None, f"panel error {session.gl.material.error}")
        rec.check("internal error" not in session.state.status, session.state.status)

    def t_output(ctx: Any) -> None:
        import numpy as np

        ctx.set_ref("//Kernel")
        ctx.combo_click("output mode/phasor")
        ctx.yield_(2)
        ctx.combo_click("profile/square")
        ctx.yield_(3)
        output = session.state.spec.output
        rec.check((output.mode, output.profile) == ("phasor", "square"), f"output {output}")
        wait_preview(ctx)
        shown = session.a.view.spec
        rec.check(shown == session.state.spec, "preview not of the phasor design")
        image = session.a.view.image
        values = set() if image is None else set(np.unique(image).tolist())
        rec.check(values == {-1.0, 1.0}, f"square preview values {sorted(values)[:6]}")
        ctx.combo_click("output mode/gabor")
        ctx.yield_(3)
        output = session.state.spec.output
        rec.check((output.mode, output.profile) == ("gabor", "square"), f"output {output}")

    def t_animation(ctx: Any) -> None:
        import numpy as np

        from designer.gui.animation import with_animation
        from designer.gui.state import Edit

        before = session.state.spec
        session.apply(Edit(with_animation(before, phase_speed=2.0), "phase speed"))
        ctx.yield_(2)
        ctx.window_focus("//Animation")  # a tab behind Kernel
        ctx.yield_(2)
        ctx.set_ref("//Animation")
        ctx.item_click("play")
        ctx.yield_(20)
        rec.check(session.playback.playing, "play did not start the clock")
        ctx.item_click("pause")
        ctx.yield_(2)
        moment = session.playback.time
        rec.check(moment > 0.0 and not session.playback.playing, f"clock at {moment}")
        wait_preview(ctx)
        first = None if session.a.view.image is None else session.a.view.image.copy()
        session.playback.time = moment + 0.3
        ctx.yield_(2)
        wait_preview(ctx)
        second = session.a.view.image
        rec.check(
            first is not None and second is not None and not np.array_equal(first, second),
            "the preview did not move with the time",
        )
        session.playback.time = 0.0
        session.apply(Edit(before, "back"))
        ctx.window_focus("//Kernel")  # its tab in front again, as the later tests expect
        ctx.yield_(2)

    def t_help(ctx: Any) -> None:
        from designer.gui.shortcuts import GESTURES, SHORTCUTS, chord_text

        ctx.key_press(imgui.Key.f1)
        ctx.yield_(3)
        rec.check(session.help_open, "F1 did not open Help")
        rec.check(ctx.window_info("//Help").window is not None, "Help window not shown")
        lines = session.probes.drawn_lines.get("Help", [])
        for row in SHORTCUTS:  # every key of the table, with what it does
            for chord in row.chords:
                text = chord_text(chord)
                rec.check(
                    any(text in line and row.label in line for line in lines),
                    f"Help does not list {text} ({row.label})",
                )
        for gesture in GESTURES:
            rec.check(
                any(gesture.gesture in line and gesture.panel in line for line in lines),
                f"Help does not list {gesture.panel}: {gesture.gesture}",
            )
        ctx.capture_reset()
        ctx.capture_set_filename(str(results_path.with_name("e2e-help.png")))
        rec.check(bool(ctx.capture_screenshot(0)), "capture_screenshot failed")
        ctx.key_press(imgui.Key.f1)
        ctx.yield_(3)
        rec.check(not session.help_open, "F1 did not close Help")
        rec.check("Help" not in session.probes.drawn_lines, "Help still drawn")

    def wait_b(ctx: Any, frames: int = 400) -> None:
        compare = session.compare
        for _ in range(frames):
            view = compare.view
            if view.key is not None and view.key[0] == compare.held and compare.requested is None:
                if view.key[1] == session.state.shown_window and view.fidelity is not None:
                    return
            ctx.yield_()

    def t_compare_hold(ctx: Any) -> None:
        # Its own test: B's render and FFT estimate wait for A to be still and share a worker
        # process with the heat map; on a loaded machine that alone can take tens of seconds
        # (the engine's watchdog stops a test after 60 s).
        compare = session.compare
        wait_preview(ctx)
        ctx.key_press(imgui.Key.mod_ctrl | imgui.Key.b)  # Hold as B
        ctx.yield_(2)
        rec.check(compare.held == session.state.spec, "Hold as B did not hold the design")
        wait_b(ctx)
        rec.check(compare.view.fidelity is not None, "no fidelity for B")

    def t_compare(ctx: Any) -> None:
        import numpy as np

        from designer.colormap import apply_colormap
        from designer.gui.preview import rgba8

        compare = session.compare
        held = compare.held
        rec.check(held is not None, "nothing held (compare_hold)")
        if held is None:
            return
        # Edit A: region 1's F max. B stays as held.
        ref = imgui.test_engine.TestRef(session.probes.widget_ids.get("fmax0", 0))
        f_min, f_max = held.regions[0].frequency
        ctx.item_input_value(ref, f_max + 12.0)
        ctx.yield_(2)
        rec.check(session.state.spec != held, "the edit did not change A")
        rec.check(compare.held == held, "editing A changed B")
        wait_preview(ctx)
        ctx.key_press(imgui.Key.backslash)
        ctx.yield_(3)
        rec.check(compare.mode == "b", f"backslash: mode {compare.mode}")
        rec.check(
            session.probes.preview_texture_drawn == "preview_b",
            session.probes.preview_texture_drawn,
        )
        wait_b(ctx)
        ctx.yield_(2)
        tex_a, tex_b = session.gl.textures.get("preview"), session.gl.textures.get("preview_b")
        rec.check(tex_a is not None and tex_b is not None, "no A or B texture")
        if tex_a is not None and tex_b is not None:
            data_a, data_b = on_gl_thread(ctx, lambda: (tex_a.read(), tex_b.read()))
            pixels_a = np.frombuffer(data_a, np.uint8).astype(np.int64)
            pixels_b = np.frombuffer(data_b, np.uint8).astype(np.int64)
            rec.check(pixels_a.shape == pixels_b.shape, f"sizes {tex_a.size} {tex_b.size}")
            if pixels_a.shape == pixels_b.shape:
                differ = float((pixels_a != pixels_b).mean())  # share of bytes
                rec.check(differ > 0.05, f"B's texture is A's ({differ:.1%} of bytes differ)")
            # The texture on screen is a render of B over the shown window, read back from GL.
            size = tex_b.size[0]
            window = session.state.shown_window
            filtered = compare.view.key[3] if compare.view.key else False
            if session.gl.gpu is not None:
                gpu = session.gl.gpu
                image = on_gl_thread(
                    ctx, lambda: gpu.render(held, size, size, window, antialias=filtered)
                )
            else:
                from designer.api import render

                image = render(held, size, size, window, backend="cpu", antialias=filtered)
            stops, span = held.colormap.resolved_stops(), held.output.display_span
            expected = np.frombuffer(
                rgba8(apply_colormap(np.asarray(image), stops, span)), np.uint8
            ).astype(np.int64)
            if expected.shape == pixels_b.shape:
                worst = int(np.abs(expected - pixels_b).max())
                rec.check(worst <= 1, f"B's texture is not a render of B (max diff {worst})")
            else:
                rec.check(False, f"render of B {expected.shape} vs texture {pixels_b.shape}")
        # B is read-only: a paint on the canvas does nothing while B is shown.
        before = session.state.spec
        drag(ctx, (10.0, 100.0), (14.0, 130.0))
        rec.check(session.state.spec == before, "the canvas edited while B was shown")
        ctx.key_press(imgui.Key.y)
        ctx.yield_(3)
        rec.check(compare.mode == "split", f"Y: mode {compare.mode}")
        for _ in range(300):  # B's heat map for the canvas
            if compare.view.heat_bounds is not None and "heat_b" in session.gl.textures:
                break
            ctx.yield_()
        rec.check(compare.view.heat_bounds is not None, "no heat map of B")
        rec.check(
            session.probes.preview_texture_drawn == "preview|preview_b",
            session.probes.preview_texture_drawn,
        )
        lines = session.probes.drawn_lines.get("Compare", [])
        want = f"region 1 changed: frequency [{f_min:.4g}, {f_max:.4g}] -> "
        rec.check(any(line.startswith(want) for line in lines), f"Compare lines {lines}")
        rec.check(any(line.startswith("fidelity") and "B 0." in line for line in lines), "B fid")
        # Drag the split line 60 pixels to the right. The preview's toolbar wraps to the
        # panel's width, so no earlier click on it has scrolled the panel sideways.
        rec.check(
            ctx.window_info("//Preview").window.scroll.x == 0.0, "the Preview panel is scrolled"
        )
        x = session.probes.preview_split_x
        rect = session.probes.preview_rect
        rec.check(x is not None and rect is not None, "no split line")
        if x is not None and rect is not None:
            before_split = compare.split
            y = rect[1] + rect[3] * 0.5
            ctx.mouse_move_to_pos(imgui.ImVec2(x, y))
            ctx.mouse_down(0)
            for step in range(1, 7):
                ctx.mouse_move_to_pos(imgui.ImVec2(x + 10 * step, y))
            ctx.mouse_up(0)
            ctx.yield_(2)
            moved = (compare.split - before_split) * rect[2]
            rec.notes["split_drag_px"] = moved
            rec.check(abs(moved - 60.0) <= 2.0, f"the split line moved {moved:.1f} px, not 60")
            rec.check(session.state.preview_window is None, "the split drag panned the preview")
        ctx.yield_(3)
        ctx.capture_reset()
        ctx.capture_set_filename(str(results_path.with_name("e2e-compare.png")))
        rec.check(bool(ctx.capture_screenshot(0)), "capture_screenshot failed")
        rec.notes["compare_preview_rect"] = list(session.probes.preview_rect or ())
        rec.notes["compare_split_x"] = session.probes.preview_split_x
        ctx.item_click("//Compare/Release B")
        ctx.yield_(2)
        rec.check(compare.held is None and compare.mode == "a", "Release B")
        rec.check("internal error" not in session.state.status, session.state.status)

    # -- the file browser, drag and drop, File > Recent, the status bar ------------------------

    workdir = results_path.parent
    specs_dir = workdir / "specs"

    def browser() -> Any:
        opened = session.dialog.browser
        rec.check(opened is not None, "no file browser open")
        return opened

    def entry_names() -> list[str]:
        opened = session.dialog.browser
        return [e.name for e in opened.entries] if opened is not None else []

    def press(ctx: Any, key: Any, times: int = 1) -> None:
        for _ in range(times):
            ctx.key_press(key)
            ctx.yield_(1)
        ctx.yield_(1)

    def t_browser_open(ctx: Any) -> None:
        from designer.spec import replace, save_spec

        specs_dir.mkdir(exist_ok=True)
        variant = replace(session.state.spec, name="variant", seed=4321)
        save_spec(variant, specs_dir / "variant.json")
        (specs_dir / "notes.txt").write_text("not a spec")
        ctx.key_press(imgui.Key.mod_ctrl | imgui.Key.o)
        ctx.yield_(3)
        b = browser()
        if b is None:
            return
        rec.check(b.folder == workdir, f"opened in {b.folder}, not the design's folder")
        names = entry_names()
        rec.check("specs" in names and "saved.json" in names, f"entries {names}")
        rec.check(not any(n.endswith((".png", ".txt")) for n in names), f"not filtered: {names}")
        rec.check(names.index("specs") < names.index("saved.json"), "folders not first")
        press(ctx, imgui.Key.down_arrow, names.index("specs") + 1)
        press(ctx, imgui.Key.enter)
        rec.check(b.folder == specs_dir, f"Enter did not open the folder: {b.folder}")
        rec.check(entry_names() == ["variant.json"], f"in specs/: {entry_names()}")
        press(ctx, imgui.Key.backspace)  # empty name field: up one folder
        rec.check(b.folder == workdir, f"Backspace did not go up: {b.folder}")
        selected = entry_names()[b.selected] if b.selected is not None else None
        rec.check(selected == "specs", f"the folder left is not selected: {selected}")
        press(ctx, imgui.Key.enter)
        rec.check(b.folder == specs_dir, f"Enter did not open the folder again: {b.folder}")
        press(ctx, imgui.Key.down_arrow)
        rec.check(b.name == "variant.json", f"name field {b.name!r}")
        ctx.yield_(2)
        ctx.capture_reset()
        ctx.capture_set_filename(str(results_path.with_name("e2e-browser.png")))
        rec.check(bool(ctx.capture_screenshot(0)), "capture_screenshot failed")
        press(ctx, imgui.Key.enter)
        rec.check(not ctx.item_exists("//File path/##path"), "browser still open")
        rec.check(session.state.spec == variant, "the spec chosen was not opened")
        rec.check(session.state.path == str(specs_dir / "variant.json"), f"{session.state.path}")
        rec.check(session.state.status == f"opened {specs_dir / 'variant.json'}", "status")

    def t_browser_save_overwrite(ctx: Any) -> None:
        target = specs_dir / "variant.json"
        seed_ref = imgui.test_engine.TestRef(session.probes.widget_ids.get("seed", 0))
        ctx.item_input_value(seed_ref, "777")
        ctx.yield_(3)
        rec.check(session.state.spec.seed == 777, f"seed {session.state.spec.seed}")
        before = target.read_bytes()
        ctx.key_press(imgui.Key.mod_ctrl | imgui.Key.mod_shift | imgui.Key.s)
        ctx.yield_(3)
        b = browser()
        if b is None:
            return
        # Save As opens in its own last folder (the one t_save used), named as the design's file
        rec.check(b.folder == workdir and b.name == "variant.json", f"{b.folder} {b.name!r}")
        press(ctx, imgui.Key.down_arrow, entry_names().index("specs") + 1)
        press(ctx, imgui.Key.enter)  # opens specs/, the name typed is kept
        rec.check(b.folder == specs_dir and b.name == "variant.json", f"{b.folder} {b.name!r}")
        press(ctx, imgui.Key.enter)
        rec.check(ctx.item_exists("//File path/Replace"), "no overwrite confirmation")
        ctx.capture_reset()
        ctx.capture_set_filename(str(results_path.with_name("e2e-overwrite.png")))
        rec.check(bool(ctx.capture_screenshot(0)), "capture_screenshot failed")
        ctx.item_click("//File path/Keep")
        ctx.yield_(3)
        rec.check(target.read_bytes() == before, "Keep replaced the file")
        rec.check(session.state.dirty, "Keep saved the design")
        press(ctx, imgui.Key.enter)
        ctx.item_click("//File path/Replace")
        ctx.yield_(3)
        rec.check(load_spec(target).seed == 777, "Replace did not write the design")
        rec.check(not session.state.dirty, "still unsaved after Replace")
        rec.check(session.state.status == f"saved {target}", f"status {session.state.status!r}")
        rec.check(
            session.state.status_bar.kind == "done", f"status kind {session.state.status_bar.kind}"
        )
        ctx.key_press(imgui.Key.mod_ctrl | imgui.Key.mod_shift | imgui.Key.s)
        ctx.yield_(3)
        ctx.item_input_value("//File path/##path", "copy")  # a new name: no question
        ctx.yield_(3)
        copy = specs_dir / "copy.json"
        rec.check(copy.is_file() and load_spec(copy) == session.state.spec, "copy.json")
        rec.check(session.state.path == str(copy), f"path {session.state.path}")

    def t_browser_export_image(ctx: Any) -> None:
        import numpy as np

        from designer.api import render
        from designer.imageio import read_image

        ctx.set_ref(f"//{session.probes.menu_window}")
        ctx.menu_click("File/Export Image...")
        ctx.yield_(3)
        b = browser()
        if b is None:
            return
        rec.check(b.folder == workdir, f"export image opened in {b.folder}")  # its last folder
        names = entry_names()
        rec.check("export.png" in names and "saved.json" not in names, f"entries {names}")
        ctx.item_input_value("//File path/##path", "specs/browser-export.exr")
        target = specs_dir / "browser-export.exr"
        for _ in range(100):
            if target.is_file():
                break
            ctx.yield_()
        rec.check(target.is_file(), f"{target} not written")
        if target.is_file():
            pixels, _ = read_image(target)
            expected = render(session.state.spec, 512, 512, session.state.shown_window, "cpu")
            rec.check(pixels.shape == (512, 512, 1), f"shape {pixels.shape}")
            rec.check(bool(np.array_equal(pixels[..., 0], expected)), "EXR differs from render")
        rec.check(session.state.status == f"exported image to {target}", session.state.status)

    def drop(paths: list[Path]) -> None:
        """Call the C callback GLFW holds for the window, as GLFW does on a drop."""
        import ctypes

        import glfw
        from imgui_bundle.glfw_utils import glfw_window_hello_imgui

        window = glfw_window_hello_imgui()
        address = ctypes.cast(ctypes.pointer(window), ctypes.POINTER(ctypes.c_long)).contents
        _, c_callback = glfw._window_drop_callback_repository[address.value]
        names = (ctypes.c_char_p * len(paths))(*(str(p).encode() for p in paths))
        c_callback(window, len(paths), names)

    def t_drop(ctx: Any) -> None:
        from designer.spec import replace, save_spec

        rec.check(session.drop_callback is not None, f"no drop callback: {session.state.status}")
        before = session.state.spec
        dropped = replace(before, name="dropped", seed=99)
        save_spec(dropped, workdir / "dropped.json")
        drop([workdir / "dropped.json"])
        ctx.yield_(3)
        rec.check(session.state.spec == dropped, "dropped spec not loaded")
        label = session.state.history.undo_label
        rec.check(label == "open dropped.json", f"undo label {label!r}")
        ctx.key_press(imgui.Key.mod_ctrl | imgui.Key.z)
        ctx.yield_(2)
        rec.check(session.state.spec == before, "undo did not restore the design")
        drop([specs_dir / "notes.txt"])
        ctx.yield_(2)
        status = session.state.status
        rec.check(status.startswith("refused: notes.txt: not a spec"), f"status {status!r}")
        rec.check(session.state.spec == before, "a refused drop changed the design")
        drop([write_exemplar()])  # an image: the File > Import from image flow
        ctx.yield_(2)
        rec.check(session.state.status.startswith("fitting a design to"), session.state.status)
        for _ in range(3000):
            if "imported" in session.state.status:
                break
            ctx.yield_()
        rec.check(session.state.history.undo_label == "import from image", "no import")
        ctx.key_press(imgui.Key.mod_ctrl | imgui.Key.z)
        ctx.yield_(2)
        rec.check(session.state.spec == before, "undo did not undo the dropped image")
        if session.state.flags.heatmap_exemplar:  # as t_import_image leaves it: unticked
            ctx.item_click("//Spectrum/Exemplar")
            ctx.yield_(2)
        rec.check(not session.state.flags.heatmap_exemplar, "Exemplar not unticked")

    def t_recent(ctx: Any) -> None:
        from designer.gui.recent import read_recent

        listed = [r.path for r in read_recent()]
        # newest first: the dropped spec, Save As copy.json, the replaced and opened variant
        expected = [str(workdir / "dropped.json"), str(specs_dir / "copy.json")]
        expected.append(str(specs_dir / "variant.json"))
        rec.check(listed[:3] == expected, f"recent {listed}")
        (workdir / "dropped.json").unlink()  # greyed out from now on (and after the restart)
        rec.notes["recent"] = [r.path for r in read_recent()]
        rec.notes["recent_exists"] = [r.exists for r in read_recent()]
        ctx.set_ref(f"//{session.probes.menu_window}")
        ctx.menu_click("File/Recent/variant.json##recent2")
        ctx.yield_(3)
        rec.check(session.state.path == expected[2], f"Recent did not open: {session.state.path}")
        rec.check(session.state.spec == load_spec(expected[2]), "Recent opened another design")

    tests: list[tuple[str, TestFunc]] = [
        ("paint", t_paint),
        ("screenshot", t_screenshot),
        ("edge", t_edge),
        ("undo", t_undo),
        ("edit_number", t_edit_number),
        ("save", t_save),
        ("load_preset", t_load_preset),
        ("bad_preset", t_bad_preset),
        ("delete_key", t_delete_key),
        ("colormap", t_colormap),
        ("measured_heatmap", t_measured_heatmap),
        # before the (heavy on llvmpipe) Material window opens: the engine's watchdog is 60 s
        ("import_image", t_import_image),
        ("export_image", t_export_image),
        ("export_shader", t_export_shader),
        ("export_texture_set", t_export_texture_set),
        ("tile", t_tile),
        ("output", t_output),
        ("animation", t_animation),
        ("seed", t_seed),
        ("help", t_help),
        ("compare_hold", t_compare_hold),
        ("compare", t_compare),
        ("browser_open", t_browser_open),
        ("browser_save_overwrite", t_browser_save_overwrite),
        ("browser_export_image", t_browser_export_image),
        ("drop", t_drop),
        ("recent", t_recent),
        ("material", t_material),
        ("randomise_seed", t_randomise_seed),
    ]

    def wrap(name: str, func: TestFunc) -> TestFunc:
        def run(ctx: Any) -> None:
            import time

            rec.current = name
            start = time.perf_counter()
            try:
                func(ctx)
            except Exception:
                rec.errors[name] = traceback.format_exc()
            finally:
                if ctx.is_error():
                    rec.errors.setdefault(name, "test engine error (see log)")
                rec.done.append(name)
                seconds = rec.notes.setdefault("seconds", {})
                seconds[name] = round(time.perf_counter() - start, 2)

        return run

    def t_recovery(ctx: Any) -> None:
        rec.check(recovery_before is not None, "no recovery file from the previous run")
        rec.check(session.state.recovery_offer is not None, "recovery not offered")
        ctx.yield_(3)
        rec.check(ctx.item_exists("//Restore unsaved design?/Restore"), "restore prompt missing")
        ctx.item_click("//Restore unsaved design?/Restore")
        ctx.yield_(3)
        if recovery_before is not None:
            rec.check(session.state.spec == recovery_before.spec, "restored design differs")
        rec.check(session.state.dirty, "a restored design must count as unsaved")
        rec.check(session.state.recovery_offer is None, "offer not cleared")

    def t_recent_after_restart(ctx: Any) -> None:
        from designer.gui.recent import read_recent

        rec.notes["recent"] = [r.path for r in read_recent()]
        rec.notes["recent_exists"] = [r.exists for r in read_recent()]
        rec.check(bool(rec.notes["recent"]), "no recent files after the restart")
        ctx.set_ref(f"//{session.probes.menu_window}")
        ctx.menu_click("File/Recent")  # opens the submenu
        ctx.yield_(3)
        first = Path(rec.notes["recent"][0]).name if rec.notes["recent"] else ""
        rec.check(ctx.item_exists(f"//###Menu_01/{first}##recent0"), "File > Recent not listed")
        ctx.capture_reset()
        ctx.capture_set_filename(str(results_path.with_name("e2e-recent.png")))
        rec.check(bool(ctx.capture_screenshot(0)), "capture_screenshot failed")
        ctx.key_press(imgui.Key.escape)
        ctx.key_press(imgui.Key.escape)
        ctx.yield_(2)

    def t_tile_split(ctx: Any) -> None:
        compare = session.compare
        wait_preview(ctx)
        ctx.key_press(imgui.Key.mod_ctrl | imgui.Key.b)  # Hold as B
        ctx.yield_(2)
        held = compare.held
        rec.check(held is not None, "Hold as B did not hold the design")
        if held is None:
            return
        ref = imgui.test_engine.TestRef(session.probes.widget_ids.get("fmax0", 0))
        ctx.item_input_value(ref, held.regions[0].frequency[1] + 12.0)  # A differs from B
        ctx.yield_(2)
        ctx.set_ref("//Preview")
        ctx.item_click("Tile")
        ctx.yield_(3)
        wait_preview(ctx)
        wait_b(ctx)
        ctx.key_press(imgui.Key.y)  # A | B split
        ctx.yield_(3)
        rec.check(compare.mode == "split", f"Y: mode {compare.mode}")
        rec.check(
            len(session.probes.preview_tiles) == 4, f"tiles drawn: {session.probes.preview_tiles}"
        )
        rec.check(
            session.probes.preview_texture_drawn == "preview|preview_b",
            f"Tile + split drew {session.probes.preview_texture_drawn!r} (B's half must show B)",
        )
        rec.check(session.probes.preview_split_x is not None, "no split line over the tiles")
        ctx.capture_reset()
        ctx.capture_set_filename(str(results_path.with_name("e2e-tile-split.png")))
        rec.check(bool(ctx.capture_screenshot(0)), "capture_screenshot failed")
        check_split_pixels(ctx, "tile-split-pixels")  # B's copies show B's pixels, A's A's
        ctx.key_press(imgui.Key.backslash)  # B alone, tiled
        ctx.yield_(3)
        rec.check(
            session.probes.preview_texture_drawn == "preview_b",
            session.probes.preview_texture_drawn,
        )
        ctx.item_click("//Compare/Release B")
        ctx.item_click("//Preview/Tile")
        ctx.yield_(2)
        rec.check("internal error" not in session.state.status, session.state.status)

    def t_quit_question(ctx: Any) -> None:
        state = session.state
        rec.check(state.dirty, "the design should be unsaved here (tile_split edited it)")
        spec = state.spec
        ctx.set_ref(f"//{session.probes.menu_window}")
        ctx.menu_click("File/Quit")
        ctx.yield_(3)
        rec.check(ctx.item_exists("//Unsaved changes/Cancel"), "File > Quit did not ask")
        rec.check(not hello_imgui.get_runner_params().app_shall_exit, "File > Quit exited")
        ctx.item_click("//Unsaved changes/Cancel")
        ctx.yield_(3)
        rec.check(not imgui.is_popup_open("Unsaved changes"), "Cancel left the question open")
        rec.check(state.spec == spec and state.dirty, "Cancel changed the design")
        # The window's close button: hello_imgui asks callbacks.confirm_exit first.
        rec.check(params.callbacks.confirm_exit() is False, "the close button would exit")
        ctx.yield_(3)
        rec.check(ctx.item_exists("//Unsaved changes/Discard"), "the close button did not ask")
        ctx.item_click("//Unsaved changes/Cancel")
        ctx.yield_(3)
        rec.check(not hello_imgui.get_runner_params().app_shall_exit, "Cancel exited")

    def t_file_action_row(ctx: Any) -> None:
        folder = results_path.with_name("notes")
        folder.mkdir(exist_ok=True)
        (folder / "old.txt").write_text("")
        (folder / "design.json").write_text("{}")
        ctx.set_ref(f"//{session.probes.menu_window}")
        ctx.menu_click("File/Export Notes...")
        ctx.yield_(3)
        rec.check(session.dialog.mode == "export_notes", f"dialog {session.dialog.mode!r}")
        opened = session.dialog.browser
        rec.check(opened is not None and opened.name == "notes.txt", "the row's default name")
        if opened is not None:
            opened.navigate(folder)
            ctx.yield_(2)
            listed = [e.name for e in opened.entries]
            rec.check(listed == ["old.txt"], f"the browser lists {listed}, not the row's type")
        ctx.item_input_value("//File path/##path", str(folder / "mine"))
        ctx.yield_(3)
        rec.check(notes_written == [str(folder / "mine.txt")], f"written {notes_written}")
        rec.check("exported notes" in session.state.status, session.state.status)

    # -- what the house run checks on screen: the browser's drawn rows, the split's pixels ----

    def drawn_rows(ctx: Any) -> list[tuple[str, bool]]:
        """The rows the browser drew in the last frame, top to bottom: each row's label as the
        test engine finds it in the list (``[folder]`` or the file's name), and whether it is
        enabled (not greyed). A label in ``entries`` that imgui did not draw is left out."""
        opened = session.dialog.browser
        if opened is None:
            return []
        found: list[tuple[float, str, bool]] = []
        no_error = imgui.test_engine.TestOpFlags_.no_error
        for index, entry in enumerate(opened.entries):
            label = f"[{entry.name}]" if entry.is_dir else entry.name
            info = ctx.item_info(f"//File path/**/{label}##row{index}", no_error)
            if info is None or not info.id_:
                continue
            enabled = not (int(info.item_flags) & int(imgui.ItemFlags_.disabled))
            found.append((info.rect_full.min.y, label, enabled))
        rec.check(
            len(found) == len(session.browser.rows),
            f"{len(session.browser.rows)} rows drawn, {len(found)} found by their labels",
        )
        return [(label, enabled) for _, label, enabled in sorted(found)]

    def t_browser_rows(ctx: Any) -> None:
        folder = results_path.with_name("rows")
        for sub in ("zeta", "Alpha"):
            (folder / sub).mkdir(parents=True, exist_ok=True)
        for name in ("b.json", "A.json", "c.json"):
            (folder / name).write_text("{}")
        (folder / "photo.png").write_bytes(b"")
        folders = [("[Alpha]", True), ("[zeta]", True)]
        specs = [("A.json", True), ("b.json", True), ("c.json", True)]
        # File > Open: the folders, then the spec files, each by name (case-insensitive).
        ctx.key_press(imgui.Key.mod_ctrl | imgui.Key.o)
        ctx.yield_(3)
        ctx.item_input_value("//File path/##path", str(folder))  # an existing folder opens
        ctx.yield_(3)
        opened = session.dialog.browser
        rec.check(opened is not None and opened.folder == folder, f"not in {folder}")
        rows = drawn_rows(ctx)
        rec.notes["browser_rows_open"] = rows
        rec.check(rows == folders + specs, f"Open drew {rows}")
        ctx.item_click("//File path/Cancel")
        ctx.yield_(2)
        # Export Texture Set picks a folder: on *All files* the files are drawn greyed ...
        ctx.set_ref(f"//{session.probes.menu_window}")
        ctx.menu_click("File/Export Texture Set...")
        ctx.yield_(3)
        opened = session.dialog.browser
        if opened is None:
            rec.check(False, "Export Texture Set opened no browser")
            return
        rec.check(opened.show_all, "the folder picker did not open on All files")
        opened.navigate(folder)
        ctx.yield_(3)
        rows = drawn_rows(ctx)
        rec.notes["browser_rows_texture_set_all"] = rows
        greyed = [("A.json", False), ("b.json", False), ("c.json", False), ("photo.png", False)]
        rec.check(rows == folders + greyed, f"Export Texture Set (All files) drew {rows}")
        # ... and its own type, *Folders*, draws the folders alone.
        ctx.item_click("//File path/type")
        ctx.yield_(2)
        ctx.item_click("//##Combo_00/$$0/Folders")  # the combo popup; imgui.combo pushes the index
        ctx.yield_(3)
        rec.check(not opened.show_all, "the type combo did not pick Folders")
        rows = drawn_rows(ctx)
        rec.notes["browser_rows_texture_set_folders"] = rows
        rec.check(rows == folders, f"Export Texture Set (Folders) drew {rows}")
        ctx.item_click("//File path/Cancel")
        ctx.yield_(2)

    SPLIT_OWN_TOLERANCE = 2.0
    """Mean |screen - expected| (levels of 255, over R, G, B) allowed between a side of the
    split and the design it shows (the bilinear sampling of llvmpipe against numpy's)."""
    SPLIT_OTHER_MARGIN = 15.0
    """The least mean |screen - other design| a side must have (the designs differ)."""

    def colormapped(ctx: Any, spec: Any, size: int, window: Any, filtered: bool) -> Any:
        """``spec`` rendered over ``window`` as the preview does, colormapped: (size, size, 3)
        float64, rows top to bottom."""
        import numpy as np

        from designer.colormap import apply_colormap
        from designer.gui.preview import rgba8

        if session.gl.gpu is not None:
            gpu = session.gl.gpu
            image = on_gl_thread(
                ctx, lambda: gpu.render(spec, size, size, window, antialias=filtered)
            )
        else:
            from designer.api import render

            image = render(spec, size, size, window, backend="cpu", antialias=filtered)
        stops, span = spec.colormap.resolved_stops(), spec.output.display_span
        rgba = np.frombuffer(rgba8(apply_colormap(np.asarray(image), stops, span)), np.uint8)
        return rgba.reshape(size, size, 4)[..., :3].astype(np.float64)

    def sampled(image: Any, square: tuple[float, float, float, float], xs: Any, ys: Any) -> Any:
        """What a GL_LINEAR texture of ``image`` drawn over screen ``square`` (uv 0..1) shows at
        the screen pixels ``xs`` x ``ys`` (their centres; edges clamped)."""
        import numpy as np

        x0, y0, x1, y1 = square
        height, width = image.shape[:2]
        sx = np.clip((xs + 0.5 - x0) / (x1 - x0) * width - 0.5, 0, width - 1)
        sy = np.clip((ys + 0.5 - y0) / (y1 - y0) * height - 0.5, 0, height - 1)
        ix = np.minimum(np.floor(sx).astype(int), width - 2)
        iy = np.minimum(np.floor(sy).astype(int), height - 2)
        fx, fy = (sx - ix)[None, :, None], (sy - iy)[:, None, None]
        top = image[iy][:, ix] * (1 - fx) + image[iy][:, ix + 1] * fx
        bottom = image[iy + 1][:, ix] * (1 - fx) + image[iy + 1][:, ix + 1] * fx
        return top * (1 - fy) + bottom * fy

    def check_split_pixels(ctx: Any, name: str) -> None:
        """Screenshot the preview in the A | B split and check, square by square (one, or the
        four copies of *Tile*), that left of the split line the screen shows A's own render
        and right of it B's (each colormapped, sampled as the texture is drawn), within
        :data:`SPLIT_OWN_TOLERANCE`, and each side at least :data:`SPLIT_OTHER_MARGIN` away
        from the other design."""
        import numpy as np
        from PIL import Image

        compare = session.compare
        held, spec = compare.held, session.state.spec
        window = session.state.shown_window
        rect, split_x = session.probes.preview_rect, session.probes.preview_split_x
        scale = hello_imgui.final_app_window_screenshot_framebuffer_scale()
        if held is None or rect is None or split_x is None or compare.view.window != window:
            rec.check(False, f"no split to check: B window {compare.view.window} vs {window}")
            return
        rec.check(scale == 1.0, f"framebuffer scale {scale}")
        tex_a, tex_b = session.gl.textures["preview"], session.gl.textures["preview_b"]
        expected = {
            "a": colormapped(ctx, spec, tex_a.size[0], window, session.a.view.filter is not None),
            "b": colormapped(ctx, held, tex_b.size[0], window, compare.view.filter is not None),
        }
        io = imgui.get_io()
        ctx.mouse_move_to_pos(imgui.ImVec2(8.0, io.display_size.y - 4.0))  # no tooltip over it
        ctx.yield_(3)
        path = results_path.with_name(f"e2e-{name}.png")
        ctx.capture_reset()
        ctx.capture_set_filename(str(path))
        rec.check(bool(ctx.capture_screenshot(0)), "capture_screenshot failed")
        screen = np.asarray(Image.open(path).convert("RGB"), dtype=np.float64)
        x, y, side, _ = rect
        squares = session.probes.preview_tiles or [(x, y, x + side, y + side)]
        label_bottom = y + 28  # the "A" and "B" labels along the top
        figures: dict[str, list[float]] = {"a_own": [], "a_other": [], "b_own": [], "b_other": []}
        for square in squares:
            x0, y0, x1, y1 = square
            ys = np.arange(int(np.ceil(max(y0 + 2, label_bottom))), int(y1 - 2))
            parts = {
                "a": np.arange(int(np.ceil(x0 + 2)), int(min(x1 - 2, split_x - 3))),
                "b": np.arange(int(np.ceil(max(x0 + 2, split_x + 3))), int(x1 - 2)),
            }
            for shown, xs in parts.items():
                if len(xs) < 8 or len(ys) < 8:
                    continue
                other = "b" if shown == "a" else "a"
                pixels = screen[ys][:, xs]
                own = float(np.abs(pixels - sampled(expected[shown], square, xs, ys)).mean())
                far = float(np.abs(pixels - sampled(expected[other], square, xs, ys)).mean())
                figures[f"{shown}_own"].append(round(own, 2))
                figures[f"{shown}_other"].append(round(far, 2))
                rec.check(own <= SPLIT_OWN_TOLERANCE, f"{shown}'s side of {square}: {own:.1f}")
                rec.check(far >= SPLIT_OTHER_MARGIN, f"{shown}'s side shows {other}: {far:.1f}")
        rec.notes[f"{name}_pixels"] = figures
        rec.check(bool(figures["a_own"]) and bool(figures["b_own"]), f"sides checked {figures}")

    def t_split_pixels(ctx: Any) -> None:
        compare = session.compare
        wait_preview(ctx)
        ctx.key_press(imgui.Key.mod_ctrl | imgui.Key.b)  # Hold as B
        ctx.yield_(2)
        held = compare.held
        rec.check(held is not None, "Hold as B did not hold the design")
        if held is None:
            return
        seed_ref = imgui.test_engine.TestRef(session.probes.widget_ids.get("seed", 0))
        ctx.item_input_value(seed_ref, str(held.seed + 1))  # A: another seed, the same window
        ctx.yield_(3)
        rec.check(session.state.spec.seed == held.seed + 1, f"seed {session.state.spec.seed}")
        wait_preview(ctx)
        wait_b(ctx)
        ctx.key_press(imgui.Key.y)  # A | B split
        ctx.yield_(3)
        rec.check(compare.mode == "split", f"Y: mode {compare.mode}")
        check_split_pixels(ctx, "split-pixels")
        ctx.item_click("//Compare/Release B")
        ctx.yield_(2)
        rec.check(compare.held is None, "Release B")

    if mode == "recovery":
        tests = [("recovery", t_recovery), ("recent_after_restart", t_recent_after_restart)]
    elif mode == "house":
        tests = [
            ("file_action_row", t_file_action_row),
            ("browser_rows", t_browser_rows),
            ("split_pixels", t_split_pixels),
            ("tile_split", t_tile_split),
            ("quit_question", t_quit_question),
        ]

    only = os.environ.get("E2E_ONLY")
    if only:
        tests = [t for t in tests if t[0] in only.split(",")]

    def register() -> None:
        engine = hello_imgui.get_imgui_test_engine()
        io = imgui.test_engine.get_io(engine)
        io.config_run_speed = imgui.test_engine.TestRunSpeed.fast
        # On a shared 2-core machine (load 14 seen) the A/B scenarios wait for worker
        # processes long enough to pass the default 60 s per test; pytest's own timeout
        # (TIMEOUT) still bounds the whole run.
        io.config_watchdog_kill_test = 180.0
        io.config_log_to_tty = True
        for name, func in tests:
            test = imgui.test_engine.register_test(engine, "e2e", name)
            test.test_func = wrap(name, func)
            registered.append((name, test))
            imgui.test_engine.queue_test(engine, test)

    statuses: dict[str, str] = {}

    # The app's own before-render step (it shows the draft preview started this frame) runs
    # first: the scenarios exercise the app as it is, not with that step left out.
    app_before_render = params.callbacks.before_imgui_render

    def exit_when_done() -> None:
        if app_before_render is not None:
            app_before_render()
        run_gl_calls()
        if len(rec.done) < len(tests):
            return
        engine = hello_imgui.get_imgui_test_engine()
        if not imgui.test_engine.is_test_queue_empty(engine):
            return
        if not statuses:
            for name, test in registered:
                statuses[name] = test.output.status.name
        hello_imgui.get_runner_params().app_shall_exit = True

    params.callbacks.register_tests = register
    params.callbacks.before_imgui_render = exit_when_done
    hello_imgui.run(params)

    results = {
        "done": rec.done,
        "statuses": statuses,
        "failures": rec.failures,
        "errors": rec.errors,
        "notes": rec.notes,
        "frames": session.metrics.frame,
        "screenshot": str(screenshot_path),
        "gpu_note": session.gl.gpu_note,
    }
    results_path.write_text(json.dumps(results, indent=2, default=str) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
