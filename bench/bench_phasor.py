"""Cost of phasor outputs against the plain Gabor noise, on the GPU and the CPU reference.

Prints Msamples/s (best of several runs after one warm-up, readback included) of the same
spec rendered as

- ``gabor``: the plain noise ``n`` (R32F, ``Re Z`` only);
- ``phasor <profile>``: the value of a phasor output (``Z`` summed, RGBA32F target);
- ``phasor + channels``: value, phase and intensity in one pass (all three read back);

for the GPU renderer (``designer.gpu.GpuRenderer``; binned and direct methods) and the numpy
reference (``designer.reference.render_slice``), all in the same run on the same device, with
the ratio to ``gabor``. The spec is the contract's Lagae demo (bandwidth 0.05, 64 impulses
per kernel, F0 = 0.0625 cycles per pixel at 45 degrees) over ``[0, 0, N, N]``.

Usage: ``python bench/bench_phasor.py [--size 512] [--repeats 3] [--cpu-repeats 2]``
"""

from __future__ import annotations

import argparse
import functools
import os
import time
from collections.abc import Callable, Sequence

from bench_reference import lagae_spec  # the Lagae demo spec, one definition
from record import append_record, ratio_row
from rich.console import Console
from rich.table import Table

from designer.gpu import GpuRenderer, create_headless_context
from designer.params import noise_params, pixel_centers
from designer.reference import render_slice
from designer.spec import NoiseSpec, replace

CHANNELS = ("value", "phase", "intensity")



def best_rate(render: Callable[[], object], samples: int, repeats: int) -> float:
    """Best Msamples/s over ``repeats`` runs after one warm-up."""
    render()  # warm-up: shader compilation, sigma, allocations
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        render()
        best = min(best, time.perf_counter() - start)
    return samples / best / 1e6


def cases(spec: NoiseSpec) -> list[tuple[str, NoiseSpec, Sequence[str] | None]]:
    """(label, spec, channels) of every variant measured."""
    rows: list[tuple[str, NoiseSpec, Sequence[str] | None]] = [("gabor", spec, None)]
    for profile in ("sine", "square"):
        phasor = replace(spec, output={"mode": "phasor", "profile": profile})
        rows.append((f"phasor {profile}", phasor, None))
    square = replace(spec, output={"mode": "phasor", "profile": "square"})
    rows.append(("phasor square + channels", square, CHANNELS))
    return rows


def main() -> None:
    """Print the benchmark table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=512)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--cpu-repeats", type=int, default=2)
    args = parser.parse_args()
    size = args.size
    window = (0.0, 0.0, float(size), float(size))
    samples = size * size
    ctx = create_headless_context()
    renderers = {method: GpuRenderer(ctx, method=method) for method in ("binned", "direct")}
    console = Console(width=150)
    console.print(
        f"device: {ctx.info['GL_RENDERER']} ({ctx.info['GL_VERSION']}), {os.cpu_count()} CPU "
        f"cores, load average at start " + ", ".join(f"{v:.2f}" for v in os.getloadavg())
    )
    table = Table(title=f"Lagae demo (45 degrees), {size}², Msamples/s (best of runs)")
    for column in ("output", "GPU binned", "ratio", "GPU direct", "ratio", "CPU ref", "ratio"):
        table.add_column(column, justify="right")
    base: dict[str, float] = {}
    xs, ys = pixel_centers(window, size, size)
    figures: list[tuple[str, float, str]] = []
    for label, spec, channels in cases(lagae_spec((45.0, 45.0))):
        rates: dict[str, float] = {}
        for method, renderer in renderers.items():
            render = functools.partial(renderer.render, spec, size, size, window, channels=channels)
            rates[method] = best_rate(render, samples, args.repeats)
        params = noise_params(spec)
        cpu = functools.partial(render_slice, params, xs, ys, channels=channels)
        rates["cpu"] = best_rate(cpu, samples, args.cpu_repeats)
        if not base:
            base = dict(rates)
        cells, found = ratio_row(label, rates, base, "gabor", "Msamples/s")
        figures += found
        table.add_row(*cells)
    console.print(table)
    console.print(
        "ratio: against the plain Gabor output of the same column. Load average at end "
        + ", ".join(f"{v:.2f}" for v in os.getloadavg())
    )
    append_record(
        __file__,
        figures,
        gl_renderer=ctx.info["GL_RENDERER"],
        notes=f"Lagae demo, 45 degrees, {size}², best of runs",
    )
    for renderer in renderers.values():
        renderer.release()


if __name__ == "__main__":
    main()
