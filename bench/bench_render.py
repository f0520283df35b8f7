"""Throughput of the GPU renderer against the numpy reference, at the Lagae demo parameters.

Prints one table of Msamples/s (best of several runs after one warm-up, readback included)
for the GPU renderer (``designer.gpu.GpuRenderer``, on whatever OpenGL 4.3 device EGL gives:
Mesa llvmpipe on a machine without a GPU), the CPU reference (``designer.reference.
render_slice`` via ``noise_params`` / ``pixel_centers``) and, for scale, a straightforward
GLSL port of the 2009 reference code (one Poisson loop per cell of side r over the 3 x 3
neighbourhood, a multiplicative LCG, Morton-code cell seeds, cos/sin per impulse; not
bit-exact with ours, only the same workload), all in the same run and on the same device.

Cases: bandwidth 0.05, 64 impulses per kernel, truncation 0.05, one region
[0.0625, 0.0625] x [45, 45] (anisotropic) or [0, 360] (isotropic), window [0, 0, N, N].

Usage: ``python bench/bench_render.py [--sizes 256 512 1024] [--repeats 3] [--method auto]``
"""

from __future__ import annotations

import argparse
import functools
import os
import time
from collections.abc import Callable
from typing import Any

import moderngl
import numpy as np
from record import append_record
from rich.console import Console
from rich.table import Table

from designer.gpu import GpuRenderer, create_headless_context
from designer.params import kernel_radius, noise_params, pixel_centers
from designer.reference import render_slice
from designer.spec import NoiseSpec, parse_spec

BANDWIDTH = 0.05
TRUNCATION = 0.05
IMPULSES = 64.0
FREQUENCY = 0.0625
ORIENTATIONS = {"isotropic": (0.0, 360.0), "anisotropic": (45.0, 45.0)}

_BASELINE = """
#version 430
// Straightforward GLSL port of the reference code of Lagae et al. 2009 (noise.cpp).
const float PI = 3.14159265358979;
uniform float u_a;
uniform float u_F0;
uniform float u_omega0;
uniform float u_radius;
uniform float u_mean;
uniform int u_isotropic;
uniform uint u_offset;
layout(location = 0) out float f_noise;
uint g_state;
float uniform_0_1() { g_state *= 3039177861u; return float(g_state) / 4294967295.0; }
float uniform_ab(float a, float b) { return a + (b - a) * uniform_0_1(); }
uint poisson(float mean) {
    float g = exp(-mean);
    uint em = 0u;
    float t = uniform_0_1();
    while (t > g) { ++em; t *= uniform_0_1(); }
    return em;
}
uint morton(uint x, uint y) {
    uint z = 0u;
    for (uint i = 0u; i < 16u; ++i) {
        z |= ((x & (1u << i)) << i) | ((y & (1u << i)) << (i + 1u));
    }
    return z;
}
float gabor(float K, float a, float F0, float omega0, float x, float y) {
    float envelope = K * exp(-PI * (a * a) * (x * x + y * y));
    float carrier = cos(2.0 * PI * F0 * ((x * cos(omega0)) + (y * sin(omega0))));
    return envelope * carrier;
}
float cell(ivec2 c, vec2 f) {
    uint s = morton(uint(c.x), uint(c.y)) + u_offset;
    if (s == 0u) { s = 1u; }
    g_state = s;
    uint count = poisson(u_mean);
    float noise = 0.0;
    for (uint i = 0u; i < count; ++i) {
        float x_i = uniform_0_1();
        float y_i = uniform_0_1();
        float w_i = uniform_ab(-1.0, 1.0);
        float omega_i = u_isotropic != 0 ? uniform_ab(0.0, 2.0 * PI) : u_omega0;
        vec2 d = f - vec2(x_i, y_i);
        if (dot(d, d) < 1.0) {
            noise += w_i * gabor(1.0, u_a, u_F0, omega_i, d.x * u_radius, d.y * u_radius);
        }
    }
    return noise;
}
void main() {
    vec2 p = gl_FragCoord.xy / u_radius;
    vec2 whole = floor(p);
    vec2 f = p - whole;
    float noise = 0.0;
    for (int j = -1; j <= 1; ++j) {
        for (int i = -1; i <= 1; ++i) {
            noise += cell(ivec2(whole) + ivec2(i, j), f - vec2(i, j));
        }
    }
    f_noise = noise;
}
"""

_FULLSCREEN = """
#version 430
void main() {
    vec2 corner = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
    gl_Position = vec4(corner * 2.0 - 1.0, 0.0, 1.0);
}
"""


def lagae_spec(orientation: tuple[float, float]) -> NoiseSpec:
    """The 2009 demo in noise units (pixels): a = 0.05, F0 = 0.0625, 64 impulses/kernel."""
    return parse_spec(
        {
            "format": "gabor-noise-spec",
            "version": 1,
            "name": "lagae-demo",
            "kernel": {
                "bandwidth": BANDWIDTH,
                "truncation": TRUNCATION,
                "impulses_per_kernel": IMPULSES,
            },
            "regions": [{"frequency": [FREQUENCY, FREQUENCY], "orientation": list(orientation)}],
        }
    )


