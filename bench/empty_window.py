"""The fill-rate floor of the machine: an empty hello_imgui docking window, timed.

Same window size, menu bar, status bar, background colour and renderer options as the designer
(no MSAA, no idling), but no panels: what every frame costs before the app draws anything.
``bench/bench_gui.py`` runs it in the same session as the designer and prints the designer's
frame times as ratios to it.

Usage: ``python bench/empty_window.py FRAMES METRICS.json`` (under ``xvfb-run`` without a
display). Writes ``{"frames": N, "frame_mean_ms": ..., "frame_p95_ms": ..., "cpu_mean_ms": ...}``
(``cpu_mean_ms``: CPU seconds of the process, llvmpipe's threads included, per frame).
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path


def main(argv: list[str]) -> int:
    """Run the empty window for ``argv[0]`` frames; write the figures to ``argv[1]``."""
    from imgui_bundle import hello_imgui, imgui

    from designer.gui.app import BACKGROUND, WINDOW_SIZE
    from designer.gui.preview import frame_stats

    frames = int(argv[0])
    times: list[float] = []
    cpu_times: list[float] = []
    last: list[float] = []

    def tick() -> None:
        now, cpu = time.perf_counter(), time.process_time()
        if last:
            times.append(now - last[0])
            cpu_times.append(cpu - last[1])
        last[:] = [now, cpu]
        if len(times) >= frames:
            hello_imgui.get_runner_params().app_shall_exit = True

    params = hello_imgui.RunnerParams()
    params.app_window_params.window_title = "empty"
    params.app_window_params.window_geometry.size = WINDOW_SIZE
    params.app_window_params.restore_previous_geometry = False
    params.imgui_window_params.default_imgui_window_type = (
        hello_imgui.DefaultImGuiWindowType.provide_full_screen_dock_space
    )
    params.imgui_window_params.show_menu_bar = True
    params.imgui_window_params.show_status_bar = True
    params.imgui_window_params.background_color = imgui.ImVec4(*BACKGROUND)
    params.renderer_backend_options.open_gl_options.anti_aliasing_samples = 0
    params.fps_idling.enable_idling = False
    params.ini_disable = True
    params.callbacks.pre_new_frame = tick
    hello_imgui.run(params)
    mean, p95 = frame_stats(times[1:])
    cpu_mean = frame_stats(cpu_times[1:])[0]
    figures = {
        "frames": float(len(times)),
        "frame_mean_ms": mean * 1e3,
        "frame_p95_ms": p95 * 1e3,
        "cpu_mean_ms": cpu_mean * 1e3,
    }
    Path(argv[1]).write_text(json.dumps(figures, indent=2) + "\n")
    print(
        f"empty window frame time: mean {mean * 1e3:.2f} ms, p95 {p95 * 1e3:.2f} ms; "
        f"cpu time per frame {cpu_mean * 1e3:.2f} ms"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
