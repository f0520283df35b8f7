"""GpuRenderer against the numpy reference: parity, points, seamless tiles, edge cases."""

from __future__ import annotations

import functools
from pathlib import Path
from typing import Any

import moderngl
import numpy as np
import pytest
from numpy.typing import NDArray

import designer
from designer.gpu import GpuRenderer
from designer.params import noise_params, pixel_centers
from designer.reference import evaluate_points, generate_impulses, render_slice
from designer.spec import NoiseSpec, parse_spec

PRESETS = Path(__file__).resolve().parents[2] / "presets"

pytestmark = pytest.mark.gl

PARITY_TOLERANCE = 1e-3
SIZE = 512

SPECS: dict[str, dict[str, Any]] = {
    "isotropic": {  # the contract's Lagae demo, isotropic
        "seed": 3,
        "kernel": {"bandwidth": 0.05, "truncation": 0.05, "impulses_per_kernel": 64},
        "regions": [{"frequency": [0.0625, 0.0625], "orientation": [0, 360]}],
        "view": {"window": [0, 0, 512, 512]},
    },
    "anisotropic": {
        "seed": 11,
        "kernel": {"bandwidth": 16, "truncation": 0.02, "impulses_per_kernel": 64},
        "regions": [{"frequency": [20, 28], "orientation": [30, 30]}],
    },
    "mixture": {
        "seed": 12345,
        "kernel": {"bandwidth": 10, "truncation": 0.05, "impulses_per_kernel": 48},
        "regions": [
            {"frequency": [8, 12], "orientation": [0, 90], "weight": 1.0},
            {"frequency": [20, 20], "orientation": [120, 120], "weight": 2.0},
            {"frequency": [4, 30], "orientation": [0, 360], "weight": 0.5},
        ],
        "view": {"window": [-0.3, 0.2, 0.7, 1.2]},
    },
    "sparse": {
        "seed": 5,
        "kernel": {"bandwidth": 8, "truncation": 0.1, "impulses_per_kernel": 4},
        "regions": [{"frequency": [6, 10], "orientation": [0, 360]}],
        "view": {"window": [0, 0, 2, 2]},
    },
    "dense": {
        "seed": 77,
        "kernel": {"bandwidth": 20, "truncation": 0.05, "impulses_per_kernel": 256},
        "regions": [{"frequency": [30, 40], "orientation": [10, 80]}],
    },
    "far": {  # x = 1e5: cells ~3e6, still exact
        "seed": 99,
        "kernel": {"bandwidth": 16, "truncation": 0.05, "impulses_per_kernel": 32},
        "regions": [{"frequency": [20, 24], "orientation": [0, 360]}],
        "view": {"window": [1e5, -2e4, 1e5 + 1, -2e4 + 1]},
    },
    "solid": {
        "seed": 2**32 - 1,
        "dimension": "solid",
        "kernel": {"bandwidth": 12, "truncation": 0.05, "impulses_per_kernel": 64},
        "regions": [{"frequency": [10, 14], "orientation": [0, 360], "elevation": [-90, 90]}],
        "view": {"window": [0, 0, 1, 1], "z": 0.37},
    },
    "solid-directions": {
        "seed": 8,
        "dimension": "solid",
        "kernel": {"bandwidth": 9, "truncation": 0.2, "impulses_per_kernel": 100},
        "regions": [
            {"frequency": [12, 12], "orientation": [45, 45], "elevation": [30, 30]},
            {"frequency": [5, 9], "orientation": [0, 180], "elevation": [-20, 60], "weight": 3},
        ],
        "view": {"window": [-2.5, 7.0, -1.5, 8.0], "z": -3.2},
    },
    "surface": {  # the plane z = view.z, normal +z: directions projected into the plane
        "seed": 5,
        "dimension": "surface",
        "kernel": {"bandwidth": 12, "truncation": 0.05, "impulses_per_kernel": 64},
        "regions": [{"frequency": [10, 14], "orientation": [0, 360], "elevation": [-90, 90]}],
        "view": {"window": [0, 0, 1, 1], "z": 0.21},
    },
    "surface-tilted-stripes": {  # one direction 50 degrees out of the plane
        "seed": 6,
        "dimension": "surface",
        "kernel": {"bandwidth": 8, "truncation": 0.05, "impulses_per_kernel": 48},
        "regions": [{"frequency": [16, 16], "orientation": [30, 30], "elevation": [50, 50]}],
        "view": {"window": [3, -1, 4, 0], "z": -0.4},
    },
}