class Baseline:
    """The straightforward GLSL port, rendered into an R32F framebuffer and read back."""

    def __init__(self, ctx: moderngl.Context) -> None:
        self.ctx = ctx
        self.program = ctx.program(vertex_shader=_FULLSCREEN, fragment_shader=_BASELINE)
        self.vao = ctx.vertex_array(self.program, [])
        radius = kernel_radius(BANDWIDTH, TRUNCATION)
        values: dict[str, Any] = {
            "u_a": BANDWIDTH,
            "u_F0": FREQUENCY,
            "u_omega0": np.pi / 4,
            "u_radius": radius,
            "u_mean": IMPULSES / np.pi,  # impulse density * r^2, lambda = n / (pi r^2)
            "u_offset": 1,
        }
        for name, value in values.items():
            self.program[name].value = value  # type: ignore[union-attr]
        self.fbo: moderngl.Framebuffer | None = None

    def render(self, size: int, isotropic: bool) -> np.ndarray:
        if self.fbo is None or self.fbo.size != (size, size):
            self.fbo = self.ctx.simple_framebuffer((size, size), components=1, dtype="f4")
        self.program["u_isotropic"].value = int(isotropic)  # type: ignore[union-attr]
        self.fbo.use()
        self.vao.render(moderngl.TRIANGLES, vertices=3)
        out = np.empty((size, size), dtype=np.float32)
        self.fbo.read_into(out, components=1, dtype="f4")
        return out


def best_rate(render: Callable[[], object], samples: int, repeats: int) -> tuple[float, float]:
    """Best Msamples/s over ``repeats`` runs after one warm-up, and process CPU seconds of it."""
    render()  # warm-up: shader compilation, allocations
    best_wall, best_cpu = float("inf"), float("inf")
    for _ in range(repeats):
        cpu_start, wall_start = time.process_time(), time.perf_counter()
        render()
        wall = time.perf_counter() - wall_start
        if wall < best_wall:
            best_wall, best_cpu = wall, time.process_time() - cpu_start
    return samples / best_wall / 1e6, best_cpu


def main() -> None:
    """Print the benchmark table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[256, 512, 1024])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--cpu-repeats", type=int, default=2, help="runs of the CPU reference")
    parser.add_argument("--method", choices=["auto", "binned", "direct"], default="auto")
    args = parser.parse_args()

    ctx = create_headless_context()
    renderer = GpuRenderer(ctx, method=args.method)
    baseline = Baseline(ctx)
    console = Console(width=150)
    console.print(
        f"device: {ctx.info['GL_RENDERER']} ({ctx.info['GL_VERSION']}), "
        f"{os.cpu_count()} CPU cores, load average at start "
        + ", ".join(f"{v:.2f}" for v in os.getloadavg())
    )
    table = Table(
        title="Lagae demo parameters, Msamples/s (best of runs, readback included)",
    )
    columns = ("kind", "size", "GPU", "method", "CPU reference", "GPU / CPU")
    for column in (*columns, "2009 GLSL port", "GPU / port", "GPU cpu-s"):
        table.add_column(column, justify="right")
    figures: list[tuple[str, float, str]] = []
    for kind, orientation in ORIENTATIONS.items():
        spec = lagae_spec(orientation)
        params = noise_params(spec)
        for size in args.sizes:
            window = (0.0, 0.0, float(size), float(size))
            samples = size * size
            gpu_render = functools.partial(renderer.render, spec, size, size, window)
            gpu, gpu_cpu_seconds = best_rate(gpu_render, samples, args.repeats)
            method = renderer.last_method
            port_render = functools.partial(baseline.render, size, kind == "isotropic")
            port, _ = best_rate(port_render, samples, args.repeats)
            xs, ys = pixel_centers(window, size, size)
            cpu_render = functools.partial(render_slice, params, xs, ys)
            cpu, _ = best_rate(cpu_render, samples, args.cpu_repeats)
            case = f"{kind} {size}²"
            figures += [
                (f"{case}, GPU ({method})", gpu, "Msamples/s"),
                (f"{case}, numpy reference", cpu, "Msamples/s"),
                (f"{case}, straight GLSL port of the 2009 code", port, "Msamples/s"),
                (f"{case}, GPU process CPU time of the best run", gpu_cpu_seconds, "s"),
            ]
            table.add_row(
                kind,
                f"{size}²",
                f"{gpu:.2f}",
                method,
                f"{cpu:.2f}",
                f"{gpu / cpu:.1f}x",
                f"{port:.2f}",
                f"{gpu / port:.1f}x",
                f"{gpu_cpu_seconds:.3f}",
            )
    console.print(table)
    console.print(
        "GPU cpu-s: process CPU seconds of the best GPU run (all llvmpipe threads); on a "
        "loaded machine Msamples/s falls but this stays. Load average at end "
        + ", ".join(f"{v:.2f}" for v in os.getloadavg())
    )
    append_record(
        __file__,
        figures,
        gl_renderer=ctx.info["GL_RENDERER"],
        notes="Lagae demo parameters, best of runs, readback included",
    )
    renderer.release()


if __name__ == "__main__":
    main()
