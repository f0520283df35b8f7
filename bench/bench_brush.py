"""Frame time of the designer while painting a Comb stroke on the preview, as a ratio to the
empty window (the bound of the designer's drag frame, ``bench/bench_gui.py``).

Runs ``bench/empty_window.py`` before and after (the floor is their mean) and in between
``bench/brush_drag.py`` on ``presets/stripes.json``: one stroke of STEPS frames across the
preview with the Comb brush (radius 0.15, the overlay on). Painting is live: the frames while
dragging stamp the new stretch of the stroke, draw the overlay from the map so far, the brush
circle and the stroke line, and about every 0.1 s make the design read the map so far (a
scratch map, a draft preview of it); the release's cost (the last map, the full render) shows
in the time to the full-resolution preview. The designer's bound for a drag frame is the
region drag's (``bench/bench_gui.py``, the same ratio to the empty window).

Usage: ``python bench/bench_brush.py [--steps N] [--frames N]``
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from bench_gui import ROOT, empty_window
from record import append_record


def paint_run(steps: int, state_dir: Path) -> dict[str, float]:
    """Run ``bench/brush_drag.py``; its figures."""
    metrics = state_dir / "brush.json"
    command = [
        sys.executable,
        str(ROOT / "bench" / "brush_drag.py"),
        str(ROOT / "presets" / "stripes.json"),
        str(steps),
        str(metrics),
    ]
    if not os.environ.get("DISPLAY") and shutil.which("xvfb-run") is not None:
        command = ["xvfb-run", "-a", "-s", "-screen 0 1600x1000x24", *command]
    env = dict(os.environ)
    env["GABOR_DESIGNER_STATE_DIR"] = str(state_dir)
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(ROOT), env.get("PYTHONPATH")]))
    proc = subprocess.run(
        command, cwd=ROOT, env=env, capture_output=True, text=True, timeout=900, check=False
    )
    if proc.returncode != 0 or not metrics.is_file():
        raise SystemExit(f"brush run failed ({proc.returncode}):\n{proc.stdout}\n{proc.stderr}")
    data: dict[str, float] = json.loads(metrics.read_text())
    return data


def main() -> int:
    """Measure and record."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--steps", type=int, default=90, help="frames of the stroke")
    parser.add_argument("--frames", type=int, default=200, help="frames of the empty window")
    args = parser.parse_args()
    load = os.getloadavg()
    with tempfile.TemporaryDirectory() as tmp:
        before = empty_window(args.frames, Path(tmp))
        paint = paint_run(args.steps, Path(tmp))
        after = empty_window(args.frames, Path(tmp))
    floor = 0.5 * (before["frame_mean_ms"] + after["frame_mean_ms"])
    ratio = paint["paint_frame_mean_ms"] / floor
    print(
        f"empty window {floor:.1f} ms ({before['frame_mean_ms']:.1f}, {after['frame_mean_ms']:.1f})"
    )
    print(
        f"painting: {paint['paint_frame_mean_ms']:.1f} ms mean, {paint['paint_frame_p95_ms']:.1f}"
        f" ms p95 over {paint['paint_frames']} frames = {ratio:.1f}x the empty window"
    )
    print(f"idle before the stroke: {paint['idle_frame_mean_ms']:.1f} ms")
    print(f"release -> full preview: {paint['release_to_full_preview_ms']:.0f} ms")
    print(
        f"live: {paint['live_designs']} designs, {paint['live_previews']} preview images shown"
        " during the stroke"
    )
    append_record(
        __file__,
        [
            ("empty window frame time", floor, "ms"),
            ("frame time while painting", paint["paint_frame_mean_ms"], "ms"),
            ("painting / empty window", ratio, "x"),
            ("frame time while painting, p95", paint["paint_frame_p95_ms"], "ms"),
            ("idle frame time (same run)", paint["idle_frame_mean_ms"], "ms"),
            ("release -> full preview", paint["release_to_full_preview_ms"], "ms"),
            ("live designs during the stroke", paint["live_designs"], "count"),
            ("preview images shown during the stroke", paint["live_previews"], "count"),
        ],
        notes=(
            f"live comb stroke of {args.steps} frames on stripes, overlay on; "
            f"{paint.get('gpu_note', '')}; load {load[0]:.2f}"
        ),
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