def make_spec(name: str) -> NoiseSpec:
    data: dict[str, Any] = {"format": "gabor-noise-spec", "version": 1, "name": name}
    data.update(SPECS[name])
    return parse_spec(data)


@functools.cache
def cpu_render(name: str, size: int = SIZE) -> NDArray[np.float32]:
    """The numpy reference render of a spec over its view window (cached per session)."""
    spec = make_spec(name)
    params = noise_params(spec)
    xs, ys = pixel_centers(spec.view.window, size, size)
    return render_slice(params, xs, ys, spec.view.z if params.dims == 3 else None)


@pytest.fixture(scope="module", params=["binned", "direct"])
def method_renderer(request: pytest.FixtureRequest, gl_context: moderngl.Context) -> Any:
    instance = GpuRenderer(gl_context, method=request.param)
    yield instance
    instance.release()


@pytest.mark.parametrize("name", list(SPECS))
def test_parity_with_reference(method_renderer: GpuRenderer, name: str) -> None:
    spec = make_spec(name)
    gpu = method_renderer.render(spec, SIZE, SIZE)
    cpu = cpu_render(name)
    assert gpu.shape == (SIZE, SIZE) and gpu.dtype == np.float32
    assert np.all(np.isfinite(gpu))
    difference = float(np.max(np.abs(gpu - cpu)))
    print(f"{method_renderer.method} {name}: max |gpu - cpu| = {difference:.3g}")
    assert difference <= PARITY_TOLERANCE
    assert 0.5 < float(np.std(gpu)) < 1.5  # unit variance, roughly (not a constant image)


@pytest.mark.parametrize("name", ["mixture", "far", "solid-directions", "surface"])
def test_arbitrary_points_match_evaluate_points(method_renderer: GpuRenderer, name: str) -> None:
    spec = make_spec(name)
    params = noise_params(spec)
    x0, y0, x1, y1 = spec.view.window
    rng = np.random.default_rng(len(name))
    xs = np.sort(rng.uniform(x0, x1, 13))
    ys = rng.uniform(y0, y1, 7)  # any order
    z = spec.view.z if params.dims == 3 else None
    gpu = method_renderer.render_grid(params, xs, ys, z)
    grid_x, grid_y = np.meshgrid(xs, ys)
    columns = [grid_x.ravel(), grid_y.ravel()]
    if z is not None:
        columns.append(np.full(grid_x.size, z))
    cpu = evaluate_points(params, np.column_stack(columns)).reshape(len(ys), len(xs))
    assert float(np.max(np.abs(gpu - cpu))) <= PARITY_TOLERANCE


@pytest.mark.parametrize("name", ["isotropic", "solid"])
def test_tiles_are_seamless(gl_context: moderngl.Context, name: str) -> None:
    spec = make_spec(name)
    for method in ("binned", "direct"):
        whole_renderer = GpuRenderer(gl_context, method=method)
        tiled_renderer = GpuRenderer(gl_context, method=method, tile_size=(100, 70))
        try:
            whole = whole_renderer.render(spec, 321, 233)
            tiled = tiled_renderer.render(spec, 321, 233)
        finally:
            whole_renderer.release()
            tiled_renderer.release()
        np.testing.assert_array_equal(tiled.view(np.uint32), whole.view(np.uint32))


def test_memory_budget_shrinks_tiles_without_seams(gl_context: moderngl.Context) -> None:
    spec = make_spec("anisotropic")
    small = GpuRenderer(gl_context, memory_budget=2**20)
    large = GpuRenderer(gl_context)
    try:
        tiled = small.render(spec, 700, 300)
        whole = large.render(spec, 700, 300)
        assert small.last_tile[0] * small.last_tile[1] < 700 * 300
    finally:
        small.release()
        large.release()
    np.testing.assert_array_equal(tiled.view(np.uint32), whole.view(np.uint32))


