"""Exported shaders in a fresh moderngl context, against ``designer.evaluate``.

The ``glsl`` export is compiled by a tiny harness of this module's own (its ``#version`` line,
the exported file, a ``main`` that calls ``gn_noise``), at ``#version 330`` (the oldest the
contract promises) and 430, in a new standalone context; the ``shadertoy`` export is compiled
inside the ShaderToy prelude as a GLSL ES 3.00 program and drawn. Both are also checked by
Debian's ``glslangValidator`` (``glslang-tools``, installed by ``.ci/system-deps.sh``), which
holds them to the letter of GLSL 3.30 and GLSL ES 3.00 where Mesa is lenient; without it the
check skips, except under CI (``CI`` set), where it fails.

Tolerance: 1e-3 in units of sigma (the contract's), on every point. The exported cell forms
take the same impulses as the reference (same hash, stream, tables, exact truncation test on
the same float32 fractions) and differ only by float32 arithmetic, about 1e-5 (printed); the
point forms split the position in float32 (see their test for what that allows).

Periodic specs (the tileable stone-floor preset and small 2D / solid / surface specs with
dyadic periods, one of them with cells of different sides along x and y): the same 1e-3 against
``designer.evaluate`` across the period's edge and 1e5 periods out (measured: cell forms 1e-6
to 7e-5, point forms at most 7e-5). Repetition in the shader, ``n(p + (i P_x, j P_y)) ==
n(p)``, is asserted bit for bit (tolerance 0), for points and shifts that are exact float32
values: the cell form then gets the same fraction and cells that differ by ``i k`` (an exact
integer wrap), and the point form's float32 ``mod`` of such a point is exact (a dyadic ``P``
of few bits, ``|p| < 2^(24 - bits) P``), so nothing is left to rounding. For a period that is
not such a float32 the reduction rounds (documented; not asserted here).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import moderngl
import numpy as np
import pytest
from export_targets import FAR_ORIGIN, TOLERANCE, random_normals, split_points
from export_targets import SPECS as TARGET_SPECS
from export_targets import grid_points as target_grid_points
from export_targets import make_spec as target_spec
from glsl_harness import (
    assert_levels_close,
    cpu_levels,
    draw_points,
    draw_shadertoy,
    shadertoy_fragment,
    validate,
)
from numpy.typing import NDArray

import designer
from designer.colormap import apply_colormap, quantize
from designer.params import noise_params
from designer.spec import NoiseSpec, load_spec, parse_spec

GRID = 48  # points per side of each test grid

SPECS: dict[str, dict[str, Any]] = {
    name: TARGET_SPECS[name] for name in ("2d", "solid", "surface", "16-regions")
}
"""The export targets' test designs (tests/export_targets.py) that the glsl target takes
(every dimension, one and 16 regions, hard colormap steps; no phasor)."""

# The harness: point k = pixel (k % W, k / W); its cell, fraction, position and normal in
# four textures; outputs (n of the cell form, n of the point form) and the cell form's colour.
_FRAGMENT = """
uniform isampler2D t_cell;
uniform sampler2D t_frac;
uniform sampler2D t_position;
uniform sampler2D t_normal;
layout(location = 0) out vec4 o_noise;
layout(location = 1) out vec4 o_colour;
void main() {
    ivec2 texel = ivec2(gl_FragCoord.xy);
    ivec3 cell = texelFetch(t_cell, texel, 0).xyz;
    vec3 frac = texelFetch(t_frac, texel, 0).xyz;
    vec3 position = texelFetch(t_position, texel, 0).xyz;
    vec3 normal = texelFetch(t_normal, texel, 0).xyz;
    o_noise = vec4(CELL_CALL, POINT_CALL, 0.0, 1.0);
    o_colour = vec4(COLOUR_CALL, 1.0);
}
"""

_CALLS = {
    "2d": (
        "gn_noise(cell.xy, frac.xy)",
        "gn_noise(position.xy)",
        "gn_noise_colormap(cell.xy, frac.xy)",
    ),
    "solid": ("gn_noise(cell, frac)", "gn_noise(position)", "gn_noise_colormap(cell, frac)"),
    "surface": (
        "gn_noise(cell, frac, normal)",
        "gn_noise(position, normal)",
        "gn_noise_colormap(cell, frac, normal)",
    ),
}


def make_spec(name: str) -> NoiseSpec:
    """The test design ``name`` of :data:`SPECS`, written as a version 1 spec."""
    return target_spec(name, version=1)


def _points(spec: NoiseSpec, origin: tuple[float, float, float] | None) -> NDArray[np.float64]:
    """A GRID x GRID grid over the spec's window (or a window of the same size at ``origin``),
    plus a little jitter so that points are not all on one lattice."""
    return target_grid_points(spec, grid=GRID, origin=origin)


def _run_harness(
    ctx: moderngl.Context,
    spec: NoiseSpec,
    version: str,
    points: NDArray[np.float64],
    normals: NDArray[np.float64] | None,
    cells_fracs: tuple[NDArray[np.int64], NDArray[np.float32]] | None = None,
) -> tuple[NDArray[np.float32], NDArray[np.float32], NDArray[np.float32]]:
    """(n by the cell form, n by the point form, colour by the cell form) at ``points``; the
    cell form gets ``cells_fracs`` (default :func:`split_points` of the points)."""
    exported = designer.export_shader(spec, "glsl")
    cell_call, point_call, colour_call = _CALLS[spec.dimension]
    fragment = (
        _FRAGMENT.replace("CELL_CALL", cell_call)
        .replace("POINT_CALL", point_call)
        .replace("COLOUR_CALL", colour_call)
    )
    if cells_fracs is None:
        cells_fracs = split_points(spec, points)
    cells, fracs = cells_fracs
    count = len(points)
    noise, colour = draw_points(
        ctx,
        version,
        exported + fragment,
        {
            "t_cell": cells.astype(np.int32),
            "t_frac": fracs,
            "t_position": points.astype(np.float32),
            "t_normal": (
                np.tile([0.0, 0.0, 1.0], (count, 1)) if normals is None else normals
            ).astype(np.float32),
        },
        GRID,
        attachments=2,
    )
    return noise[:, 0], noise[:, 1], colour[:, :3]


@pytest.mark.gl
@pytest.mark.parametrize("version", ["330", "430"])
@pytest.mark.parametrize("name", list(SPECS))
def test_exported_glsl_matches_evaluate(
    fresh_context: moderngl.Context, name: str, version: str
) -> None:
    spec = make_spec(name)
    points = _points(spec, None)
    normals = random_normals(spec, len(points))
    by_cell, _, colour = _run_harness(fresh_context, spec, version, points, normals)
    expected = designer.evaluate(spec, points, normals)
    cell_error = float(np.max(np.abs(by_cell - expected)))
    print(f"{name} #version {version}: cell form {cell_error:.2e}")
    assert 0.5 < float(np.std(expected)) < 1.5  # a real noise, not a constant
    assert cell_error <= TOLERANCE
    stops = spec.colormap.resolved_stops()
    expected_colour = apply_colormap(expected[None, :], stops)[0]
    # The same n within 1e-3 moves a colour by less than one 8-bit level, except across a
    # hard step of the colormap (16-regions has one at 0.5), where it may jump.
    levels = np.abs(quantize(colour, 8).astype(int) - quantize(expected_colour, 8).astype(int))
    assert float(np.mean(levels <= 1)) >= 0.999
    assert int(levels.max()) <= (255 if name == "16-regions" else 1)


@pytest.mark.gl
@pytest.mark.parametrize("name", list(SPECS))
def test_exported_point_form_near_the_origin(fresh_context: moderngl.Context, name: str) -> None:
    """``gn_noise(vec2 p)`` etc. split p in float32: they match within 1e-3 except where a
    kernel's truncation edge passes within float32 rounding of the point (documented in the
    exported header and docs/export.md): there one kernel may be cut differently, a step of at
    most t / sigma. Such points are rare (about 1 in 10^3 in 3D, where most kernels reach a
    point); the threshold 0.5 % is five times the worst rate measured over these specs."""
    spec = make_spec(name)
    points = _points(spec, None)
    normals = random_normals(spec, len(points))
    _, by_point, _ = _run_harness(fresh_context, spec, "330", points, normals)
    # compare at the positions the shader received (float32), not the float64 ones
    seen = points.astype(np.float32).astype(np.float64)
    error = np.abs(by_point - designer.evaluate(spec, seen, normals))
    params = noise_params(spec)
    edge_step = spec.kernel.truncation / params.sigma  # |w| < 1, envelope t at the edge
    print(f"{name}: point form median {np.median(error):.2e}, max {error.max():.2e}, "
          f"{int(np.sum(error > TOLERANCE))} of {len(error)} above {TOLERANCE}")
    assert float(np.median(error)) < 1e-4
    assert float(np.mean(error <= TOLERANCE)) >= 0.995
    assert float(error.max()) <= 2 * edge_step + TOLERANCE


@pytest.mark.gl
@pytest.mark.parametrize("name", list(SPECS))
def test_exported_point_form_at_its_documented_reach(
    fresh_context: moderngl.Context, name: str
) -> None:
    """The header's rule: at max(F_max, a) * |p| = 1000, 99 % of points within 5e-4 (measured
    3e-4 to 4.6e-4 over these specs; the threshold is the documented figure), and points cut
    differently at a kernel edge stay rare (measured up to 0.3 %; threshold 1 %)."""
    spec = make_spec(name)
    scale = max(max(region.frequency[1] for region in spec.regions), spec.kernel.bandwidth)
    axes = 2 if spec.dimension == "2d" else 3
    offset = 1000.0 / scale / np.sqrt(axes)  # |p| = 1000 / scale along the diagonal
    points = _points(spec, (offset, offset, offset))
    normals = random_normals(spec, len(points))
    _, by_point, _ = _run_harness(fresh_context, spec, "330", points, normals)
    seen = points.astype(np.float32).astype(np.float64)
    error = np.abs(by_point - designer.evaluate(spec, seen, normals))
    print(f"{name} at |p| = {np.linalg.norm(points[0]):.1f}: p99 {np.quantile(error, 0.99):.2e}")
    assert float(np.quantile(error, 0.99)) <= 5e-4
    assert float(np.mean(error > TOLERANCE)) <= 0.01


@pytest.mark.gl
@pytest.mark.parametrize("name", list(SPECS))
def test_exported_glsl_cell_form_is_exact_far_from_the_origin(
    fresh_context: moderngl.Context, name: str
) -> None:
    spec = make_spec(name)
    points = _points(spec, FAR_ORIGIN)
    assert float(np.min(np.abs(points[:, 0]))) > 9.9e4
    normals = random_normals(spec, len(points))
    by_cell, by_point, _ = _run_harness(fresh_context, spec, "330", points, normals)
    expected = designer.evaluate(spec, points, normals)
    cell_error = float(np.max(np.abs(by_cell - expected)))
    point_error = float(np.max(np.abs(by_point - expected)))
    print(f"{name} at x ~ 1e5: cell form {cell_error:.2e}, point form {point_error:.2e}")
    assert 0.5 < float(np.std(expected)) < 1.5
    assert cell_error <= TOLERANCE
    # the float32 point form cannot resolve these positions (documented): it must be far off,
    # which shows that the test exercises the precision the cell form keeps
    assert point_error > 10 * TOLERANCE


# --------------------------------------------------------------------------------------------
# ShaderToy

@pytest.mark.gl
@pytest.mark.parametrize("name", ["2d", "solid", "surface", "16-regions"])
def test_shadertoy_runs_in_its_prelude_and_shows_the_render(
    fresh_context: moderngl.Context, name: str
) -> None:
    spec = make_spec(name)
    size = (128, 128)  # the windows are square: the fit is the window itself
    shown = draw_shadertoy(fresh_context, shadertoy_fragment(spec), size, time=12.5)
    assert_levels_close(shown, cpu_levels(spec, size))


@pytest.mark.gl
def test_shadertoy_pans_with_itime_and_fits_a_wide_canvas(fresh_context: moderngl.Context) -> None:
    spec = make_spec("2d")
    x0, y0, x1, y1 = spec.view.window
    # GN_PAN_SPEED view widths per second: after 4 s at 0.05 the view moved 0.2 widths along +x
    fragment = shadertoy_fragment(spec, pan_speed=0.05)
    shown = draw_shadertoy(fresh_context, fragment, (96, 96), time=4.0)
    moved = (x0 + 0.2 * (x1 - x0), y0, x1 + 0.2 * (x1 - x0), y1)
    assert_levels_close(shown, cpu_levels(spec, (96, 96), moved))
    # a canvas twice as wide shows the whole window height, centred, plus noise either side
    wide = draw_shadertoy(fresh_context, shadertoy_fragment(spec), (192, 96), time=0.0)
    half = (x1 - x0) / 2
    assert_levels_close(wide, cpu_levels(spec, (192, 96), (x0 - half, y0, x1 + half, y1)))


# --------------------------------------------------------------------------------------------
# glslangValidator: the letter of GLSL 3.30 and GLSL ES 3.00


_GLSL_MAINS = {
    "2d": "gn_noise(gl_FragCoord.xy) + gn_noise(ivec2(3, -4), vec2(0.25)), "
    "gn_noise_colormap(gl_FragCoord.xy)",
    "solid": "gn_noise(gl_FragCoord.xyz) + gn_noise(ivec3(1), vec3(0.5)), "
    "gn_noise_colormap(gl_FragCoord.xyz)",
    "surface": "gn_noise(gl_FragCoord.xyz, vec3(0.0, 1.0, 0.0)), "
    "gn_noise_colormap(ivec3(2), vec3(0.5), vec3(1.0))",
}


@pytest.mark.parametrize("header", ["#version 330\n", "#version 300 es\nprecision highp float;\n"])
@pytest.mark.parametrize("name", list(SPECS))
def test_glsl_export_validates_as_glsl_330_and_es_300(
    tmp_path: Path, name: str, header: str
) -> None:
    spec = make_spec(name)
    exported = designer.export_shader(spec, "glsl")
    call = _GLSL_MAINS[spec.dimension]
    main = f"out vec4 o_colour;\nvoid main() {{ o_colour = vec4({call}); }}\n"
    validate(tmp_path, header + exported + main, f"{name}-{header.split()[1]}")


def test_glsl_export_with_awkward_text_still_validates(tmp_path: Path) -> None:
    # non-ASCII text and a trailing backslash in the description must not reach the code
    data: dict[str, Any] = {"format": "gabor-noise-spec", "version": 1, "name": "grès — 45°"}
    data.update(SPECS["2d"])
    data["description"] = "first line ends in a backslash \\\nsecond: */ /* </script> é"
    spec = parse_spec(data)
    exported = designer.export_shader(spec, "glsl")
    assert exported.isascii()
    main = "out vec4 o_colour;\nvoid main() { o_colour = vec4(gn_noise(gl_FragCoord.xy)); }\n"
    validate(tmp_path, "#version 330\n" + exported + main, "awkward")


@pytest.mark.parametrize("name", list(SPECS))
def test_shadertoy_export_validates_as_glsl_es_300(tmp_path: Path, name: str) -> None:
    validate(tmp_path, shadertoy_fragment(make_spec(name)), f"shadertoy-{name}")


# --------------------------------------------------------------------------------------------
# Periodic specs (view.periodic): the exported noise is designer.evaluate's periodic noise

ROOT = Path(__file__).resolve().parents[2]

PERIODIC_SPECS: dict[str, dict[str, Any]] = {
    # P = (1, 0.75): k = (21, 15), cells of different sides along x and y
    "periodic-2d": {
        "seed": 7,
        "kernel": {"bandwidth": 13, "truncation": 0.05, "impulses_per_kernel": 64},
        "regions": [{"frequency": [20, 28], "orientation": [0, 360]}],
        "colormap": {"name": "viridis"},
        "view": {"window": [0, 0, 1, 0.75], "periodic": True},
    },
    "periodic-solid": {
        "seed": 11,
        "dimension": "solid",
        "kernel": {"bandwidth": 12, "truncation": 0.05, "impulses_per_kernel": 64},
        "regions": [{"frequency": [10, 14], "orientation": [0, 360], "elevation": [-90, 90]}],
        "colormap": {"name": "magma"},
        "view": {"window": [0, 0, 0.5, 0.5], "z": 0.375, "periodic": True},
    },
    "periodic-surface": {
        "seed": 5,
        "dimension": "surface",
        "kernel": {"bandwidth": 12, "truncation": 0.05, "impulses_per_kernel": 64},
        "regions": [{"frequency": [10, 14], "orientation": [0, 360], "elevation": [-60, 60]}],
        "view": {"window": [0, 0, 0.5, 0.625], "z": -0.25, "periodic": True},
    },
}
PERIODIC_NAMES = ["tileable-stone-floor", *PERIODIC_SPECS]


def make_periodic_spec(name: str) -> NoiseSpec:
    """A periodic spec: a shipped tileable preset, or one of PERIODIC_SPECS (dyadic periods
    and windows, so that points shifted by whole periods can be exact float32 values)."""
    if name not in PERIODIC_SPECS:
        return load_spec(ROOT / "presets" / f"{name}.json")
    data: dict[str, Any] = {"format": "gabor-noise-spec", "version": 3, "name": f"export-{name}"}
    data.update(PERIODIC_SPECS[name])
    return parse_spec(data)


def _straddling_origin(spec: NoiseSpec, periods: float = 0.0) -> tuple[float, float, float]:
    """Lower-left corner of a period-sized window that crosses the period's edge in x and y
    (half a period right, a quarter down), ``periods`` whole periods out along x and -y."""
    x0, y0, _, _ = spec.view.window
    px, py = spec.view.period
    return (x0 + (periods + 0.5) * px, y0 - (periods + 0.25) * py, spec.view.z)


def _assert_point_form_close(
    spec: NoiseSpec, by_point: NDArray[np.float32], expected: NDArray[np.float32], label: str
) -> None:
    """The point form's rule near the origin (test_exported_point_form_near_the_origin)."""
    error = np.abs(by_point - expected)
    edge_step = spec.kernel.truncation / noise_params(spec).sigma
    print(f"{label}: point form median {np.median(error):.2e}, max {error.max():.2e}, "
          f"{int(np.sum(error > TOLERANCE))} of {len(error)} above {TOLERANCE}")
    assert float(np.median(error)) < 1e-4
    assert float(np.mean(error <= TOLERANCE)) >= 0.995
    assert float(error.max()) <= 2 * edge_step + TOLERANCE


