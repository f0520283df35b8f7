"""The noise and its analytic gradient at arbitrary points on the GPU (a compute pass).

One invocation per point: the CPU splits each noise-unit point into its cell and float32
fraction exactly as the reference does (:func:`designer.params.split_axis`), a compute shader
(OpenGL 4.3) calls the exported cell form ``gn_noise_gradient`` (``designer.export_shader(spec,
"glsl", gradient=True)``, docs/displacement.md) and writes ``(n, grad n)`` to a storage buffer.
(Transform feedback was tried first: on this llvmpipe through EGL it returned zeros even for a
trivial shader.) The
GPU path of displacement (contract: Displacement): the same impulses as
:func:`designer.reference.evaluate_points`, differing only by float32 arithmetic.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..export.glsl import export_glsl
from ..export.maps import FIELD_TEXTURE_INPUT, field_texture
from ..params import noise_params, split_axis

if TYPE_CHECKING:
    import moderngl

    from ..spec import NoiseSpec

__all__ = ["gpu_evaluate"]

_CALLS = {
    "2d": "vec4(gn_noise_gradient(cell.xy, frac.xy), 0.0)",
    "solid": "gn_noise_gradient(cell, frac)",
    "surface": "gn_noise_gradient(cell, frac, normal)",
}

_GROUP = 64

_COMPUTE_MAIN = """
layout(local_size_x = GROUP) in;
layout(std430, binding = 0) readonly buffer GnPointCells { ivec4 point_cells[]; };
layout(std430, binding = 1) readonly buffer GnPointFracs { vec4 point_fracs[]; };
layout(std430, binding = 2) readonly buffer GnPointNormals { vec4 point_normals[]; };
layout(std430, binding = 3) writeonly buffer GnPointValues { vec4 point_values[]; };
uniform int u_point_count;
void main() {
    int index = int(gl_GlobalInvocationID.x);
    if (index >= u_point_count) {
        return;
    }
    ivec3 cell = point_cells[index].xyz;
    vec3 frac = point_fracs[index].xyz;
    vec3 normal = point_normals[index].xyz;
    point_values[index] = CALL;
}
"""


def gpu_evaluate(
    ctx: moderngl.Context,
    spec: NoiseSpec,
    points: ArrayLike,
    normals: ArrayLike | None = None,
) -> NDArray[np.float32]:
    """``designer.evaluate(spec, points, normals, gradient=True)`` on the GPU.

    Parameters
    ----------
    ctx : moderngl.Context
        An OpenGL 4.3 context (compute shaders); made current and left current.
    spec : NoiseSpec
        A still spec (an animated one is evaluated at t = 0), no phasor output. Fields that
        vary across the plane are read as the ``glsl`` export reads them (its field atlas
        bound as ``u_field_atlas`` when a field is an image).
    points : array_like of float, shape (N, D)
        Noise-unit points, D the noise's dimension.
    normals : array_like of float, shape (N, 3), optional
        Surface noise: the normals (default +z).

    Returns
    -------
    values : ndarray of float32, shape (N, 1 + D)
        ``n`` and its gradient per noise unit.

    Raises
    ------
    ValueError
        For a phasor output or points of the wrong shape.
    """
    if spec.output.phasor:
        raise ValueError("output.mode: 'phasor' has no GPU gradient; allowed: 'gabor'")
    # moderngl issues GL calls to whichever context is current; another one (designer.render's
    # shared renderer, a CLI command's) may be: make ``ctx`` current and leave it so
    # (designer.gpu.context)
    ctx.__enter__()
    params = noise_params(spec)
    array = np.asarray(points, dtype=np.float64)
    if array.ndim != 2 or array.shape[1] != params.dims:
        raise ValueError(f"points: expected shape (N, {params.dims}), got {array.shape}")
    count = len(array)
    if count == 0:
        return np.zeros((0, 1 + params.dims), dtype=np.float32)
    if normals is None:
        normal_data = np.tile(np.array([0.0, 0.0, 1.0], dtype=np.float32), (count, 1))
    else:
        normal_data = np.broadcast_to(np.asarray(normals, dtype=np.float32), (count, 3))
    pieces = [split_axis(params, axis, array[:, axis]) for axis in range(params.dims)]
    cells = np.zeros((count, 4), dtype=np.int32)
    fracs = np.zeros((count, 4), dtype=np.float32)
    for axis, (cell, frac) in enumerate(pieces):
        cells[:, axis] = cell
        fracs[:, axis] = frac
    normal4 = np.zeros((count, 4), dtype=np.float32)
    normal4[:, :3] = normal_data
    source = (
        "#version 430\n"
        + export_glsl(spec, params, gradient=True)
        + _COMPUTE_MAIN.replace("CALL", _CALLS[spec.dimension]).replace("GROUP", str(_GROUP))
    )
    program = ctx.compute_shader(source)
    buffers = [ctx.buffer(data.tobytes()) for data in (cells, fracs, normal4)]
    buffers.append(ctx.buffer(reserve=count * 16))
    atlas = field_texture(params)  # image fields: the export's one texture input
    textures: list[moderngl.Texture] = []
    if atlas is not None:
        texture = ctx.texture((atlas.shape[1], atlas.shape[0]), 2, atlas.tobytes(), dtype="f4")
        texture.filter = (ctx.NEAREST, ctx.NEAREST)
        textures.append(texture)
    try:
        for unit, texture in enumerate(textures):
            texture.use(unit)
            program[FIELD_TEXTURE_INPUT].value = unit
        for binding, buffer in enumerate(buffers):
            buffer.bind_to_storage_buffer(binding)
        program["u_point_count"].value = count
        program.run(-(-count // _GROUP))
        values = np.frombuffer(buffers[3].read(), dtype=np.float32).reshape(count, 4)
    finally:
        for buffer in buffers:
            buffer.release()
        for texture in textures:
            texture.release()
        program.release()
    return values[:, : 1 + params.dims].copy()