def test_default_window_and_explicit_window(renderer: GpuRenderer) -> None:
    spec = make_spec("anisotropic")
    default = renderer.render(spec, 64, 48)
    explicit = renderer.render(spec, 64, 48, window=spec.view.window)
    np.testing.assert_array_equal(default, explicit)
    shifted = renderer.render(spec, 64, 48, window=(0.5, 0.0, 1.5, 1.0))
    assert not np.array_equal(default, shifted)


@pytest.mark.parametrize("shape", [(1, 1), (5, 37), (37, 5), (1, 300)])
def test_odd_sizes(renderer: GpuRenderer, shape: tuple[int, int]) -> None:
    spec = make_spec("mixture")
    height, width = shape
    params = noise_params(spec)
    xs, ys = pixel_centers(spec.view.window, width, height)
    gpu = renderer.render(spec, width, height)
    assert gpu.shape == shape
    cpu = render_slice(params, xs, ys)
    assert float(np.max(np.abs(gpu - cpu))) <= PARITY_TOLERANCE


def test_far_window_is_the_same_pattern_as_near_the_origin(renderer: GpuRenderer) -> None:
    """Noise at 1e5 matches the CPU there exactly; the precision does not degrade."""
    spec = make_spec("far")
    gpu = renderer.render(spec, SIZE, SIZE)
    cpu = cpu_render("far")
    assert float(np.max(np.abs(gpu - cpu))) <= PARITY_TOLERANCE
    assert float(np.std(gpu)) > 0.5


def test_out_parameter_is_filled(renderer: GpuRenderer) -> None:
    spec = make_spec("sparse")
    params = noise_params(spec)
    xs, ys = pixel_centers(spec.view.window, 40, 30)
    out = np.full((30, 40), np.nan, dtype=np.float32)
    result = renderer.render_grid(params, xs, ys, out=out)
    assert result is out
    assert np.all(np.isfinite(out))
    with pytest.raises(ValueError, match="out"):
        renderer.render_grid(params, xs, ys, out=np.empty((30, 41), dtype=np.float32))


def test_surface_plane_differs_from_solid_slice(renderer: GpuRenderer) -> None:
    """Same impulses, projected frequencies: tilted stripes keep F on the surface plane."""
    surface = make_spec("surface-tilted-stripes")
    solid = parse_spec(
        {
            "format": "gabor-noise-spec",
            "version": 1,
            "name": "s",
            **{**SPECS["surface-tilted-stripes"], "dimension": "solid"},
        }
    )
    surface_image = renderer.render(surface, 128, 128)
    solid_image = renderer.render(solid, 128, 128)
    assert float(np.max(np.abs(surface_image - solid_image))) > 0.5


def test_bad_arguments(gl_context: moderngl.Context, renderer: GpuRenderer) -> None:
    spec = make_spec("sparse")
    with pytest.raises(ValueError, match="width"):
        renderer.render(spec, 0, 8)
    with pytest.raises(ValueError, match="window"):
        renderer.render(spec, 8, 8, window=(0, 0, 1))
    with pytest.raises(ValueError, match="window"):
        renderer.render(spec, 8, 8, window=(1, 0, 0, 1))
    with pytest.raises(ValueError, match="method"):
        GpuRenderer(gl_context, method="fast")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="tile_size"):
        GpuRenderer(gl_context, tile_size=0)


def test_programs_are_cached(gl_context: moderngl.Context) -> None:
    instance = GpuRenderer(gl_context)
    try:
        spec = make_spec("sparse")
        instance.render(spec, 16, 16)
        compiled = len(instance._programs)
        instance.render(spec, 16, 16)
        instance.render(spec, 20, 12)
        assert len(instance._programs) == compiled
    finally:
        instance.release()


