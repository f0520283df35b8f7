"""The ``hlsl`` export compiled and run: glslang's HLSL front end compiles it (inside a compute
shader of this module's own) to SPIR-V, SPIRV-Cross (Debian ``spirv-cross``) turns that into
GLSL 4.30, and Mesa runs it as a compute shader; every dimension, periodic specs, the colour.
Compared with ``designer.evaluate`` near the view and, for the cell form, at x ~ 1e5 (1e-3;
tests/export_targets.py). The same harness runs the IR's own GLSL emission (the MaterialX
target's genglsl code) directly, as a check of the emitter beside the hand-written library.
"""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import moderngl
import numpy as np
import pytest
from export_targets import (
    ANIMATIONS,
    CELL_AND_POINT_ARGS,
    SPECS,
    VARIED,
    check_against_evaluate,
    check_outputs,
    frames_of,
    grid_points,
    make_animated_spec,
    make_spec,
    make_varied_spec,
    mtlx_function,
    random_normals,
    read_atlas,
    require_tool,
    split_points,
    srgb_encode,
    write_into,
)
from numpy.typing import NDArray

import designer
from designer.export import companion_files, field_texture_file
from designer.export.mtlx import node_name
from designer.export.shading import emitted_code
from designer.params import noise_params

_HLSL_HARNESS = """
[[vk::binding(0)]] StructuredBuffer<int4> g_cells;
[[vk::binding(1)]] StructuredBuffer<float4> g_fracs;
[[vk::binding(2)]] StructuredBuffer<float4> g_points;
[[vk::binding(3)]] StructuredBuffer<float4> g_normals;
[[vk::binding(4)]] RWStructuredBuffer<float4> g_out;
[numthreads(64, 1, 1)]
void main(uint3 id : SV_DispatchThreadID) {
    int4 cell = g_cells[id.x];
    float4 frac = g_fracs[id.x];
    float4 p = g_points[id.x];
    float4 n = g_normals[id.x];
    g_out[2 * id.x] = float4(gn_noise(CELL_ARGS), gn_noise(POINT_ARGS), 0.0, 0.0);
    g_out[2 * id.x + 1] = float4(gn_noise_colormap(CELL_ARGS), 0.0);
}
"""

# The GLSL 4.30 compute harnesses' buffers (bindings 0..4, as run_compute binds them)
_GLSL_BUFFERS = """
#version 430
layout(local_size_x = 64) in;
layout(std430, binding = 0) readonly buffer Cells { ivec4 g_cells[]; };
layout(std430, binding = 1) readonly buffer Fracs { vec4 g_fracs[]; };
layout(std430, binding = 2) readonly buffer Points { vec4 g_points[]; };
layout(std430, binding = 3) readonly buffer Normals { vec4 g_normals[]; };
layout(std430, binding = 4) buffer Out { vec4 g_out[]; };
CODE
"""

_PRECISE = "#version 430\n#define GN_PRECISE precise\n"
_GLSL_HARNESS = _GLSL_BUFFERS.replace("#version 430\n", _PRECISE) + """void main() {
    uint i = gl_GlobalInvocationID.x;
    ivec4 cell = g_cells[i];
    vec4 frac = g_fracs[i];
    vec4 p = g_points[i];
    vec4 n = g_normals[i];
    g_out[2u * i] = vec4(gn_noise(CELL_ARGS), gn_noise(POINT_ARGS), 0.0, 0.0);
    g_out[2u * i + 1u] = vec4(gn_noise_colormap(CELL_ARGS), 0.0);
}
"""


