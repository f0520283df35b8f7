"""Periodic noise on the GPU: parity with the reference, exact periods, seamless tiles."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import moderngl
import numpy as np
import pytest

from designer.gpu import GpuRenderer
from designer.gpu.blocks import axis_table, program_switches, scalar_uniforms
from designer.params import noise_params, pixel_centers
from designer.reference import evaluate_points, generate_impulses, render_slice

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from test_periodic import SPECS, dyadic_points, make_spec

pytestmark = pytest.mark.gl

PARITY_TOLERANCE = 1e-3
SIZE = 160


@pytest.fixture(scope="module", params=["binned", "direct"])
def method_renderer(request: pytest.FixtureRequest, gl_context: moderngl.Context) -> Any:
    instance = GpuRenderer(gl_context, method=request.param)
    yield instance
    instance.release()


@pytest.mark.parametrize("name", list(SPECS))
def test_parity_with_reference(method_renderer: GpuRenderer, name: str) -> None:
    spec = make_spec(name)
    params = noise_params(spec)
    xs, ys = pixel_centers(spec.view.window, SIZE, SIZE)
    cpu = render_slice(params, xs, ys, spec.view.z if params.dims == 3 else None)
    gpu = method_renderer.render(spec, SIZE, SIZE)
    difference = float(np.max(np.abs(gpu - cpu)))
    print(f"{method_renderer.method} {name}: max |gpu - cpu| = {difference:.3g}")
    assert difference <= PARITY_TOLERANCE
    assert 0.5 < float(np.std(gpu)) < 1.5


@pytest.mark.parametrize("name", list(SPECS))
def test_shift_by_periods_is_bit_exact(method_renderer: GpuRenderer, name: str) -> None:
    """The window moved by whole periods, near and 1e5 periods away: the same bits."""
    spec = make_spec(name)
    x0, y0, x1, y1 = spec.view.window
    px, py = spec.view.period
    tile = method_renderer.render(spec, 96, 64)
    for i, j in ((1, 0), (-3, 2), (100000, -40000)):
        window = [x0 + i * px, y0 + j * py, x1 + i * px, y1 + j * py]
        moved = method_renderer.render(spec, 96, 64, window=window)
        np.testing.assert_array_equal(moved.view(np.uint32), tile.view(np.uint32))


@pytest.mark.parametrize("name", ["2d", "solid"])
def test_render_is_continuous_across_the_edge(method_renderer: GpuRenderer, name: str) -> None:
    spec = make_spec(name)
    x0, y0, x1, y1 = spec.view.window
    px, py = spec.view.period
    tile = method_renderer.render(spec, 128, 64)
    straddling = method_renderer.render(
        spec, 128, 64, window=[x0 + px / 2, y0 - py / 4, x1 + px / 2, y1 - py / 4]
    )
    expected = np.roll(np.roll(tile, -64, axis=1), -16, axis=0)
    np.testing.assert_array_equal(straddling.view(np.uint32), expected.view(np.uint32))


def test_tiled_large_render_is_seamless(gl_context: moderngl.Context) -> None:
    """Several periods in one render, cut into small GPU tiles: identical to one tile."""
    spec = make_spec("2d")
    x0, y0, x1, y1 = spec.view.window
    window = [x0 - 1.0, y0, x1 + 1.0, y1 + 0.75]  # 3 x 2 periods
    for method in ("binned", "direct"):
        whole = GpuRenderer(gl_context, method=method)
        tiled = GpuRenderer(gl_context, method=method, tile_size=(70, 50))
        try:
            a = whole.render(spec, 300, 160, window=window)
            b = tiled.render(spec, 300, 160, window=window)
        finally:
            whole.release()
            tiled.release()
        np.testing.assert_array_equal(a.view(np.uint32), b.view(np.uint32))
        np.testing.assert_array_equal(a[:, :100].view(np.uint32), a[:, 100:200].view(np.uint32))


def test_truncation_decision_is_exact_near_the_radius(method_renderer: GpuRenderer) -> None:
    """Points a hair inside and outside r of real impulses (in the scaled periodic cells),
    including their images one period on: GPU and reference agree, so neither culls or keeps
    an impulse the other does not."""
    spec = make_spec("anisotropic")
    params = noise_params(spec)
    impulses = generate_impulses(params, np.array([[0, 0], [7, 3], [3, 1]]))
    sides = np.array([params.axis_cell_size(0), params.axis_cell_size(1)])
    rng = np.random.default_rng(3)
    points = []
    for index in range(len(impulses.weight)):
        centre = (impulses.cell[index] + impulses.position[index].astype(np.float64)) * sides
        for distance in (1.0 - 1e-5, 1.0 + 1e-5):  # units of r
            angle = rng.uniform(0, 2 * np.pi)
            offset = distance * params.radius * np.array([np.cos(angle), np.sin(angle)])
            points.append(centre + offset + np.array(spec.view.period) * rng.integers(-2, 3, 2))
    array = np.array(points)[:60]
    values = np.diagonal(method_renderer.render_grid(params, array[:, 0], array[:, 1]))
    cpu = evaluate_points(params, array)
    assert float(np.max(np.abs(values - cpu))) <= PARITY_TOLERANCE


def test_non_periodic_programs_carry_no_periodic_switch() -> None:
    """periodic: false compiles exactly the programs of before (no GN_PERIODIC, no uniforms);
    the tables shift periodic cells by whole periods to keep them >= 0."""
    spec = make_spec("2d")
    plain = noise_params(spec, periodic=False)
    assert "GN_PERIODIC" not in program_switches(plain)
    assert "u_cell_scale" not in scalar_uniforms(plain)
    params = noise_params(spec)
    assert "GN_PERIODIC" in program_switches(params)
    assert scalar_uniforms(params)["u_period_cells"] == params.period_cells
    table = axis_table(params, 0, np.array([-7.25, -0.5, 0.0, 3.5]))
    kx = (params.period_cells or (1, 1))[0]
    assert int(table[:, 0].min()) >= 5
    reference = axis_table(params, 0, np.array([-7.25 + 11, -0.5 + 11, 11.0, 3.5 + 11]))
    np.testing.assert_array_equal(table[:, 1], reference[:, 1])  # same fractions
    np.testing.assert_array_equal((table[:, 0] - reference[:, 0]) % kx, 0)  # same cells mod k


_FD_KERNEL = """
#if defined COMPUTE_SHADER
#include "lib/noise_fd.glsl"
layout(local_size_x = 64) in;
layout(std430, binding = 0) readonly buffer Cells { ivec4 b_cell[]; };
layout(std430, binding = 1) readonly buffer Fracs { vec4 b_frac[]; };
layout(std430, binding = 2) writeonly buffer Values { vec4 b_value[]; };
uniform uint u_count;
uniform vec3 u_e1;
uniform vec3 u_e2;
uniform vec3 u_normal;
void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= u_count) {
        return;
    }
