"""Exported shaders of animated specs (spec version 4): ``gn_noise(..., float t)`` against
``designer.evaluate(..., time=t)`` within the contract's 1e-3, at ``#version 330`` and 430; the
still forms unchanged; the ShaderToy pass (iTime) and the WebGL page (u_time) compile."""

from __future__ import annotations

from pathlib import Path

import moderngl
import numpy as np
import pytest
from export_targets import split_points
from glsl_harness import assert_levels_close, draw_points, draw_shadertoy, shadertoy_fragment
from numpy.typing import NDArray

import designer
from designer.colormap import apply_colormap, quantize
from designer.params import noise_params
from designer.spec import NoiseSpec, load_spec, replace

pytestmark = pytest.mark.gl

PRESETS = Path(__file__).resolve().parent.parent.parent / "presets"
TOLERANCE = 1e-3
SIDE = 32

_FRAGMENT = """
uniform sampler2D t_position;
uniform isampler2D t_cell;
uniform sampler2D t_frac;
uniform float u_t;
layout(location = 0) out vec4 o_noise;
void main() {
    ivec2 texel = ivec2(gl_FragCoord.xy);
    vec3 p = texelFetch(t_position, texel, 0).xyz;
    ivec3 cell = texelFetch(t_cell, texel, 0).xyz;
    vec3 frac = texelFetch(t_frac, texel, 0).xyz;
    o_noise = vec4(TIMED, STILL, CELL, 1.0);
}
"""

_CALLS = {
    "2d": ("gn_noise(p.xy, u_t)", "gn_noise(p.xy)", "gn_noise(cell.xy, frac.xy, u_t)"),
    "solid": ("gn_noise(p, u_t)", "gn_noise(p)", "gn_noise_plane(cell.xy, frac.xy, u_t)"),
    "surface": (
        "gn_noise(p, vec3(0, 0, 1), u_t)",
        "gn_noise(p, vec3(0, 0, 1))",
        "gn_noise_plane(cell.xy, frac.xy, u_t)",
    ),
}
"""Per dimension (time form, still form, cell form at time t): 2D ``gn_noise(cell, frac, t)``,
3D the view plane's ``gn_noise_plane(cell, frac, t)`` (n at (x, y, view.z), normal +z)."""

TIMES = (0.0, 0.6, 37.25, 1234.5)
"""The frames, seconds: by 1234.5 s a drift without a loop has moved 1000 to 12000 cells."""

CASES = {
    "2d-free": ("default", {"phase_speed": 1.5, "drift": [0.3, -0.2]}),
    "2d-loop": ("default", {"phase_speed": 2.0, "loop": 1.5}),
    "periodic-loop-drift": (
        "tileable-stone-floor",
        {"phase_speed": 0.75, "drift": [0.4, -0.1], "loop": 3.0},
    ),
    "solid": ("solid-marble", {"phase_speed": 1.0, "drift": [0.1, 0.2]}),
    "surface": ("surface-plaster", {"phase_speed": 1.0, "loop": 2.0}),
}


def _points(spec: NoiseSpec) -> NDArray[np.float64]:
    x0, y0, x1, y1 = spec.view.window
    rng = np.random.default_rng(5)
    count = SIDE * SIDE
    columns = [rng.uniform(x0, x1, count), rng.uniform(y0, y1, count)]
    if spec.dimension != "2d":
        columns.append(spec.view.z + rng.uniform(-0.05, 0.05, count))
    return np.column_stack(columns)


def _run(
    ctx: moderngl.Context, spec: NoiseSpec, version: str, points: NDArray[np.float64], t: float
) -> NDArray[np.float32]:
    timed, still, cell = _CALLS[spec.dimension]
    fragment = _FRAGMENT.replace("TIMED", timed).replace("STILL", still).replace("CELL", cell)
    exported = designer.export_shader(spec, "glsl")
    cells, fracs = split_points(spec, points)
    (values,) = draw_points(
        ctx,
        version,
        exported + fragment,
        {
            "t_position": points.astype(np.float32),
            "t_cell": cells.astype(np.int32),
            "t_frac": fracs,
        },
        SIDE,
        uniforms={"u_t": t},
    )
    return values


