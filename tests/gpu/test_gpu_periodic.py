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
from test_periodic import SPECS, make_spec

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