#if defined FD_2D
    vec3 values = _gn_gabor2d_fd(b_cell[i].xy, b_frac[i].xy, u_e1.xy, u_e2.xy);
#else
    vec3 values = _gn_gabor3d_fd(b_cell[i].xyz, b_frac[i].xyz, u_normal, u_e1, u_e2, FD_SURFACE);
#endif
    b_value[i] = vec4(values, 0.0);
}
#endif
"""


def _run_fd(
    ctx: moderngl.Context,
    params: Any,
    points: np.ndarray,
    offsets: tuple[np.ndarray, np.ndarray],
    normal: np.ndarray,
) -> np.ndarray:
    """``_gn_gabor*_fd`` at noise points (split on the CPU as the renderers do; periodic cells
    shifted by whole periods to be >= 0), offsets in the periodic cells' units."""
    from designer.gpu.blocks import poisson_block, regions_block
    from designer.gpu.shaderlib import compile_program, read_shader
    from designer.params import split_axis

    defines: dict[str, Any] = dict(program_switches(params))
    if params.dims == 2:
        defines["FD_2D"] = None
    else:
        defines["FD_SURFACE"] = "true" if params.surface else "false"
    program = compile_program(
        ctx,
        "fd_kernel.glsl",
        defines,
        kind="compute",
        read=lambda name: _FD_KERNEL if name == "fd_kernel.glsl" else read_shader(name),
    )
    splits = [split_axis(params, axis, points[:, axis]) for axis in range(params.dims)]
    cells = np.zeros((len(points), 4), dtype=np.int32)
    fracs = np.zeros((len(points), 4), dtype=np.float32)
    for axis, (axis_cells, axis_fracs) in enumerate(splits):
        if axis < 2 and params.period_cells is not None:
            k = params.period_cells[axis]
            axis_cells = axis_cells % k + 3 * k  # >= 6 > 2R + 1: every neighbour >= 0
        cells[:, axis], fracs[:, axis] = axis_cells, axis_fracs
    buffers = [ctx.buffer(cells.tobytes()), ctx.buffer(fracs.tobytes())]
    target = ctx.buffer(reserve=16 * len(points))
    blocks = [ctx.buffer(poisson_block(params)), ctx.buffer(regions_block(params))]
    try:
        for binding, buffer in enumerate([*buffers, target]):
            buffer.bind_to_storage_buffer(binding)
        for binding, block in enumerate(blocks):
            block.bind_to_uniform_block(binding)
        values: dict[str, Any] = {
            **scalar_uniforms(params),
            "u_count": len(points),
            "u_e1": tuple(float(v) for v in offsets[0]),
            "u_e2": tuple(float(v) for v in offsets[1]),
            "u_normal": tuple(float(v) for v in normal),
        }
        for name, value in values.items():
            if name in program:
                program[name].value = value  # type: ignore[union-attr]
        program.run(group_x=-(-len(points) // 64))  # type: ignore[union-attr]
        ctx.memory_barrier()
        return np.frombuffer(target.read(), dtype=np.float32).reshape(-1, 4)[:, :3].copy()
    finally:
        for item in (*buffers, target, *blocks, program):
            item.release()


@pytest.mark.parametrize("name", ["2d", "anisotropic", "solid", "surface"])
def test_finite_difference_library_evaluates_the_periodic_noise(
    gl_context: moderngl.Context, name: str
) -> None:
    """``lib/noise_fd.glsl`` under GN_PERIODIC (the bump gradient of the material preview's
    periodic uv mapping) on the four periodic test specs (periodic cells 2 - 12 % larger than
    nominal, so a missing ``u_cell_scale`` shows).

    - Its first value is the periodic noise at the point: the reference within the parity
      tolerance at every point.
    - Its offset values, minus the first, are the noise's differences over the offsets
      (given in periodic cell units, 1e-3 cells): the reference's differences
      ``n(p + e) - n(p)`` to 0.2 % of their mean size at the median (measured: 0.01 %; the
      offsets scaled as nominal cells instead give 1 - 9 %), and to 1 % at 90 % of the points
      (measured 93 - 97 %: the library keeps the impulses of p for p + e, which differs from
      a fresh evaluation where a truncation edge passes between them).
    - The points moved by whole periods give the same three values.
    """
    spec = make_spec(name)
    params = noise_params(spec)
    points = dyadic_points(spec, 400, seed=9)
    sides = np.array([params.axis_cell_size(axis) for axis in range(params.dims)])
    step = 1e-3  # periodic cell units
    e1 = step * np.array([1.0, 0.0, 0.5])[: params.dims]
    e2 = step * np.array([-0.25, 1.0, -0.75])[: params.dims]
    normal = np.array([0.3, -0.2, 1.0]) / np.linalg.norm([0.3, -0.2, 1.0])
    offsets = (np.pad(e1, (0, 3 - params.dims)), np.pad(e2, (0, 3 - params.dims)))
    gpu = _run_fd(gl_context, params, points, offsets, normal).astype(np.float64)
    normals = np.tile(normal, (len(points), 1)) if params.surface else None
    centre = evaluate_points(params, points, normals).astype(np.float64)
    assert np.abs(gpu[:, 0] - centre).max() <= PARITY_TOLERANCE
    for column, offset in ((1, e1), (2, e2)):
        expected = evaluate_points(params, points + offset * sides, normals) - centre
        error = np.abs((gpu[:, column] - gpu[:, 0]) - expected) / np.abs(expected).mean()
        assert float(np.median(error)) < 2e-3, f"offset {column}: median {np.median(error):.4f}"
        assert float(np.mean(error < 0.01)) >= 0.9, f"offset {column}: {np.mean(error < 0.01)}"
    shift = np.zeros(params.dims)
    shift[:2] = np.array(spec.view.period) * np.array([3, -2])
    moved = _run_fd(gl_context, params, points + shift, offsets, normal)
    assert np.abs(moved - gpu).max() <= 1e-6
