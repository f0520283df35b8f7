"""Throughput of the exported GLSL shader beside the binned renderer, same size, same run.

Prints Msamples/s (best of several runs after one warm-up, readback included) of:

- the ``glsl`` export (``designer.export_shader(spec, "glsl")``) in a small fragment
  harness: ``#version 330`` (no ``precise``) and ``#version 430``; each pixel calls the exact
  cell form ``gn_noise(ivec2 cell, vec2 frac)`` from a view centre split on the CPU (what the
  ShaderToy and WebGL exports do), into an R32F framebuffer;
- ``GpuRenderer(method="binned")`` (what ``designer.render`` uses) and, for reference,
  ``GpuRenderer(method="direct")`` (the same per-point library function, with CPU pixel
  tables), on the same device, in the same run.

Cases: the Lagae demo parameters of ``bench_render.py`` (isotropic and anisotropic) and the
``wood-grain`` preset, window fitted to the image. On a machine without a GPU the device is
Mesa llvmpipe.

Usage: ``python bench/bench_export.py [--sizes 512] [--repeats 3]``
"""

from __future__ import annotations

import argparse
import functools
import os
from pathlib import Path

import moderngl
import numpy as np
from bench_render import ORIENTATIONS, best_rate, lagae_spec
from record import append_record
from rich.console import Console
from rich.table import Table

import designer
from designer.gpu import GpuRenderer, create_headless_context
from designer.params import noise_params, split_coordinates
from designer.spec import NoiseSpec

ROOT = Path(__file__).resolve().parents[1]

_VERTEX = """
void main() {
    vec2 corner = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
    gl_Position = vec4(corner * 2.0 - 1.0, 0.0, 1.0);
}
"""

_MAIN = """
uniform ivec2 b_origin_cell;     // cell of the window's lower-left corner
uniform vec2 b_origin_frac;
uniform vec2 b_cells_per_pixel;
layout(location = 0) out float f_noise;
void main() {
    vec2 local = b_origin_frac + gl_FragCoord.xy * b_cells_per_pixel;
    vec2 whole = floor(local);
    f_noise = gn_noise(b_origin_cell + ivec2(whole), local - whole);
}
"""


class ExportedHarness:
    """The exported glsl file in a fragment harness, rendered to R32F and read back."""

    def __init__(self, ctx: moderngl.Context, spec: NoiseSpec, version: str) -> None:
        self.ctx = ctx
        header = f"#version {version}\n"
        exported = designer.export_shader(spec, "glsl")
        self.program = ctx.program(
            vertex_shader=header + _VERTEX, fragment_shader=header + exported + _MAIN
        )
        self.vao = ctx.vertex_array(self.program, [])
        self.cell_size = noise_params(spec).cell_size
        self.fbo: moderngl.Framebuffer | None = None

    def render(self, size: int, window: tuple[float, float, float, float]) -> np.ndarray:
        if self.fbo is None or self.fbo.size != (size, size):
            if self.fbo is not None:
                self.fbo.release()
            self.fbo = self.ctx.simple_framebuffer((size, size), components=1, dtype="f4")
        x0, y0, x1, _ = window
        cells, fracs = split_coordinates(np.array([x0, y0]), self.cell_size)
        step = (x1 - x0) / size / self.cell_size
        self.program["b_origin_cell"].value = (int(cells[0]), int(cells[1]))  # type: ignore[union-attr]
        self.program["b_origin_frac"].value = (float(fracs[0]), float(fracs[1]))  # type: ignore[union-attr]
        self.program["b_cells_per_pixel"].value = (step, step)  # type: ignore[union-attr]
        self.fbo.use()
        self.vao.render(moderngl.TRIANGLES, vertices=3)
        out = np.empty((size, size), dtype=np.float32)
        self.fbo.read_into(out, components=1, dtype="f4")
        return out

    def release(self) -> None:
        for item in (self.vao, self.program, self.fbo):
            if item is not None:
                item.release()


def main() -> None:
    """Print the benchmark table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[512])
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()

    ctx = create_headless_context()
    binned = GpuRenderer(ctx, method="binned")
    direct = GpuRenderer(ctx, method="direct")
    console = Console(width=150)
    console.print(
        f"device: {ctx.info['GL_RENDERER']} ({ctx.info['GL_VERSION']}), "
        f"{os.cpu_count()} CPU cores, load average at start "
        + ", ".join(f"{v:.2f}" for v in os.getloadavg())
    )
    table = Table(title="Exported shader vs renderer, Msamples/s (best of runs, readback incl.)")
    for column in (
        "case",
        "size",
        "export #330",
        "export #430",
        "binned renderer",
        "direct renderer",
        "export / binned",
    ):
        table.add_column(column, justify="right")
    cases: list[tuple[str, NoiseSpec, float | None]] = [
        (f"Lagae {kind}", lagae_spec(orientation), None)
        for kind, orientation in ORIENTATIONS.items()
    ]
    cases.append(("wood-grain", designer.load_spec(ROOT / "presets" / "wood-grain.json"), 2.0))
    figures: list[tuple[str, float, str]] = []
    for label, spec, side in cases:
        for size in args.sizes:
            extent = float(size) if side is None else side
            window = (0.0, 0.0, extent, extent)
            samples = size * size
            rates = []
            for version in ("330", "430"):
                harness = ExportedHarness(ctx, spec, version)
                rate, _ = best_rate(
                    functools.partial(harness.render, size, window), samples, args.repeats
                )
                rates.append(rate)
                harness.release()
            renders = [
                best_rate(
                    functools.partial(renderer.render, spec, size, size, window),
                    samples,
                    args.repeats,
                )[0]
                for renderer in (binned, direct)
            ]
            case = f"{label} {size}²"
            figures += [
                (f"{case}, exported shader #330", rates[0], "Msamples/s"),
                (f"{case}, exported shader #430", rates[1], "Msamples/s"),
                (f"{case}, binned renderer", renders[0], "Msamples/s"),
                (f"{case}, direct renderer", renders[1], "Msamples/s"),
            ]
            table.add_row(
                label,
                f"{size}²",
                f"{rates[0]:.2f}",
                f"{rates[1]:.2f}",
                f"{renders[0]:.2f}",
                f"{renders[1]:.2f}",
                f"{rates[1] / renders[0]:.2f}x",
            )
    console.print(table)
    console.print(
        "Load average at end " + ", ".join(f"{v:.2f}" for v in os.getloadavg()),
        style="dim",
    )
    append_record(
        __file__,
        figures,
        gl_renderer=ctx.info["GL_RENDERER"],
        notes="exact cell form per pixel into R32F, readback included",
    )
    binned.release()
    direct.release()


if __name__ == "__main__":
    main()
