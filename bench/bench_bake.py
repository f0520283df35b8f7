"""Time the texture-set bake: a 2048 x 2048 set (height EXR, five PNGs, glTF) per backend.

Each run bakes into a fresh temporary directory and reports the total seconds and the part
spent rendering the noise (the rest: maps, normals, PNG/EXR encoding, glTF)::

    python bench/bench_bake.py                               # gpu and cpu, 2048^2
    python bench/bench_bake.py --size 1024 --backend gpu
    python bench/bench_bake.py --preset presets/tileable-fabric.json
"""

from __future__ import annotations

import argparse
import os
import platform
import tempfile
import time
from pathlib import Path

from record import append_record, headless_gl_renderer

import designer
from designer import api, baking

ROOT = Path(__file__).resolve().parent.parent


def _bake_seconds(spec: designer.NoiseSpec, size: int, backend: str) -> tuple[float, float]:
    render_seconds = 0.0
    original = api.render

    def timed(*args: object, **kwargs: object) -> object:
        nonlocal render_seconds
        start = time.perf_counter()
        result = original(*args, **kwargs)  # type: ignore[arg-type]
        render_seconds += time.perf_counter() - start
        return result

    api.render = timed  # type: ignore[assignment]
    try:
        with tempfile.TemporaryDirectory(prefix="bench-bake-") as temp:
            start = time.perf_counter()
            baking.bake(spec, temp, size, backend=backend)  # type: ignore[arg-type]
            total = time.perf_counter() - start
    finally:
        api.render = original
    return total, render_seconds


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--size", type=int, default=2048)
    parser.add_argument("--backend", nargs="+", default=["gpu", "cpu"])
    parser.add_argument("--preset", default=str(ROOT / "presets" / "tileable-stone-floor.json"))
    args = parser.parse_args()
    spec = designer.load_spec(args.preset)
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(
        f"bake {spec.name!r} {args.size}x{args.size}, {platform.processor() or platform.machine()},"
        f" {os.cpu_count()} cpus, load {load:.1f}"
    )
    figures: list[tuple[str, float, str]] = []
    for backend in args.backend:
        with tempfile.TemporaryDirectory(prefix="bench-bake-warm-") as warm:
            baking.bake(spec, warm, 64, backend=backend)  # type: ignore[arg-type]
        total, render = _bake_seconds(spec, args.size, backend)
        print(f"  {backend}: {total:6.2f} s total ({render:.2f} s rendering the noise)")
        case = f"{spec.name} {args.size}², {backend}"
        figures += [(f"{case}, total", total, "s"), (f"{case}, rendering the noise", render, "s")]
    gl_renderer = headless_gl_renderer() if "gpu" in args.backend else None
    append_record(__file__, figures, gl_renderer=gl_renderer, notes="texture-set bake")


if __name__ == "__main__":
    main()