@pytest.mark.gl
@pytest.mark.parametrize("version", ["330", "430"])
@pytest.mark.parametrize("name", PERIODIC_NAMES)
def test_periodic_export_matches_evaluate_across_the_period_edge(
    fresh_context: moderngl.Context, name: str, version: str
) -> None:
    """A period-sized grid that crosses the period's edge in x and y (negative y included):
    the cell form, given split_periodic's unwrapped cells of either sign, within 1e-3 of
    designer.evaluate everywhere; the point form (float32 mod, then split) by the near-origin
    rule of the non-periodic point form."""
    spec = make_periodic_spec(name)
    assert noise_params(spec).periodic
    points = _points(spec, _straddling_origin(spec))
    cells, _ = split_points(spec, points)
    k_x = (noise_params(spec).period_cells or (0, 0))[0]
    assert int(cells[:, 1].min()) < 0 and int(cells[:, 0].max()) >= k_x  # both edges crossed
    _assert_both_forms_match(fresh_context, spec, version, points, name, "across the edge")


def _assert_both_forms_match(
    ctx: moderngl.Context,
    spec: NoiseSpec,
    version: str,
    points: NDArray[np.float64],
    name: str,
    where: str,
) -> None:
    """The exported cell form within TOLERANCE of evaluate at ``points``, the point form by
    the near-origin rule against evaluate at the float32 points it received."""
    normals = random_normals(spec, len(points))
    by_cell, by_point, _ = _run_harness(ctx, spec, version, points, normals)
    expected = designer.evaluate(spec, points, normals)
    cell_error = float(np.max(np.abs(by_cell - expected)))
    print(f"{name} #version {version} {where}: cell form {cell_error:.2e}")
    assert 0.5 < float(np.std(expected)) < 1.5
    assert cell_error <= TOLERANCE
    seen = points.astype(np.float32).astype(np.float64)
    _assert_point_form_close(spec, by_point, designer.evaluate(spec, seen, normals), name)


