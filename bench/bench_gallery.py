"""Time the shipped gallery: every preset in presets/ rendered at 512 x 512.

For each backend and job count asked for, the gallery is built into a fresh temporary
directory (every preset rendered, spectra computed, files written), then built once more into
the same directory (incremental: nothing to render, only the contact sheet and the page)::

    python bench/bench_gallery.py                      # backend auto, 1 job
    python bench/bench_gallery.py --backend cpu --jobs 1 2
    python bench/bench_gallery.py --size 256 --presets presets/stripes.json
"""

from __future__ import annotations

import argparse
import platform
import sys
import tempfile
import time
import warnings
from pathlib import Path

from record import append_record, headless_gl_renderer

from designer import __version__
from designer.gallery import build_gallery

ROOT = Path(__file__).resolve().parent.parent


def _run(presets: list[Path], size: int, backend: str, jobs: int) -> tuple[float, float, str]:
    with tempfile.TemporaryDirectory(prefix="bench-gallery-") as temp:
        out = Path(temp) / "gallery"
        start = time.perf_counter()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)  # auto's CPU fallback
            fresh = build_gallery(presets, out, size, jobs, False, backend, progress=False)
        fresh_seconds = time.perf_counter() - start
        start = time.perf_counter()
        again = build_gallery(presets, out, size, jobs, False, fresh.backend, progress=False)
        incremental_seconds = time.perf_counter() - start
    failed = [p.name for p in fresh.presets if not p.ok]
    if failed:
        print(f"  warning: failed presets: {', '.join(failed)}", file=sys.stderr)
    cached = len(again.by_status("cached"))
    if cached != len(fresh.presets) - len(failed):
        print(f"  warning: incremental run rendered {len(again.by_status('rendered'))}")
    return fresh_seconds, incremental_seconds, fresh.backend


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark; see the module docstring.

    Parameters
    ----------
    argv : list of str, optional
        Command-line arguments (default ``sys.argv[1:]``).

    Returns
    -------
    int
        Exit status.
    """
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=512, help="render size, pixels (512)")
    parser.add_argument(
        "--backend",
        nargs="+",
        default=["auto"],
        choices=["auto", "gpu", "cpu"],
        help="backends to time (auto)",
    )
    parser.add_argument("--jobs", type=int, nargs="+", default=[1], help="job counts (1)")
    parser.add_argument(
        "--presets",
        type=Path,
        nargs="+",
        default=[ROOT / "presets"],
        help="preset files or directories (presets/)",
    )
    args = parser.parse_args(argv)
    from designer.gallery import preset_files

    presets = preset_files(args.presets)
    print(
        f"gabor-designer {__version__}, Python {platform.python_version()}, "
        f"{platform.machine()}, {len(presets)} presets at {args.size}x{args.size}"
    )
    print(
        f"{'backend':>8} {'jobs':>4} {'fresh (s)':>10} {'incremental (s)':>16} {'per preset':>11}"
    )
    figures: list[tuple[str, float, str]] = []
    used_gpu = False
    for backend in args.backend:
        for jobs in args.jobs:
            fresh, incremental, used = _run(presets, args.size, backend, jobs)
            shown = backend if backend == used else f"{backend}->{used}"
            used_gpu = used_gpu or used == "gpu"
            case = f"{len(presets)} presets at {args.size}², {shown}, {jobs} job(s)"
            figures += [(f"{case}, fresh", fresh, "s"), (f"{case}, incremental", incremental, "s")]
            print(
                f"{shown:>8} {jobs:>4} {fresh:>10.2f} {incremental:>16.2f} "
                f"{fresh / len(presets):>10.2f}s",
                flush=True,
            )
    append_record(
        __file__,
        figures,
        gl_renderer=headless_gl_renderer() if used_gpu else None,
        notes=f"gabor-designer {__version__}, the whole gallery, then the incremental rebuild",
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
