"""GPU backend: the GLSL shader library and a headless moderngl renderer.

Public names
------------
GpuRenderer
    Renders a spec into a float32 array on a given moderngl context (tiles, readback).
create_headless_context
    A standalone EGL OpenGL 4.3 context.
ShaderError, ShaderIncludeError
    Shader compile/link errors mapped to the original file and line; include problems.
preprocess, compile_program, read_shader
    The shader loader (see :mod:`designer.gpu.shaderlib`).
"""

from .renderer import GpuRenderer, create_headless_context
from .shaderlib import (
    ShaderError,
    ShaderIncludeError,
    ShaderSource,
    compile_program,
    preprocess,
    read_shader,
)

__all__ = [
    "GpuRenderer",
    "ShaderError",
    "ShaderIncludeError",
    "ShaderSource",
    "compile_program",
    "create_headless_context",
    "preprocess",
    "read_shader",
]
