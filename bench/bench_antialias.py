"""Cost of anti-aliasing (analytic filtering): Msamples/s with and without, CPU and GPU.

Renders the contract's Lagae demo spec (a = 0.05 per pixel, F0 = 0.0625, 64 impulses per
kernel) at 512^2 over windows 1, 4 and 16 times the image side (zoomed out: each pixel then
covers 1, 4 or 16 noise units, and the filtered kernel reaches ceil(R / sqrt(m)) cells), once
plain and once with ``antialias=True``. GPU figures are the renderer's chosen method for the
plain render (binned or direct) and always direct for the filtered one. Best of a few runs
after a warm-up.

Usage: ``python bench/bench_antialias.py [--size N] [--repeats N] [--no-gpu]``
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable

from bench_reference import lagae_spec  # the Lagae demo spec, one definition
from record import append_record, headless_gl_renderer
from rich.console import Console
from rich.table import Table

import designer
from designer.params import noise_params, pixel_filter


def best_seconds(run: Callable[[], object], repeats: int) -> float:
    run()  # warm-up (program compilation, tables)
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        run()
        best = min(best, time.perf_counter() - start)
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=512)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--no-gpu", action="store_true")
    args = parser.parse_args()
    spec = lagae_spec((0.0, 360.0))
    params = noise_params(spec)
    size = args.size
    backends = ["cpu"] if args.no_gpu else ["cpu", "gpu"]
    table = Table(title=f"anti-aliasing cost, {size}^2, Lagae demo spec (Msamples/s)")
    for column in ("backend", "zoom out", "reach (cells)", "plain", "anti-aliased", "ratio"):
        table.add_column(column, justify="right")
    recorded: list[tuple[str, float, str]] = []
    for backend in backends:
        for zoom in (1, 4, 16):
            window = (0.0, 0.0, float(size * zoom), float(size * zoom))
            reach = pixel_filter(params, (float(zoom), float(zoom))).reach[0]
            figures = []
            for antialias in (False, True):
                seconds = best_seconds(
                    lambda antialias=antialias, window=window, backend=backend: designer.render(
                        spec, size, size, window, backend=backend, antialias=antialias
                    ),
                    args.repeats,
                )
                figures.append(size * size / seconds / 1e6)
            case = f"{backend}, zoomed out {zoom}x"
            recorded += [
                (f"{case}, plain", figures[0], "Msamples/s"),
                (f"{case}, anti-aliased", figures[1], "Msamples/s"),
            ]
            table.add_row(
                backend,
                f"{zoom}x",
                str(reach),
                f"{figures[0]:.2f}",
                f"{figures[1]:.2f}",
                f"{figures[1] / figures[0]:.2f}",
            )
    Console().print(table)
    append_record(
        __file__,
        recorded,
        gl_renderer=None if args.no_gpu else headless_gl_renderer(),
        notes=f"Lagae demo, {size}², best of {args.repeats}",
    )


if __name__ == "__main__":
    main()
