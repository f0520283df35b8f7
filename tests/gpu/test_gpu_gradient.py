"""``gn_noise_gradient`` of the exported GLSL (``export_shader(spec, "glsl", gradient=True)``)
against ``designer.evaluate(..., gradient=True)`` (contract: Displacement).

The exported cell forms take the same impulses as the reference; the gradient differs only by
float32 arithmetic. Tolerance: 1e-3 of the gradient's rms over the points, on every point
(and 1e-3 in units of sigma on the value, as the export's own tests); measured errors are
printed. ``gn_noise`` of a gradient program is the same noise as the plain export's.
"""

from __future__ import annotations

from typing import Any

import moderngl
import numpy as np
import pytest
from export_targets import split_points
from glsl_harness import draw_points
from numpy.typing import NDArray
from spec_helpers import make_spec

import designer
from designer.params import noise_params
from designer.spec import NoiseSpec, replace

GRID = 32
TOLERANCE = 1e-3

_FRAGMENT = """
uniform isampler2D t_cell;
uniform sampler2D t_frac;
uniform sampler2D t_normal;
uniform sampler2D t_position;
layout(location = 0) out vec4 o_gradient;
layout(location = 1) out vec4 o_value;
void main() {
    ivec2 texel = ivec2(gl_FragCoord.xy);
    ivec3 cell = texelFetch(t_cell, texel, 0).xyz;
    vec3 frac = texelFetch(t_frac, texel, 0).xyz;
    vec3 normal = texelFetch(t_normal, texel, 0).xyz;
    vec3 position = texelFetch(t_position, texel, 0).xyz;
    o_gradient = vec4(GRADIENT_CALL);
    o_value = vec4(VALUE_CALL, 0.0, 0.0, 0.0);
}
"""

TIME = 0.7  # seconds, for the animated specs

_CALLS = {
    "2d": ("vec4(gn_noise_gradient(cell.xy, frac.xy), 0.0)", "gn_noise(cell.xy, frac.xy)"),
    "solid": ("gn_noise_gradient(cell, frac)", "gn_noise(cell, frac)"),
    "surface": ("gn_noise_gradient(cell, frac, normal)", "gn_noise(cell, frac, normal)"),
}

ANISOTROPIC = [((10, 14), (20, 40), 1.0)]
SOLID = [((8, 12), (0, 360), 1.0, (-30, 60))]


def _specs() -> dict[str, NoiseSpec]:
    periodic = make_spec(ANISOTROPIC, seed=2)
    return {
        "2d": make_spec(ANISOTROPIC, seed=4),
        "solid": make_spec(SOLID, dimension="solid", seed=4),
        "surface": make_spec(SOLID, dimension="surface", seed=4),
        "periodic": replace(periodic, view={"window": [0, 0, 1, 0.75], "periodic": True}),
        "animated": replace(
            make_spec(ANISOTROPIC, seed=8), animation={"phase_speed": 1.5, "drift": [0.25, -0.5]}
        ),
        "animated-solid": replace(
            make_spec(SOLID, dimension="solid", seed=8),
            animation={"phase_speed": 1.5, "drift": [0.25, -0.5]},
        ),
    }


def _run(
    ctx: moderngl.Context, spec: NoiseSpec, points: NDArray[np.float64], normals: Any
) -> tuple[NDArray[np.float32], NDArray[np.float32]]:
    exported = designer.export_shader(spec, "glsl", gradient=True)
    gradient_call, value_call = _CALLS[spec.dimension]
    if spec.dimension == "2d" and noise_params(spec).motion is not None:  # the time forms
        gradient_call = gradient_call.replace("frac.xy)", f"frac.xy, {TIME})")
        value_call = value_call.replace("frac.xy)", f"frac.xy, {TIME})")
    elif noise_params(spec).motion is not None:  # solid: only the point form is timed
        gradient_call = f"gn_noise_gradient(position, {TIME})"
        value_call = f"gn_noise(position, {TIME})"
    fragment = _FRAGMENT.replace("GRADIENT_CALL", gradient_call).replace("VALUE_CALL", value_call)
    cells, fracs = split_points(spec, points)
    normal_data = np.tile([0.0, 0.0, 1.0], (len(points), 1)) if normals is None else normals
    gradient, value = draw_points(
        ctx,
        "430",
        exported + fragment,
        {
            "t_cell": cells.astype(np.int32),
            "t_frac": fracs,
            "t_normal": normal_data.astype(np.float32),
            "t_position": points.astype(np.float32),
        },
        GRID,
        attachments=2,
    )
    return gradient, value[:, 0]


@pytest.mark.gl
@pytest.mark.parametrize("name", list(_specs()))
def test_exported_gradient_matches_evaluate(gl_context: moderngl.Context, name: str) -> None:
    spec = _specs()[name]
    dims = 2 if spec.dimension == "2d" else 3
    rng = np.random.default_rng(5)
    points = rng.uniform(-1.0, 1.0, size=(GRID * GRID, dims))
    normals = rng.normal(size=(len(points), 3)) if spec.dimension == "surface" else None
    gradient, value = _run(gl_context, spec, points, normals)
    time = TIME if noise_params(spec).motion is not None else None
    expected = designer.evaluate(spec, points, normals, time=time, gradient=True)
    value_error = float(np.max(np.abs(gradient[:, 0] - expected[:, 0])))
    scale = float(np.sqrt(np.mean(np.sum(expected[:, 1:] ** 2, axis=1))))
    error = np.linalg.norm(gradient[:, 1 : 1 + dims] - expected[:, 1:], axis=1)
    print(f"{name}: value {value_error:.2e}, gradient {float(error.max()) / scale:.2e} of rms")
    assert value_error <= TOLERANCE
    assert float(np.max(np.abs(value - expected[:, 0]))) <= TOLERANCE
    assert float(error.max()) <= TOLERANCE * scale
    if dims == 2:
        np.testing.assert_array_equal(gradient[:, 3], 0.0)


def test_gradient_export_is_glsl_only() -> None:
    spec = make_spec(ANISOTROPIC)
    with pytest.raises(ValueError, match="gradient"):
        designer.export_shader(spec, "hlsl", gradient=True)
    assert "#define GN_GRADIENT\n" not in designer.export_shader(spec, "glsl")
    assert "#define GN_GRADIENT\n" in designer.export_shader(spec, "glsl", gradient=True)
