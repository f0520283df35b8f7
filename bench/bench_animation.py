"""Frames per second of an animation against a still render of the same spec, on the GPU.

Prints frames per second (best of several runs after one warm-up, readback included) of a
``SIZE`` x ``SIZE`` render of the same spec

- ``still``: the spec without its animation (``t = 0`` renders this program too);
- ``animated t``: frames of the animated spec at times ``t = 1 / 24, 2 / 24, ...`` (the phase
  term compiled in, a different ``u_anim_time`` per frame, drift moving the window);
- ``animated loop``: the same with ``loop`` (the rounded speeds' form of the phase term);

for the GPU renderer's binned and direct methods (``designer.gpu.GpuRenderer``), all in the
same run on the same device, with the ratio to ``still``. The spec is the animated-lava-boil
preset (isotropic, 64 impulses per kernel) over its window; ``--cpu`` adds the numpy
reference (slow: a few frames).

Usage: ``python bench/bench_animation.py [--size 512] [--frames 24] [--repeats 3] [--cpu]``
"""

from __future__ import annotations

import argparse
import os
import time
from collections.abc import Callable
from pathlib import Path

from record import append_record, ratio_row
from rich.console import Console
from rich.table import Table

from designer.api import render_cpu
from designer.gpu import GpuRenderer, create_headless_context
from designer.spec import NoiseSpec, load_spec, replace

PRESET = Path(__file__).resolve().parent.parent / "presets" / "animated-lava-boil.json"


def best_fps(render_frame: Callable[[float], object], frames: int, repeats: int) -> float:
    """Best frames per second over ``repeats`` runs of ``frames`` frames, after a warm-up."""
    render_frame(0.5)  # warm-up: shader compilation, sigma, allocations
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        for index in range(frames):
            render_frame((index + 1) / 24.0)
        best = min(best, time.perf_counter() - start)
    return frames / best


def main() -> None:
    """Print the benchmark table and record it."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=512)
    parser.add_argument("--frames", type=int, default=24)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--cpu", action="store_true", help="also time the numpy reference")
    args = parser.parse_args()
    size = args.size
    animated = load_spec(PRESET)
    still = replace(animated, animation={})
    free = replace(animated, animation={"phase_speed": 0.5, "drift": [0.05, 0.02]})
    cases: list[tuple[str, NoiseSpec, bool]] = [
        ("still", still, False),
        ("animated t (phase + drift)", free, True),
        ("animated loop", animated, True),
    ]
    ctx = create_headless_context()
    renderers = {method: GpuRenderer(ctx, method=method) for method in ("binned", "direct")}
    console = Console(width=150)
    console.print(
        f"device: {ctx.info['GL_RENDERER']} ({ctx.info['GL_VERSION']}), {os.cpu_count()} CPU "
        f"cores, load average at start " + ", ".join(f"{v:.2f}" for v in os.getloadavg())
    )
    columns = ["frames", "GPU binned fps", "ratio", "GPU direct fps", "ratio"]
    if args.cpu:
        columns += ["CPU ref fps", "ratio"]
    table = Table(title=f"{animated.name}, {size}², frames per second (best of runs)")
    for column in columns:
        table.add_column(column, justify="right")
    base: dict[str, float] = {}
    figures: list[tuple[str, float, str]] = []
    for label, spec, moving in cases:
        rates: dict[str, float] = {}
        for method, renderer in renderers.items():

            def frame(
                t: float,
                renderer: GpuRenderer = renderer,
                spec: NoiseSpec = spec,
                moving: bool = moving,
            ) -> None:
                renderer.render(spec, size, size, time=t if moving else None)

            rates[method] = best_fps(frame, args.frames, args.repeats)
        if args.cpu:

            def cpu_frame(t: float, spec: NoiseSpec = spec, moving: bool = moving) -> None:
                render_cpu(spec, size, size, time=t if moving else None)

            rates["cpu"] = best_fps(cpu_frame, 2, 1)
        if not base:
            base = dict(rates)
        cells, found = ratio_row(label, rates, base, "still", "frames/s")
        figures += found
        table.add_row(*cells)
    console.print(table)
    console.print(
        "ratio: against the still render of the same column. Load average at end "
        + ", ".join(f"{v:.2f}" for v in os.getloadavg())
    )
    append_record(
        __file__,
        figures,
        gl_renderer=ctx.info["GL_RENDERER"],
        notes=f"{animated.name} preset, {size}², {args.frames} frames per run, best of runs",
    )
    for renderer in renderers.values():
        renderer.release()


if __name__ == "__main__":
    main()
