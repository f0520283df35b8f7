"""Cost of variation across the plane: the same design with and without fields.

Prints Msamples/s (best of several runs after one warm-up, readback included) of

- ``plain``: two regions (one direction at F 24, an isotropic band 10-16), no variation;
- ``varied``: the same design with an image rotation field (a 256 x 256 16-bit map of a smooth
  swirl, bilinear, wrap "repeat") and a mask on each region (two 8-bit 256 x 256 maps, one the
  complement of the other, so the mixture changes across the view);
- ``varied (ramps)``: the same with analytic fields (a vortex rotation, linear masks);

for the GPU renderer (``designer.gpu.GpuRenderer``; binned and direct methods) and the numpy
reference (``designer.reference.render_slice``), all in the same run on the same device, with
the ratio ``varied / plain`` (target >= 0.5x on the GPU). The view is 2 x 2 noise units,
bandwidth 16, 64 impulses per kernel.

Usage: ``python bench/bench_variation.py [--size 512] [--repeats 3] [--cpu-repeats 2]``
"""

from __future__ import annotations

import argparse
import functools
import json
import os
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import OpenImageIO as oiio
from record import append_record, ratio_row
from rich.console import Console
from rich.table import Table

from designer.gpu import GpuRenderer, create_headless_context
from designer.params import noise_params, pixel_centers
from designer.reference import render_slice
from designer.spec import NoiseSpec, load_spec

WINDOW = (0.0, 0.0, 2.0, 2.0)


def best_rate(render: Callable[[], object], samples: int, repeats: int) -> float:
    """Best Msamples/s over ``repeats`` runs after one warm-up."""
    render()  # warm-up: shader compilation, sigma, map reading, allocations
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        render()
        best = min(best, time.perf_counter() - start)
    return samples / best / 1e6


def write_map(path: Path, pixels: np.ndarray, pixel_type: Any) -> None:
    """Write a one-channel map with OpenImageIO."""
    height, width = pixels.shape
    out = oiio.ImageOutput.create(str(path))
    out.open(str(path), oiio.ImageSpec(width, height, 1, pixel_type))
    out.write_image(np.ascontiguousarray(pixels[:, :, None]))
    out.close()


def specs(folder: Path) -> dict[str, NoiseSpec]:
    """The plain design and its two varied forms, written to ``folder`` with their maps."""
    side = 256
    u, v = np.meshgrid(np.linspace(0, 1, side), np.linspace(0, 1, side))
    swirl = (np.arctan2(v - 0.5, u - 0.5) / np.pi * 0.5 + 0.5 + 0.3 * np.sin(6 * u)) % 1.0
    write_map(folder / "rotation.png", np.round(swirl * 65535).astype(np.uint16), oiio.UINT16)
    blend = 0.5 + 0.5 * np.sin(2 * np.pi * u) * np.cos(2 * np.pi * v)
    write_map(folder / "mask_a.png", np.round(blend * 255).astype(np.uint8), oiio.UINT8)
    write_map(folder / "mask_b.png", np.round((1 - blend) * 255).astype(np.uint8), oiio.UINT8)
    plain: dict[str, Any] = {
        "format": "gabor-noise-spec",
        "version": 4,
        "name": "bench-variation",
        "seed": 3,
        "kernel": {"bandwidth": 16.0, "impulses_per_kernel": 64},
        "regions": [
            {"frequency": [24, 24], "orientation": [0, 0]},
            {"frequency": [10, 16], "orientation": [0, 360]},
        ],
        "view": {"window": list(WINDOW)},
    }
    images = json.loads(json.dumps(plain))
    images["variation"] = {
        "rotation": {"image": "rotation.png", "range": [0, 180], "wrap": "repeat"}
    }
    images["regions"][0]["mask"] = {"image": "mask_a.png"}
    images["regions"][1]["mask"] = {"image": "mask_b.png"}
    ramps = json.loads(json.dumps(plain))
    ramps["variation"] = {"rotation": {"vortex": {"center": [1, 1]}}}
    ramp = {"from": [0, 0], "to": [2, 0]}
    ramps["regions"][0]["mask"] = {"linear": {**ramp, "values": [1, 0]}}
    ramps["regions"][1]["mask"] = {"linear": {**ramp, "values": [0, 1]}}
    found = {}
    for name, data in (("plain", plain), ("varied", images), ("varied (ramps)", ramps)):
        path = folder / f"{name.replace(' ', '_').strip('()')}.json"
        path.write_text(json.dumps(data), encoding="utf-8")
        found[name] = load_spec(path)
    return found


def main() -> None:
    """Print the benchmark table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=512)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--cpu-repeats", type=int, default=2)
    args = parser.parse_args()
    size = args.size
    samples = size * size
    ctx = create_headless_context()
    renderers = {method: GpuRenderer(ctx, method=method) for method in ("binned", "direct")}
    console = Console(width=150)
    console.print(
        f"device: {ctx.info['GL_RENDERER']} ({ctx.info['GL_VERSION']}), {os.cpu_count()} CPU "
        f"cores, load average at start " + ", ".join(f"{v:.2f}" for v in os.getloadavg())
    )
    table = Table(title=f"variation across the plane, {size}², Msamples/s (best of runs)")
    for column in ("design", "GPU binned", "ratio", "GPU direct", "ratio", "CPU ref", "ratio"):
        table.add_column(column, justify="right")
    xs, ys = pixel_centers(WINDOW, size, size)
    figures: list[tuple[str, float, str]] = []
    base: dict[str, float] = {}
    with tempfile.TemporaryDirectory() as folder:
        for label, spec in specs(Path(folder)).items():
            rates: dict[str, float] = {}
            for method, renderer in renderers.items():
                render = functools.partial(renderer.render, spec, size, size, WINDOW)
                rates[method] = best_rate(render, samples, args.repeats)
            params = noise_params(spec)
            cpu = functools.partial(render_slice, params, xs, ys)
            rates["cpu"] = best_rate(cpu, samples, args.cpu_repeats)
            if not base:
                base = dict(rates)
            cells, found = ratio_row(label, rates, base, "plain", "Msamples/s")
            figures += found
            table.add_row(*cells)
    console.print(table)
    console.print(
        "ratio: against the plain design of the same column. Load average at end "
        + ", ".join(f"{v:.2f}" for v in os.getloadavg())
    )
    append_record(
        __file__,
        figures,
        gl_renderer=ctx.info["GL_RENDERER"],
        notes=f"2 regions, image rotation + 2 image masks (and ramps), {size}², best of runs",
    )
    for renderer in renderers.values():
        renderer.release()


if __name__ == "__main__":
    main()
