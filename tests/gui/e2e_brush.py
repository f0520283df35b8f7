"""End-to-end driver of the variation brushes: the real app under the imgui test engine.

Usage: ``python tests/gui/e2e_brush.py RESULTS.json OUT_DIR PRESET.json``

Opens PRESET (stripes), picks the Comb brush in the Variation panel, drags a diagonal stroke
over the preview, then the Mask brush (erase) and a horizontal stroke, undoes the mask stroke,
paints it again, takes screenshots with the overlay (``OUT_DIR/e2e-brush-*.png``), saves with
Save As to ``OUT_DIR/painted.json`` and reopens the file: its maps must read back what was
painted and it must render as the edited design. Last, a live stroke: halfway through a comb
drag (the button still down) the design already reads the map so far and the preview's pixels
differ from a render of the design before the stroke (screenshot ``e2e-brush-live.png``
mid-drag); released, the stroke is one undo step. Results go to RESULTS.json for
``test_brush_e2e.py``.
"""

from __future__ import annotations

import json
import sys
import time
import traceback
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from imgui_bundle import hello_imgui, imgui

from designer.gui.app import Options, build_runner_params, make_session
from designer.spec import load_spec

TestFunc = Callable[[Any], None]


def main(argv: list[str]) -> int:
    results_path, out_dir, preset = Path(argv[0]), Path(argv[1]), argv[2]
    save_path = out_dir / "painted.json"
    session = make_session(preset, Options())
    params = build_runner_params(session)
    params.use_imgui_test_engine = True
    params.fps_idling.enable_idling = False
    failures: list[str] = []
    errors: dict[str, str] = {}
    notes: dict[str, Any] = {}
    done: list[str] = []
    current = [""]

    def check(condition: bool, message: str) -> None:
        if not condition:
            failures.append(f"{current[0]}: {message}")

    def wait_preview(ctx: Any, frames: int = 600) -> None:
        ctx.yield_(10)  # the edit reaches the scheduler first
        for _ in range(frames):
            if session.a.scheduler.is_final and not session.a.view.error:
                return
            ctx.yield_()

    def to_screen(u: float, v: float) -> Any:
        x, y, side, _ = session.probes.preview_rect
        return imgui.ImVec2(x + u * side, y + (1 - v) * side)

    def stroke(ctx: Any, start: tuple[float, float], end: tuple[float, float]) -> None:
        ctx.mouse_move_to_pos(to_screen(*start))
        ctx.mouse_down(0)
        for i in range(1, 13):
            t = i / 12
            ctx.mouse_move_to_pos(
                to_screen(start[0] + t * (end[0] - start[0]), start[1] + t * (end[1] - start[1]))
            )
        ctx.mouse_up(0)
        ctx.yield_(3)

    def screenshot(ctx: Any, name: str) -> None:
        wait_preview(ctx)
        ctx.yield_(3)
        ctx.capture_reset()
        ctx.capture_set_filename(str(out_dir / name))
        check(bool(ctx.capture_screenshot(0)), f"screenshot {name} failed")
        notes["preview_rect"] = list(session.probes.preview_rect or ())

    def t_comb(ctx: Any) -> None:
        wait_preview(ctx)
        ctx.window_focus("//Variation")
        ctx.yield_(2)
        ctx.item_click("//Variation/Comb")
        ctx.yield_(2)
        check(session.painting.tool == "comb", f"tool {session.painting.tool}")
        session.painting.radius = 0.15
        stroke(ctx, (0.15, 0.15), (0.85, 0.85))
        spec = session.state.spec
        rotation = spec.variation.rotation if spec.variation is not None else None
        check(
            rotation is not None and rotation.image is not None,
            f"no rotation map: {spec.variation}",
        )
        check(session.state.history.undo_label == "comb stroke", session.state.history.undo_label)
        from designer.fields import local_design

        frozen = local_design(spec, (0.5, 0.5))
        turned = frozen.regions[0].orientation[0] if frozen is not None else None
        notes["orientation_under_comb"] = turned
        check(turned is not None and abs((turned - 30.0 - 45.0 + 90) % 180 - 90) < 1.0, f"{turned}")
        screenshot(ctx, "e2e-brush-comb.png")

    def t_local(ctx: Any) -> None:
        from designer.fields import local_design

        ctx.mouse_move_to_pos(to_screen(0.5, 0.5))
        ctx.yield_(5)
        hover = session.painting.hover
        check(hover is not None, "no cursor point over the preview")
        if hover is None:
            return
        frozen = local_design(session.state.spec, hover)
        view = session.a.view
        fidelity = None
        for _ in range(900):  # the local theory takes ~1 s of quadrature on a worker
            ctx.mouse_move_to_pos(to_screen(0.5, 0.5))
            measured = view.measured
            if measured is not None and measured[0] == frozen and view.fidelity is not None:
                expected = view.expected
                if expected is not None and expected[0] == frozen:
                    fidelity = view.fidelity
                    break
            ctx.yield_()
        heat_key = view.heat_key
        check(heat_key is not None and heat_key[1] == frozen, "the canvas is not the local design")
        check(fidelity is not None, "no local measured spectrum and fidelity")
        notes["local_point"] = list(hover)
        notes["local_orientation"] = frozen.regions[0].orientation if frozen else None
        notes["local_fidelity"] = fidelity
        notes["whole_preview_note"] = "measured window 128^2 px around the cursor"
        ctx.capture_reset()
        ctx.capture_set_filename(str(out_dir / "e2e-brush-local.png"))
        check(bool(ctx.capture_screenshot(0)), "screenshot failed")
        ctx.mouse_move_to_pos(imgui.ImVec2(20, 900))  # away: the whole design again
        ctx.yield_(5)
        check(session.painting.hover is None, "hover kept after leaving the preview")

    def t_mask(ctx: Any) -> None:
        ctx.item_click("//Variation/Mask")
        ctx.yield_(2)
        session.painting.erase = True
        session.painting.radius = 0.1
        before = session.state.spec
        stroke(ctx, (0.1, 0.7), (0.9, 0.7))
        spec = session.state.spec
        mask = spec.regions[0].mask
        check(mask is not None and mask.image is not None, "no mask map")
        check(spec.variation == before.variation, "the mask stroke changed the rotation")
        check(session.state.history.undo_label == "mask stroke", session.state.history.undo_label)
        screenshot(ctx, "e2e-brush-mask-overlay.png")

    def t_undo(ctx: Any) -> None:
        with_mask = session.state.spec
        ctx.key_press(imgui.Key.mod_ctrl | imgui.Key.z)
        ctx.yield_(3)
        spec = session.state.spec
        check(spec.regions[0].mask is None, "undo left the mask")
        check(spec.variation == with_mask.variation, "undo of the mask stroke lost the comb")
        ctx.key_press(imgui.Key.mod_ctrl | imgui.Key.mod_shift | imgui.Key.z)
        ctx.yield_(3)
        check(session.state.spec == with_mask, "redo did not restore the mask stroke")
        ctx.key_press(imgui.Key.mod_ctrl | imgui.Key.z)  # undo one: the comb alone is saved
        ctx.yield_(3)
        stroke(ctx, (0.2, 0.3), (0.8, 0.3))  # another mask stroke instead
        check(session.state.spec.regions[0].mask is not None, "second mask stroke")

    def t_save_reopen(ctx: Any) -> None:
        ctx.key_press(imgui.Key.mod_ctrl | imgui.Key.mod_shift | imgui.Key.s)
        ctx.yield_(2)
        ctx.item_input_value("//File path/##path", str(save_path))
        ctx.yield_(3)
        check(save_path.is_file(), f"{save_path} not written")
        if not save_path.is_file():
            return
        reopened = load_spec(save_path)
        edited = session.state.spec
        rotation = reopened.variation.rotation if reopened.variation is not None else None
        mask = reopened.regions[0].mask
        check(rotation is not None and rotation.image == "painted_maps/rotation.exr", f"{rotation}")
        check(mask is not None and mask.image == "painted_maps/mask0.exr", f"{mask}")
        check((out_dir / "painted_maps" / "rotation.exr").is_file(), "rotation map missing")
        check((out_dir / "painted_maps" / "mask0.exr").is_file(), "mask map missing")
        from designer.api import render

        window = tuple(edited.view.window)
        a = render(edited, 96, 96, window, backend="cpu")
        b = render(reopened, 96, 96, window, backend="cpu")
        difference = float(np.abs(a - b).max())
        notes["render_difference"] = difference
        check(difference <= 1e-5, f"the reopened spec renders differently: {difference}")
        notes["render_std"] = float(a.std())

    def t_live(ctx: Any) -> None:
        from designer.api import render

        wait_preview(ctx)
        ctx.item_click("//Variation/Comb")
        ctx.yield_(2)
        session.painting.radius = 0.12
        before = session.state.spec
        before_label = session.state.history.undo_label
        ctx.mouse_move_to_pos(to_screen(0.1, 0.9))
        ctx.mouse_down(0)
        for i in range(1, 7):  # half of the drag to (0.9, 0.1)
            t = 0.5 * i / 6
            ctx.mouse_move_to_pos(to_screen(0.1 + 0.8 * t, 0.9 - 0.8 * t))
        ctx.yield_(20)  # still held: the live spec (every 0.1 s) and its draft preview
        live_spec = session.state.spec
        view = session.a.view
        check(session.painting.live is not None, "the stroke is not live while the button is down")
        check(live_spec != before, "the design did not change during the stroke")
        check(view.spec == live_spec, "the preview does not show the live design")
        if view.image is not None and view.window is not None:
            side = view.image.shape[0]
            old = render(before, side, side, tuple(view.window), backend="cpu")
            moved = float(np.abs(np.asarray(view.image, dtype=np.float64) - old).max())
            notes["live_preview_side"] = side
            notes["live_preview_max_change"] = moved
            check(moved > 0.1, f"the preview mid-stroke equals the design before it ({moved})")
        else:
            check(False, "no preview image mid-stroke")
        ctx.capture_reset()
        ctx.capture_set_filename(str(out_dir / "e2e-brush-live.png"))
        check(bool(ctx.capture_screenshot(0)), "live screenshot failed")
        for i in range(1, 7):
            t = 0.5 + 0.5 * i / 6
            ctx.mouse_move_to_pos(to_screen(0.1 + 0.8 * t, 0.9 - 0.8 * t))
        ctx.mouse_up(0)
        ctx.yield_(3)
        check(session.painting.live is None, "the stroke is still live after the release")
        after = session.state.spec
        check(after != live_spec, "the release did not apply the whole stroke")
        check(session.state.history.undo_label == "comb stroke", session.state.history.undo_label)
        ctx.key_press(imgui.Key.mod_ctrl | imgui.Key.z)
        ctx.yield_(3)
        check(session.state.spec == before, "one undo did not take the whole stroke back")
        check(session.state.history.undo_label == before_label, "the stroke left extra steps")
        ctx.key_press(imgui.Key.mod_ctrl | imgui.Key.mod_shift | imgui.Key.z)
        ctx.yield_(3)
        check(session.state.spec == after, "redo did not restore the stroke")

    tests: list[tuple[str, TestFunc]] = [
        ("comb", t_comb),
        ("local", t_local),
        ("mask", t_mask),
        ("undo", t_undo),
        ("save_reopen", t_save_reopen),
        ("live", t_live),
    ]
    registered: list[Any] = []
    statuses: dict[str, str] = {}

    def wrap(name: str, func: TestFunc) -> TestFunc:
        def run(ctx: Any) -> None:
            current[0] = name
            start = time.perf_counter()
            try:
                func(ctx)
            except Exception:
                errors[name] = traceback.format_exc()
            finally:
                if ctx.is_error():
                    errors.setdefault(name, "test engine error (see log)")
                done.append(name)
                notes.setdefault("seconds", {})[name] = round(time.perf_counter() - start, 2)

        return run

    def register() -> None:
        engine = hello_imgui.get_imgui_test_engine()
        io = imgui.test_engine.get_io(engine)
        io.config_run_speed = imgui.test_engine.TestRunSpeed.fast
        io.config_watchdog_kill_test = 180.0
        io.config_log_to_tty = True
        for name, func in tests:
            test = imgui.test_engine.register_test(engine, "brush", name)
            test.test_func = wrap(name, func)
            registered.append((name, test))
            imgui.test_engine.queue_test(engine, test)

    app_before_render = params.callbacks.before_imgui_render

    def exit_when_done() -> None:
        if app_before_render is not None:
            app_before_render()
        if len(done) < len(tests):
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
        "done": done,
        "statuses": statuses,
        "failures": failures,
        "errors": errors,
        "notes": notes,
        "frames": session.metrics.frame,
    }
    results_path.write_text(json.dumps(results, indent=2, default=str) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
