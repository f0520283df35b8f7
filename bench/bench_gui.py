"""Frame times of the GUI: idle, while dragging a region, and time to the full preview.

First the fill-rate floor of the machine: ``bench/empty_window.py``, an empty hello_imgui
docking window of the same size and renderer options (no MSAA); every figure is also printed
as a ratio to its frame time (and CPU time per frame), measured in the same run, before and
after the designer (the floor is their mean: it moves by up to ~30 % from one run to the next).
In between it runs the app twice in a subprocess (under ``xvfb-run`` when there is no
``DISPLAY``):

1. ``python -m designer.gui --frames N``: mean and 95th-percentile frame time with the
   default design on screen;
2. ``python -m designer.gui --replay-drag``: once the app has settled (first full preview,
   thumbnails and expected spectrum done), a scripted drag of region 1 (90 frames, F up by
   a quarter, theta round by 40 degrees) through the same code path as a mouse drag; reports
   the frame times during the drag and the time from the release until the full-resolution
   (512^2) preview of the final design is on screen.

Usage: ``python bench/bench_gui.py [--frames N] [--backend auto|gpu|cpu]``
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

from record import append_record
from rich.console import Console
from rich.table import Table

ROOT = Path(__file__).resolve().parents[1]


def _command(args: list[str]) -> list[str]:
    base = [sys.executable, "-m", "designer.gui", *args]
    if os.environ.get("DISPLAY") or shutil.which("xvfb-run") is None:
        return base
    return ["xvfb-run", "-a", "-s", "-screen 0 1600x1000x24", *base]


def run(args: list[str], backend: str, state_dir: Path) -> dict[str, float]:
    """Run the GUI with ``args`` and return its metrics (see ``designer.gui.metrics.report``)."""
    metrics = state_dir / "metrics.json"
    env = dict(os.environ)
    env["GABOR_DESIGNER_STATE_DIR"] = str(state_dir)
    env["GABOR_DESIGNER_GUI_BACKEND"] = backend
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(ROOT), env.get("PYTHONPATH")]))
    proc = subprocess.run(
        _command([*args, "--metrics", str(metrics)]),
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=900,
        check=False,
    )
    if proc.returncode != 0 or not metrics.is_file():
        raise SystemExit(f"GUI run failed ({proc.returncode}):\n{proc.stdout}\n{proc.stderr}")
    data: dict[str, float] = json.loads(metrics.read_text())
    return data


def empty_window(frames: int, state_dir: Path) -> dict[str, float]:
    """Run ``bench/empty_window.py`` for ``frames`` frames; its metrics."""
    metrics = state_dir / "empty.json"
    command = [sys.executable, str(ROOT / "bench" / "empty_window.py"), str(frames), str(metrics)]
    if not os.environ.get("DISPLAY") and shutil.which("xvfb-run") is not None:
        command = ["xvfb-run", "-a", "-s", "-screen 0 1600x1000x24", *command]
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(ROOT), env.get("PYTHONPATH")]))
    proc = subprocess.run(
        command, cwd=ROOT, env=env, capture_output=True, text=True, timeout=600, check=False
    )
    if proc.returncode != 0 or not metrics.is_file():
        raise SystemExit(f"empty window failed ({proc.returncode}):\n{proc.stdout}\n{proc.stderr}")
    data: dict[str, float] = json.loads(metrics.read_text())
    return data


def _load() -> str:
    try:
        return " / ".join(f"{value:.2f}" for value in os.getloadavg())
    except OSError:
        return "?"


def main() -> int:
    """Run both measurements and print a table."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--frames", type=int, default=200, help="frames of the idle run")
    parser.add_argument("--backend", default="auto", choices=["auto", "gpu", "cpu"])
    args = parser.parse_args()
    load_before = _load()
    with tempfile.TemporaryDirectory() as tmp:
        # the floor is measured before and after the designer and averaged: from one run of
        # the empty window to the next its frame time moves by up to ~30 % on this machine
        empty_before = empty_window(args.frames, Path(tmp))
        idle = run(["--frames", str(args.frames)], args.backend, Path(tmp))
        drag = run(["--replay-drag"], args.backend, Path(tmp))
        empty_after = empty_window(args.frames, Path(tmp))
    floor = 0.5 * (empty_before["frame_mean_ms"] + empty_after["frame_mean_ms"])
    cpu_floor = 0.5 * (empty_before["cpu_mean_ms"] + empty_after["cpu_mean_ms"])

    def ratio(value: float, base: float) -> str:
        return f"{value / base:.1f}x" if base > 0 else "-"

    title = f"GUI frame times (preview backend: {args.backend}; load {load_before} -> {_load()})"
    table = Table(title=title)
    table.add_column("measurement")
    table.add_column("value", justify="right")
    table.add_column("/ empty window", justify="right")
    table.add_row(
        "empty window frame time, mean",
        f"{floor:.1f} ms",
        "1.0x",
    )
    table.add_row(
        "  (before / after the designer)",
        f"{empty_before['frame_mean_ms']:.1f} / {empty_after['frame_mean_ms']:.1f} ms",
    )
    table.add_row("empty window cpu time per frame", f"{cpu_floor:.1f} ms", "1.0x")
    table.add_row(
        "idle frame time, mean",
        f"{idle['frame_mean_ms']:.1f} ms",
        ratio(idle["frame_mean_ms"], floor),
    )
    table.add_row("idle frame time, p95", f"{idle['frame_p95_ms']:.1f} ms")
    table.add_row(
        "idle cpu time per frame",
        f"{idle['cpu_mean_ms']:.1f} ms",
        ratio(idle["cpu_mean_ms"], cpu_floor),
    )
    drag_mean = drag.get("drag_frame_mean_ms", 0.0)
    table.add_row("frame time while dragging, mean", f"{drag_mean:.1f} ms", ratio(drag_mean, floor))
    table.add_row("frame time while dragging, p95", f"{drag.get('drag_frame_p95_ms', 0):.1f} ms")
    drag_cpu = drag.get("drag_cpu_mean_ms", 0.0)
    table.add_row(
        "cpu time per frame while dragging", f"{drag_cpu:.1f} ms", ratio(drag_cpu, cpu_floor)
    )
    table.add_row(
        "release -> full 512^2 preview", f"{drag.get('full_preview_after_drag_ms', 0):.0f} ms"
    )
    table.add_row(
        "FFT estimate updates/s while dragging", f"{drag.get('drag_fft_updates_per_s', 0):.1f}"
    )
    table.add_row(
        "preview drafts/s while dragging", f"{drag.get('drag_preview_updates_per_s', 0):.1f}"
    )
    table.add_row("python time per frame, idle, mean", f"{idle['python_mean_ms']:.1f} ms")
    table.add_row("python time per frame, drag run, mean", f"{drag['python_mean_ms']:.1f} ms")
    Console().print(table)
    append_record(
        __file__,
        [
            ("empty window frame time", floor, "ms"),
            ("idle frame time", idle["frame_mean_ms"], "ms"),
            ("idle / empty window", idle["frame_mean_ms"] / floor, "x"),
            ("frame time while dragging", drag_mean, "ms"),
            ("dragging / empty window", drag_mean / floor, "x"),
            ("frame time while dragging, p95", drag.get("drag_frame_p95_ms", 0.0), "ms"),
            ("cpu time per drag frame", drag_cpu, "ms"),
            ("release -> full 512² preview", drag.get("full_preview_after_drag_ms", 0.0), "ms"),
            ("preview drafts/s while dragging", drag.get("drag_preview_updates_per_s", 0.0), "1/s"),
        ],
        notes=f"preview backend {args.backend}; load {load_before} -> {_load()}",
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