@pytest.mark.parametrize("name", ["anisotropic", "solid"])
def test_culling_keeps_impulses_just_inside_the_radius(
    method_renderer: GpuRenderer, name: str
) -> None:
    """Points a hair inside (and outside) R of real impulses: no impulse may be culled."""
    spec = make_spec(name)
    params = noise_params(spec)
    dims = params.dims
    cells = np.array([[3, -2, 0], [40, 17, 1], [-9, 5, -1]])[:, :dims]
    impulses = generate_impulses(params, cells)
    rng = np.random.default_rng(2)
    points = []
    for index in range(len(impulses.weight)):
        centre = impulses.cell[index] + impulses.position[index].astype(np.float64)
        for distance in (2.0 - 1e-4, 2.0 + 1e-4):  # cell units
            angle = rng.uniform(0, 2 * np.pi)
            offset = np.zeros(dims)
            offset[:2] = distance * np.cos(angle), distance * np.sin(angle)
            points.append((centre + offset) * params.cell_size)
    points_array = np.array(points)[:60]
    if dims == 2:  # the diagonal of one render over all the points' columns and rows
        gpu = method_renderer.render_grid(params, points_array[:, 0], points_array[:, 1])
        values = np.diagonal(gpu)
    else:  # each point on its own slice z (through its impulse)
        values = np.array(
            [method_renderer.render_grid(params, [x], [y], z)[0, 0] for x, y, z in points_array]
        )
    cpu = evaluate_points(params, points_array)
    assert float(np.max(np.abs(values - cpu))) <= PARITY_TOLERANCE


def test_render_uses_its_own_context_when_another_is_current(
    renderer: GpuRenderer,
) -> None:
    """A context made later becomes current; the renderer must still draw into its own."""
    spec = make_spec("anisotropic")
    expected = renderer.render(spec, 48, 40)
    other = moderngl.create_standalone_context(backend="egl", require=430)  # now current
    try:
        assert np.array_equal(renderer.render(spec, 48, 40), expected)
    finally:
        other.release()
    assert np.array_equal(renderer.render(spec, 48, 40), expected)  # after a release too
    # and the renderer's context stays usable directly afterwards (it is left current)
    framebuffer = renderer.ctx.simple_framebuffer((8, 8), components=1, dtype="f4")
    framebuffer.release()


@pytest.mark.gl
def test_renderer_made_while_another_context_is_current(gl_context: moderngl.Context) -> None:
    """A renderer made right after another context was released (a test module's own, a
    window's) still puts its buffers in its own context: its render matches one made with its
    context current (regression: binned renders were wrong, with GL_INVALID_OPERATION)."""
    spec = designer.load_spec(PRESETS / "default.json")
    reference = GpuRenderer(gl_context, method="binned")
    expected = reference.render(spec, 32, 32)
    reference.release()
    other = moderngl.create_standalone_context(backend="egl", require=430)
    other.release()  # leaves no usable context current
    renderer = GpuRenderer(gl_context, method="binned")
    try:
        image = renderer.render(spec, 32, 32)
    finally:
        renderer.release()
    assert gl_context.error == "GL_NO_ERROR"
    np.testing.assert_array_equal(image, expected)


@pytest.mark.parametrize("name", ["isotropic", "solid"])
def test_render_later_is_render_bit_for_bit(gl_context: moderngl.Context, name: str) -> None:
    """``render_later(...).result()`` (the GUI's drafts: draw, flush, read back later) gives
    :meth:`render`'s image exactly: one tile (binned and, anti-aliased, direct) and several
    tiles (the read-back of each but the first happens in ``result``), with other GL work
    (another renderer's render) between the start and the read-back."""
    spec = make_spec(name)
    whole = GpuRenderer(gl_context)
    tiled = GpuRenderer(gl_context, tile_size=(50, 40))
    other = GpuRenderer(gl_context)
    try:
        for renderer, antialias in ((whole, False), (whole, True), (tiled, False)):
            expected = renderer.render(spec, 96, 80, antialias=antialias)
            pending = renderer.render_later(spec, 96, 80, antialias=antialias)
            other.render(make_spec("anisotropic"), 33, 17)
            image = pending.result()
            assert image.shape == (80, 96) and float(np.std(image)) > 0.1
            np.testing.assert_array_equal(image.view(np.uint32), expected.view(np.uint32))
            assert pending.result() is image  # read once
    finally:
        for renderer in (whole, tiled, other):
            renderer.release()