def _point_form_ok(error: NDArray[np.float32], spec: NoiseSpec) -> None:
    """The exported point forms' rule (tests/gpu/test_gpu_export.py): they split p in float32,
    so a kernel whose truncation edge passes within rounding of a point may be cut
    differently (a step of at most t / sigma); such points stay rare."""
    edge_step = spec.kernel.truncation / noise_params(spec).sigma
    assert float(np.median(error)) < 1e-4
    assert float(np.mean(error <= TOLERANCE)) >= 0.995
    assert float(error.max()) <= 2 * edge_step + TOLERANCE


@pytest.mark.parametrize("version", ["330", "430"])
@pytest.mark.parametrize("case", sorted(CASES))
def test_exported_time_forms_match_evaluate(
    fresh_context: moderngl.Context, case: str, version: str
) -> None:
    """Cell forms (2D; 3D on the view plane) within 1e-3 everywhere at every frame, a drift
    too (its shift D t is exact in cells: export/animated.glsl); point forms by the
    point-form rule, against ``evaluate`` at the float32 point the shader received (they
    split p, then drift its cells: the precision of p at any t)."""
    preset, animation = CASES[case]
    base = load_spec(PRESETS / f"{preset}.json")
    spec = replace(base, animation=animation)
    points = _points(spec)
    seen = points.astype(np.float32).astype(np.float64)
    still_reference = designer.evaluate(base, seen)
    plane, normals = points, None
    if spec.dimension != "2d":  # the cell form of the view plane: n at (x, y, view.z)
        plane = np.column_stack([points[:, :2], np.full(len(points), spec.view.z)])
        if spec.dimension == "surface":
            normals = np.tile([0.0, 0.0, 1.0], (len(points), 1))
    for t in TIMES:
        values = _run(fresh_context, spec, version, points, t)
        _point_form_ok(np.abs(values[:, 0] - designer.evaluate(spec, seen, time=t)), spec)
        _point_form_ok(np.abs(values[:, 1] - still_reference), spec)
        error = np.abs(values[:, 2] - designer.evaluate(spec, plane, normals, time=t))
        print(f"{case} #version {version} t = {t}: cell form max {error.max():.2e}")
        assert error.max() < TOLERANCE, t


def test_drifting_shadertoy_shows_the_render_at_a_late_frame(
    fresh_context: moderngl.Context,
) -> None:
    """The ShaderToy pass of a drift without a loop at iTime = 1234.5 s (12000 cells of
    drift): the CPU render of that frame within a few 8-bit levels (its view calls
    ``gn_noise_plane(cell, frac, t)``, whose drift is exact)."""
    preset, animation = CASES["2d-free"]
    spec = replace(load_spec(PRESETS / f"{preset}.json"), animation=animation)
    size = (96, 96)
    shown = draw_shadertoy(fresh_context, shadertoy_fragment(spec), size, time=1234.5)
    image = designer.render(spec, size[0], size[1], backend="cpu", time=1234.5)
    expected = quantize(apply_colormap(image, spec.colormap.resolved_stops()), 8)
    assert_levels_close(shown, expected.astype(np.int64))


def test_animated_shadertoy_and_webgl_use_the_time() -> None:
    spec = replace(load_spec(PRESETS / "default.json"), animation={"phase_speed": 1.0})
    shadertoy = designer.export_shader(spec, "shadertoy")
    assert "_gn_view_color(offset, iTime)" in shadertoy and "#define GN_EXPORT_TIMED" in shadertoy
    page = designer.export_shader(spec, "webgl")
    assert "gn-play" in page and "u_time" in page
    still = designer.export_shader(load_spec(PRESETS / "default.json"), "glsl")
    assert "GN_EXPORT_TIMED\n" not in still.split("#define GN_EXPORTED_NOISE")[1].split("\n\n")[0]
    assert "float gn_noise(vec2 p, float t)" not in still
