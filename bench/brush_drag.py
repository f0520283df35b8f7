"""The app painting one Comb stroke on the preview, timed (run by ``bench/bench_brush.py``).

Usage: ``python bench/brush_drag.py PRESET.json STEPS METRICS.json`` (under ``xvfb-run``
without a display). The imgui test engine (as the GUI tests) picks the Comb brush in the
Variation panel once the app has settled, presses on the preview and moves the mouse across it
in STEPS frames, then releases. Writes the frame intervals while the button is down
(``paint_frame_mean_ms``, ``paint_frame_p95_ms``), the same for the frames before the stroke
(``idle_frame_mean_ms``), and the time from the release to the full-resolution preview of the
painted design (``release_to_full_preview_ms``: the last scratch map, the render), and how
live the stroke was: the designs made from the map so far while the button was down
(``live_designs``) and the preview images shown meanwhile (``live_previews``).
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path
from typing import Any


def main(argv: list[str]) -> int:
    """Paint one stroke; write the figures to ``argv[2]``."""
    from imgui_bundle import hello_imgui, imgui

    from designer.gui.app import Options, build_runner_params, make_session
    from designer.gui.preview import frame_stats

    preset, steps, out = argv[0], int(argv[1]), Path(argv[2])
    session = make_session(preset, Options())
    params = build_runner_params(session)
    params.use_imgui_test_engine = True
    params.fps_idling.enable_idling = False
    phase = ["idle"]
    times: dict[str, list[float]] = {"idle": [], "paint": []}
    last = [time.perf_counter()]
    figures: dict[str, Any] = {}
    released = [0.0]
    live = {"designs": 0, "previews": 0, "serial": 0, "spec": None}

    def to_screen(u: float, v: float) -> Any:
        x, y, side, _ = session.probes.preview_rect
        return imgui.ImVec2(x + u * side, y + (1 - v) * side)

    def settle(ctx: Any) -> None:
        for _ in range(3000):
            if session.a.scheduler.is_final and session.workers.idle():
                return
            ctx.yield_()

    def paint(ctx: Any) -> None:
        settle(ctx)
        ctx.window_focus("//Variation")
        ctx.yield_(2)
        ctx.item_click("//Variation/Comb")
        session.painting.radius = 0.15
        ctx.mouse_move_to_pos(to_screen(0.1, 0.1))
        settle(ctx)
        phase[0] = "idle"
        ctx.yield_(60)
        ctx.mouse_down(0)
        phase[0] = "paint"
        for i in range(1, steps + 1):
            t = i / steps
            ctx.mouse_move_to_pos(to_screen(0.1 + 0.8 * t, 0.1 + 0.8 * t))
        phase[0] = "done"
        ctx.mouse_up(0)
        released[0] = time.perf_counter()
        ctx.yield_(12)
        settle(ctx)
        figures["release_to_full_preview_ms"] = (time.perf_counter() - released[0]) * 1e3
        figures["painted"] = session.state.history.undo_label

    def register() -> None:
        engine = hello_imgui.get_imgui_test_engine()
        io = imgui.test_engine.get_io(engine)
        io.config_run_speed = imgui.test_engine.TestRunSpeed.fast
        io.config_watchdog_kill_test = 600.0
        test = imgui.test_engine.register_test(engine, "bench", "paint")
        test.test_func = paint
        imgui.test_engine.queue_test(engine, test)

    app_before_render = params.callbacks.before_imgui_render

    def timed() -> None:
        now = time.perf_counter()
        if phase[0] in times:
            times[phase[0]].append(now - last[0])
        last[0] = now
        if phase[0] == "paint":
            if session.state.spec != live["spec"]:
                live["designs"] += live["spec"] is not None
                live["spec"] = session.state.spec
            if session.a.view.serial != live["serial"]:
                live["previews"] += 1
        live["serial"] = session.a.view.serial
        if phase[0] == "idle":
            live["spec"] = session.state.spec
        if app_before_render is not None:
            app_before_render()
        if "painted" in figures:
            hello_imgui.get_runner_params().app_shall_exit = True

    params.callbacks.register_tests = register
    params.callbacks.before_imgui_render = timed
    hello_imgui.run(params)
    idle = times["idle"][-60:]
    paint_mean, paint_p95 = frame_stats(times["paint"][1:])
    idle_mean, idle_p95 = frame_stats(idle)
    figures.update(
        paint_frames=len(times["paint"]),
        paint_frame_mean_ms=paint_mean * 1e3,
        paint_frame_p95_ms=paint_p95 * 1e3,
        idle_frame_mean_ms=idle_mean * 1e3,
        idle_frame_p95_ms=idle_p95 * 1e3,
        gpu_note=session.gl.gpu_note,
        live_designs=live["designs"],
        live_previews=live["previews"],
    )
    out.write_text(json.dumps(figures, indent=2, default=str) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