@pytest.mark.gl
@pytest.mark.parametrize("name", PERIODIC_NAMES)
def test_periodic_export_is_as_exact_1e5_periods_out(
    fresh_context: moderngl.Context, name: str
) -> None:
    """1e5 periods from the origin (|p| ~ 1e5 P): the cell form is exact as near the origin,
    and so is the point form against evaluate at the float32 point it received: after the
    reduction modulo P its precision no longer depends on |p| (the non-periodic point form is
    far off there, test_exported_glsl_cell_form_is_exact_far_from_the_origin)."""
    spec = make_periodic_spec(name)
    points = _points(spec, _straddling_origin(spec, periods=1e5))
    assert float(np.min(np.abs(points[:, 0]))) > 1e4
    _assert_both_forms_match(fresh_context, spec, "330", points, name, "at 1e5 periods")


@pytest.mark.gl
@pytest.mark.parametrize("name", PERIODIC_NAMES)
def test_periodic_export_repeats_in_the_shader(fresh_context: moderngl.Context, name: str) -> None:
    """n(p + (i P_x, j P_y)) == n(p) in the shader, near and 1e5 periods out. Points on a
    2^-6 grid and dyadic periods, so every shifted point is exactly a float32 (asserted): the
    cell form, given the unwrapped cells (q k + c), is then bit for bit the same (integer
    wrap, same fraction); so is the point form, whose float32 mod of such points is exact."""
    spec = make_periodic_spec(name)
    x0, y0, _, _ = spec.view.window
    px, py = spec.view.period
    grid = np.arange(0, 1, 1 / 48)
    xs, ys = np.meshgrid(np.floor((x0 + grid * px) * 64) / 64,
                         np.floor((y0 + grid * py) * 64) / 64)
    columns = [xs.ravel(), ys.ravel()]
    if spec.dims == 3:
        columns.append(np.full(xs.size, spec.view.z))
    points = np.column_stack(columns)
    normals = random_normals(spec, len(points))
    base_cell, base_point, _ = _run_harness(fresh_context, spec, "330", points, normals)
    assert float(np.std(base_cell)) > 0.3
    for i, j in [(1, 0), (0, -1), (3, 2), (-2, 5), (100_000, -100_000)]:
        moved = points.copy()
        moved[:, 0] += i * px
        moved[:, 1] += j * py
        assert np.array_equal(moved.astype(np.float32).astype(np.float64), moved)
        by_cell, by_point, _ = _run_harness(fresh_context, spec, "330", moved, normals)
        point_step = float(np.max(np.abs(by_point - base_point)))
        print(f"{name} shifted by ({i}, {j}) periods: point form max step {point_step:.2e}")
        np.testing.assert_array_equal(by_cell.view(np.uint32), base_cell.view(np.uint32))
        np.testing.assert_array_equal(by_point.view(np.uint32), base_point.view(np.uint32))


