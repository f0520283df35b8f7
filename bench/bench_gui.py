"""Frame times of the GUI: idle, while dragging a region, and time to the full preview.

Runs the app twice in a subprocess (under ``xvfb-run`` when there is no ``DISPLAY``):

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

from rich.console import Console
from rich.table import Table

ROOT = Path(__file__).resolve().parents[1]


def _command(args: list[str]) -> list[str]:
    base = [sys.executable, "-m", "designer.gui", *args]
    if os.environ.get("DISPLAY") or shutil.which("xvfb-run") is None:
        return base
    return ["xvfb-run", "-a", "-s", "-screen 0 1600x1000x24", *base]


def run(args: list[str], backend: str, state_dir: Path) -> dict[str, float]:
    """Run the GUI with ``args`` and return its metrics (see ``designer.gui.app.report``)."""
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


def main() -> int:
    """Run both measurements and print a table."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--frames", type=int, default=200, help="frames of the idle run")
    parser.add_argument("--backend", default="auto", choices=["auto", "gpu", "cpu"])
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        idle = run(["--frames", str(args.frames)], args.backend, Path(tmp))
        drag = run(["--replay-drag"], args.backend, Path(tmp))
    table = Table(title=f"GUI frame times (preview backend: {args.backend})")
    table.add_column("measurement")
    table.add_column("value", justify="right")
    table.add_row("idle frame time, mean", f"{idle['frame_mean_ms']:.1f} ms")
    table.add_row("idle frame time, p95", f"{idle['frame_p95_ms']:.1f} ms")
    table.add_row("frame time while dragging, mean", f"{drag.get('drag_frame_mean_ms', 0):.1f} ms")
    table.add_row("frame time while dragging, p95", f"{drag.get('drag_frame_p95_ms', 0):.1f} ms")
    table.add_row(
        "release -> full 512^2 preview", f"{drag.get('full_preview_after_drag_ms', 0):.0f} ms"
    )
    table.add_row(
        "FFT estimate updates/s while dragging", f"{drag.get('drag_fft_updates_per_s', 0):.1f}"
    )
    table.add_row("python time per frame, idle, mean", f"{idle['python_mean_ms']:.1f} ms")
    table.add_row("python time per frame, drag run, mean", f"{drag['python_mean_ms']:.1f} ms")
    Console().print(table)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
