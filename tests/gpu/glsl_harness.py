"""The harness that the GLSL-export tests share: a full-screen draw whose pixel k is test point
k, its inputs in tables (textures read with ``texelFetch``), its outputs float32 attachments;
the ShaderToy prelude and draw; glslangValidator.

Used by tests/gpu/test_gpu_export.py, test_gpu_gradient.py, test_gpu_export_animation.py and
test_gpu_export_variation.py (each writes its own fragment ``main``; this module compiles it
after the exported code and draws it).
"""

from __future__ import annotations

import shutil
import subprocess
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import moderngl
import numpy as np
import pytest
from numpy.typing import NDArray

import designer
from designer.colormap import apply_colormap, quantize
from designer.spec import NoiseSpec

VERTEX = """
void main() {
    vec2 corner = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
    gl_Position = vec4(corner * 2.0 - 1.0, 0.0, 1.0);
}
"""
"""A full-screen triangle (no attributes), after a ``#version`` line."""


def draw_points(
    ctx: moderngl.Context,
    version: str,
    fragment_shader: str,
    tables: Mapping[str, NDArray[Any]],
    width: int,
    attachments: int = 1,
    uniforms: Mapping[str, Any] | None = None,
    images: Mapping[str, NDArray[np.float32]] | None = None,
) -> list[NDArray[np.float32]]:
    """Draw ``fragment_shader`` (the exported code and a ``main``) over a grid of ``width``
    pixels per row, pixel k = point k, and read back its float32 attachments.

    Parameters
    ----------
    ctx : moderngl.Context
        The context to draw in.
    version : str
        The ``#version`` of both stages (``"330"``, ``"430"``).
    fragment_shader : str
        The fragment stage after its ``#version`` line.
    tables : Mapping[str, NDArray]
        Per sampler name (in texture-unit order) the points' data, shape (N, <= 4); int32
        data goes to an ``isampler2D`` (RGBA32I), anything else to a ``sampler2D`` (RGBA32F);
        row k // width, column k % width; unused components and pixels are 0; nearest.
    width : int
        Pixels per row.
    attachments : int
        How many RGBA32F colour attachments (``location`` 0, 1, ...) to read back.
    uniforms : Mapping[str, Any], optional
        Values of uniforms, set where the program has them.
    images : Mapping[str, NDArray[np.float32]], optional
        Per sampler name a float32 image (rows, width, channels) uploaded as it is (row 0 =
        texture row 0), nearest, on the texture units after the tables'.

    Returns
    -------
    list[NDArray[np.float32]]
        Per attachment the outputs of the N points, shape (N, 4).
    """
    count = len(next(iter(tables.values())))
    height = -(-count // width)
    header = f"#version {version}\n"
    program = ctx.program(vertex_shader=header + VERTEX, fragment_shader=header + fragment_shader)
    textures: list[tuple[str, moderngl.Texture]] = []
    for name, data in tables.items():
        integer = data.dtype == np.int32
        table = np.zeros((width * height, 4), dtype=np.int32 if integer else np.float32)
        table[:count, : data.shape[1]] = data
        texture = ctx.texture((width, height), 4, table.tobytes(), dtype="i4" if integer else "f4")
        texture.filter = (moderngl.NEAREST, moderngl.NEAREST)
        textures.append((name, texture))
    for name, image in (images or {}).items():
        texture = ctx.texture(
            (image.shape[1], image.shape[0]), image.shape[2],
            np.ascontiguousarray(image, np.float32).tobytes(), dtype="f4",
        )
        texture.filter = (moderngl.NEAREST, moderngl.NEAREST)
        textures.append((name, texture))
    targets = [ctx.texture((width, height), 4, dtype="f4") for _ in range(attachments)]
    fbo = ctx.framebuffer(color_attachments=targets)
    vao = ctx.vertex_array(program, [])
    try:
        for unit, (name, texture) in enumerate(textures):
            texture.use(unit)
            if name in program:
                program[name].value = unit
        for name, value in (uniforms or {}).items():
            if name in program:
                program[name].value = value
        fbo.use()
        fbo.viewport = (0, 0, width, height)
        vao.render(moderngl.TRIANGLES, vertices=3)
        outputs = [
            np.frombuffer(fbo.read(components=4, dtype="f4", attachment=index), np.float32)
            .reshape(-1, 4)[:count]
            for index in range(attachments)
        ]
    finally:
        ctx.detect_framebuffer(0).use()  # not the framebuffer about to be released
        for item in (vao, fbo, program, *targets, *(texture for _, texture in textures)):
            item.release()
    return outputs


# --------------------------------------------------------------------------------------------
# ShaderToy

SHADERTOY_PRELUDE = """#version 300 es
#ifdef GL_ES
precision highp float;
precision highp int;
precision mediump sampler3D;
#endif
#define HW_PERFORMANCE 1
uniform vec3 iResolution;
uniform float iTime;
uniform float iChannelTime[4];
uniform vec4 iMouse;
uniform vec4 iDate;
uniform float iSampleRate;
uniform vec3 iChannelResolution[4];
uniform int iFrame;
uniform float iTimeDelta;
uniform float iFrameRate;
uniform sampler2D iChannel0;
uniform sampler2D iChannel1;
uniform sampler2D iChannel2;
uniform sampler2D iChannel3;
"""
"""What ShaderToy puts before an image pass's code (WebGL2)."""

SHADERTOY_EPILOGUE = """
out vec4 shadertoy_out_color;
void main() {
    shadertoy_out_color = vec4(1.0, 1.0, 1.0, 1.0);
    vec4 color = vec4(1e20);
    mainImage(color, gl_FragCoord.xy);
    shadertoy_out_color = vec4(color.xyz, 1.0);
}
"""
"""What ShaderToy puts after it: a ``main`` that calls ``mainImage``."""

ES_VERTEX = "#version 300 es\n" + VERTEX


def shadertoy_fragment(spec: NoiseSpec, pan_speed: float | None = None) -> str:
    """The exported ShaderToy code inside ShaderToy's prelude (optionally with a pan speed)."""
    code = designer.export_shader(spec, "shadertoy")
    if pan_speed is not None:
        default = "const float GN_PAN_SPEED = 0.0;"
        assert code.count(default) == 1
        code = code.replace(default, f"const float GN_PAN_SPEED = {pan_speed!r};")
    return SHADERTOY_PRELUDE + code + SHADERTOY_EPILOGUE


def draw_shadertoy(
    ctx: moderngl.Context, fragment: str, size: tuple[int, int], time: float
) -> NDArray[np.uint8]:
    """Draw a ShaderToy pass into an RGBA8 framebuffer; rows top first, RGB."""
    program = ctx.program(vertex_shader=ES_VERTEX, fragment_shader=fragment)
    target = ctx.texture(size, 4, dtype="f1")
    fbo = ctx.framebuffer(color_attachments=[target])
    vao = ctx.vertex_array(program, [])
    try:
        program["iResolution"].value = (float(size[0]), float(size[1]), 1.0)
        if "iTime" in program:
            program["iTime"].value = time
        fbo.use()
        fbo.viewport = (0, 0, *size)
        vao.render(moderngl.TRIANGLES, vertices=3)
        data = np.frombuffer(fbo.read(components=4, dtype="f1"), np.uint8)
    finally:
        ctx.detect_framebuffer(0).use()
        for item in (vao, fbo, program, target):
            item.release()
    return data.reshape(size[1], size[0], 4)[::-1, :, :3]


def cpu_levels(spec: NoiseSpec, size: tuple[int, int], window: Any = None) -> NDArray[np.int64]:
    """The CPU render of ``spec`` (``window``: another one) coloured, as 8-bit levels."""
    image = designer.render(spec, size[0], size[1], window=window, backend="cpu")
    rgb = apply_colormap(image, spec.colormap.resolved_stops())
    return quantize(rgb, 8).astype(np.int64)


def assert_levels_close(shown: NDArray[np.uint8], expected: NDArray[np.int64]) -> None:
    """Within a few 8-bit levels: 1 from rounding at a level boundary (n agrees to ~1e-5, a
    colour to ~1e-5 / 6 * slope), rarely more where a kernel's truncation edge passes within
    float32 rounding of a pixel (a step of at most t / sigma in n, ~2 levels)."""
    levels = np.abs(shown.astype(np.int64) - expected)
    print(f"max {levels.max()} levels, {np.mean(levels > 1):.2%} of channels above 1")
    assert int(levels.max()) <= 3
    assert float(np.mean(levels > 1)) <= 0.001


# --------------------------------------------------------------------------------------------
# glslangValidator: the letter of GLSL 3.30 and GLSL ES 3.00


def validator() -> str:
    """The path of ``glslangValidator``, or a skip (a failure under CI)."""
    path = shutil.which("glslangValidator")
    if path is None:
        # a skip, which the CI guard (tests/ci_guard.py) turns into a failure under CI
        pytest.skip("glslangValidator missing (Debian package glslang-tools, .ci/system-deps.sh)")
    return path


def validate(tmp_path: Path, source: str, name: str) -> None:
    """Assert that glslangValidator accepts ``source`` as a fragment shader (``name.frag``)."""
    path = tmp_path / f"{name}.frag"
    path.write_text(source, encoding="utf-8")
    result = subprocess.run(
        [validator(), str(path)], capture_output=True, text=True, timeout=120, check=False
    )
    assert result.returncode == 0, result.stdout + result.stderr


__all__ = [
    "ES_VERTEX",
    "SHADERTOY_EPILOGUE",
    "SHADERTOY_PRELUDE",
    "VERTEX",
    "assert_levels_close",
    "cpu_levels",
    "draw_points",
    "draw_shadertoy",
    "shadertoy_fragment",
    "validate",
    "validator",
]