@pytest.mark.gl
@pytest.mark.parametrize("name", PERIODIC_NAMES)
def test_periodic_shadertoy_shows_the_render(fresh_context: moderngl.Context, name: str) -> None:
    """The spec's window fitted to the canvas (aspect kept: 128 x 96 for a 4:3 window, whose
    cells are not square), and a pan of 0.6 widths that crosses the period's edge."""
    spec = make_periodic_spec(name)
    x0, y0, x1, y1 = spec.view.window
    size = (128, round(128 * (y1 - y0) / (x1 - x0)))
    shown = draw_shadertoy(fresh_context, shadertoy_fragment(spec), size, time=0.0)
    assert_levels_close(shown, cpu_levels(spec, size))
    panned = draw_shadertoy(fresh_context, shadertoy_fragment(spec, 0.05), size, time=12.0)
    moved = (x0 + 0.6 * (x1 - x0), y0, x1 + 0.6 * (x1 - x0), y1)
    assert_levels_close(panned, cpu_levels(spec, size, moved))


@pytest.mark.parametrize("name", PERIODIC_NAMES)
def test_periodic_exportsvalidate(tmp_path: Path, name: str) -> None:
    """glsl as GLSL 3.30 and ES 3.00, shadertoy as ES 3.00 in its prelude (glslangValidator)."""
    spec = make_periodic_spec(name)
    exported = designer.export_shader(spec, "glsl")
    call = _GLSL_MAINS[spec.dimension]
    main = f"out vec4 o_colour;\nvoid main() {{ o_colour = vec4({call}); }}\n"
    for header in ("#version 330\n", "#version 300 es\nprecision highp float;\n"):
        validate(tmp_path, header + exported + main, f"{name}-{header.split()[1]}")
    validate(tmp_path, shadertoy_fragment(spec), f"shadertoy-{name}")