def hlsl_to_glsl(source: str, folder: Path) -> str:
    """HLSL compute source -> SPIR-V (glslangValidator -D) -> GLSL 4.30 (spirv-cross)."""
    glslang = require_tool("glslangValidator")
    cross = require_tool("spirv-cross")
    (folder / "harness.hlsl").write_text(source)
    compiled = subprocess.run(
        [
            glslang,
            "-D",
            "-V",
            "-S",
            "comp",
            "-e",
            "main",
            "-o",
            str(folder / "harness.spv"),
            str(folder / "harness.hlsl"),
        ],
        capture_output=True,
        text=True,
        check=False,
    )
    assert compiled.returncode == 0, compiled.stdout + compiled.stderr
    crossed = subprocess.run(
        [cross, str(folder / "harness.spv"), "--version", "430"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert crossed.returncode == 0, crossed.stderr
    return crossed.stdout


def run_compute(
    ctx: moderngl.Context,
    source: str,
    points: NDArray[np.float64],
    normals: NDArray[np.float64] | None,
    cells_fracs: tuple[NDArray[np.int64], NDArray[np.float32]],
    atlas: NDArray[np.float32] | None = None,
) -> tuple[NDArray[np.float32], NDArray[np.float32], NDArray[np.float32]]:
    """(cell form, point form, colour of the cell form) from a compute shader with the
    harness's buffers (bindings 0..4); ``atlas`` (rows, width, 2): the field atlas as an RG32F
    texture on unit 0, for the shader's one sampler2D uniform (row 0 = the file's first
    scanline)."""
    count = len(points)
    padded = -(-count // 64) * 64
    cells, fracs = cells_fracs

    def table(data: NDArray[np.generic], dtype: type) -> bytes:
        out = np.zeros((padded, 4), dtype=dtype)
        out[:count, : data.shape[1]] = data
        return out.tobytes()

    normal_data = np.tile([0.0, 0.0, 1.0], (count, 1)) if normals is None else normals
    buffers = [
        ctx.buffer(table(cells.astype(np.int32), np.int32)),
        ctx.buffer(table(fracs, np.float32)),
        ctx.buffer(table(points.astype(np.float32), np.float32)),
        ctx.buffer(table(normal_data.astype(np.float32), np.float32)),
        ctx.buffer(reserve=padded * 2 * 16),
    ]
    shader = ctx.compute_shader(source)
    texture = None
    try:
        if atlas is not None:
            samplers = re.findall(r"^uniform sampler2D (\w+);", source, re.MULTILINE)
            assert len(samplers) == 1, samplers
            texture = ctx.texture(
                (atlas.shape[1], atlas.shape[0]), 2, np.ascontiguousarray(atlas).tobytes(),
                dtype="f4",
            )
            texture.use(0)
            shader[samplers[0]].value = 0
        for binding, buffer in enumerate(buffers):
            buffer.bind_to_storage_buffer(binding)
        shader.run(group_x=padded // 64)
        out = np.frombuffer(buffers[4].read(), np.float32).reshape(padded, 2, 4)[:count]
    finally:
        shader.release()
        if texture is not None:
            texture.release()
        for buffer in buffers:
            buffer.release()
    return out[:, 0, 0], out[:, 0, 1], out[:, 1, :3]


def _harness(template: str, spec_dimension: str, code: str, time: float | None = None) -> str:
    """The harness calling the still forms, or with ``time`` the time forms at that frame
    (the overloads ``gn_noise(..., t)``)."""
    cell_args, point_args = CELL_AND_POINT_ARGS[spec_dimension]
    if time is not None:
        frame = f", {float(np.float32(time))!r}"
        cell_args, point_args = cell_args + frame, point_args + frame
    return (
        template.replace("CODE", code)
        .replace("CELL_ARGS", cell_args)
        .replace("POINT_ARGS", point_args)
    )


@pytest.mark.gl
@pytest.mark.parametrize("far", [False, True], ids=["near", "far"])
@pytest.mark.parametrize("name", list(SPECS))
def test_exported_hlsl_runs_and_matches_evaluate(
    gl_context: moderngl.Context, tmp_path: Path, name: str, far: bool
) -> None:
    spec = make_spec(name)
    exported = designer.export_shader(spec, "hlsl")
    source = hlsl_to_glsl(exported + _harness(_HLSL_HARNESS, spec.dimension, ""), tmp_path)
    points = grid_points(spec, far)
    normals = random_normals(spec, len(points))
    outputs = run_compute(gl_context, source, points, normals, split_points(spec, points))
    check_outputs(spec, points, normals, f"hlsl {name}", outputs, far)


@pytest.mark.gl
@pytest.mark.parametrize("far", [False, True], ids=["near", "far"])
@pytest.mark.parametrize("name", list(VARIED))
def test_exported_hlsl_of_a_varied_design_matches_evaluate(
    gl_context: moderngl.Context, tmp_path: Path, name: str, far: bool
) -> None:
    """Variation across the plane: the file as written, its field atlas (image fields) read
    from the texture file written beside it and bound to the Texture2D it declares."""
    spec = make_varied_spec(name, tmp_path)
    written = write_into(spec, tmp_path, "hlsl")
    texture_name = field_texture_file(spec, "hlsl")
    atlas = None if texture_name is None else read_atlas(written.parent / texture_name)
    exported = written.read_text()
    assert ("Texture2D<float2> u_field_atlas;" in exported) == (atlas is not None)
    source = hlsl_to_glsl(exported + _harness(_HLSL_HARNESS, spec.dimension, ""), tmp_path)
    points = grid_points(spec, far)
    outputs = run_compute(gl_context, source, points, None, split_points(spec, points), atlas)
    check_outputs(spec, points, None, f"hlsl {name}", outputs, far)
    by_cell = outputs[0]
    if atlas is not None and atlas.shape[0] > 1 and not far:
        # a host that stores the file bottom row first: GN_FIELD_ATLAS_FLIP_Y reads it right
        flipped = hlsl_to_glsl(
            "#define GN_FIELD_ATLAS_FLIP_Y\n"
            + exported
            + _harness(_HLSL_HARNESS, spec.dimension, ""),
            tmp_path,
        )
        by_cell_flipped, _, _ = run_compute(
            gl_context, flipped, points, None, split_points(spec, points), atlas[::-1]
        )
        assert np.array_equal(by_cell_flipped, by_cell)


@pytest.mark.gl
@pytest.mark.parametrize("far", [False, True], ids=["near", "far"])
@pytest.mark.parametrize("name", list(ANIMATIONS))
def test_exported_hlsl_time_forms_match_evaluate_at_time(
    gl_context: moderngl.Context, tmp_path: Path, name: str, far: bool
) -> None:
    """``gn_noise(p, t)``, ``gn_noise(cell, frac, t)`` and ``gn_noise_colormap(cell, frac, t)``
    of an animated spec against ``evaluate(..., time=t)`` at a few frames."""
    spec = make_animated_spec(name)
    exported = designer.export_shader(spec, "hlsl")
    points = grid_points(spec, far)
    normals = random_normals(spec, len(points))
    for time in frames_of(spec):
        source = hlsl_to_glsl(
            exported + _harness(_HLSL_HARNESS, spec.dimension, "", time), tmp_path
        )
        outputs = run_compute(gl_context, source, points, normals, split_points(spec, points))
        check_outputs(spec, points, normals, f"hlsl {name}", outputs, far, time)


@pytest.mark.gl
@pytest.mark.parametrize("name", list(SPECS))
def test_ir_glsl_emission_runs_and_matches_evaluate(
    gl_context: moderngl.Context, name: str
) -> None:
    spec = make_spec(name)
    code, _ = emitted_code(spec, noise_params(spec), "glsl")
    points = grid_points(spec)
    normals = random_normals(spec, len(points))
    by_cell, by_point, colour = run_compute(
        gl_context,
        _harness(_GLSL_HARNESS, spec.dimension, code),
        points,
        normals,
        split_points(spec, points),
    )
    check_against_evaluate(
        spec, points, normals, f"ir glsl {name}", by_cell=by_cell, by_point=by_point, colour=colour
    )


_MTLX_HARNESS = _GLSL_BUFFERS + """void main() {
    uint i = gl_GlobalInvocationID.x;
    float value;
    vec3 color;
    FUNCTION(g_points[i].xyz, 0.5, TIMENORMAL, value, color);  // position 2 p, scale 0.5
    g_out[2u * i] = vec4(0.0, value, 0.0, 0.0);
    g_out[2u * i + 1u] = vec4(color, 0.0);
}
"""


@pytest.mark.gl
@pytest.mark.parametrize(
    "name",
    ["2d", "solid", "surface", "periodic-2d", "2d-free", "periodic-loop-drift", "surface-loop"],
)
def test_mtlx_genglsl_function_runs_and_matches_evaluate(
    gl_context: moderngl.Context, name: str
) -> None:
    """The mtlx target's genglsl implementation called as MaterialX calls it
    (position, scale, time[, normal], out value, out color), run on Mesa; an animated spec's
    at a few frames of its ``time`` input."""
    animated = name in ANIMATIONS
    spec = make_animated_spec(name) if animated else make_spec(name)
    node = node_name(spec)
    code = companion_files(spec, "mtlx")[f"{node}.genglsl.glsl"]
    points = grid_points(spec)
    if spec.dimension == "2d":
        points3 = np.column_stack([points, np.zeros(len(points))])
    else:
        points3 = points
    normals = random_normals(spec, len(points))
    for time in frames_of(spec) if animated else (0.0,):
        source = (
            _MTLX_HARNESS.replace("CODE", code)
            .replace("FUNCTION", mtlx_function(spec))
            .replace("TIME", f"{float(np.float32(time))!r}")
            .replace("NORMAL", ", g_normals[i].xyz" if spec.dimension == "surface" else "")
        )
        _, by_point, linear = run_compute(
            gl_context, source, 2.0 * points3, normals, split_points(spec, points)
        )  # float32 (2 p) * 0.5 is float32 p exactly: the scale input is used
        check_against_evaluate(
            spec,
            points,
            normals,
            f"mtlx genglsl {name}" + (f" t={time}" if animated else ""),
            by_point=by_point,
            colour=srgb_encode(linear),
            time=time if animated else None,
        )


@pytest.mark.gl
@pytest.mark.parametrize("name", list(VARIED))
def test_mtlx_genglsl_of_a_varied_design_runs_and_matches_evaluate(
    gl_context: moderngl.Context, tmp_path: Path, name: str
) -> None:
    """The genglsl implementation of a varied design's node, its ``field_atlas`` (filename)
    input passed as MaterialX passes it (a sampler2D argument), the texture read from the
    file written beside the document."""
    spec = make_varied_spec(name, tmp_path)
    written = write_into(spec, tmp_path, "mtlx")
    node = node_name(spec)
    code = (written.parent / f"{node}.genglsl.glsl").read_text()
    texture_name = field_texture_file(spec, "mtlx")
    atlas = None if texture_name is None else read_atlas(written.parent / texture_name)
    if atlas is not None:
        assert f'<input name="field_atlas" type="filename" value="{texture_name}"' in (
            written.read_text()
        )
    points = grid_points(spec)
    declaration = "uniform sampler2D u_atlas;\n" if atlas is not None else ""
    source = (
        _MTLX_HARNESS.replace("CODE", declaration + code)
        .replace("FUNCTION", mtlx_function(spec))
        .replace("TIMENORMAL", "0.0" + (", u_atlas" if atlas is not None else ""))
    )
    _, by_point, linear = run_compute(
        gl_context,
        source,
        2.0 * np.column_stack([points, np.zeros(len(points))]),
        None,
        split_points(spec, points),
        atlas,
    )
    check_against_evaluate(
        spec, points, None, f"mtlx genglsl {name}", by_point=by_point, colour=srgb_encode(linear)
    )
