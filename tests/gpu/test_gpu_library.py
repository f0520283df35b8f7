"""The GLSL library functions against their numpy twins (compute shaders, bit for bit)."""

from __future__ import annotations

import math

import moderngl
import numpy as np
import pytest

from designer.gpu.blocks import poisson_block
from designer.gpu.shaderlib import compile_program, read_shader
from designer.params import poisson_cdf_table
from designer.prng import cell_seed, lcg_jump, pcg, to_unit_float

pytestmark = pytest.mark.gl

_KERNEL = """
#if defined COMPUTE_SHADER
#include "lib/prng.glsl"
#include "lib/poisson.glsl"
#include "lib/trig.glsl"
layout(local_size_x = 64) in;
layout(std430, binding = 0) readonly buffer Inputs { uint b_in[]; };
layout(std430, binding = 1) writeonly buffer Outputs { uint b_out[]; };
uniform uint u_count;
void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= u_count) {
        return;
    }
    uint v = b_in[4u * i];
    ivec3 cell = ivec3(int(b_in[4u * i + 1u]), int(b_in[4u * i + 2u]), int(b_in[4u * i + 3u]));
    uint state = v;
    uint first = _gn_stream_next(state);
    uint second = _gn_stream_next(state);
    uint jumped = v;
    _gn_stream_jump(jumped, GN_JUMP5_MUL, GN_JUMP5_ADD);
    b_out[10u * i + 0u] = _gn_pcg(v);
    b_out[10u * i + 1u] = _gn_cell_seed2(v, cell.xy);
    b_out[10u * i + 2u] = _gn_cell_seed3(v, cell);
    b_out[10u * i + 3u] = first;
    b_out[10u * i + 4u] = second;
    b_out[10u * i + 5u] = jumped;
    b_out[10u * i + 6u] = floatBitsToUint(_gn_unit_float(v));
    b_out[10u * i + 7u] = uint(_gn_poisson_count(_gn_unit_float(v)));
    b_out[10u * i + 8u] = floatBitsToUint(_gn_stream_float_at(v, GN_JUMP3_MUL, GN_JUMP3_ADD));
    b_out[10u * i + 9u] = floatBitsToUint(_gn_cos_cycles(_gn_unit_float(v) * 8.0 - 4.0));
}
#endif
"""


def _read(name: str) -> str:
    return _KERNEL if name == "test_kernel.glsl" else read_shader(name)


class _FakeParams:
    """Just enough of NoiseParams for poisson_block."""

    def __init__(self, mean: float) -> None:
        self.poisson_cdf = poisson_cdf_table(mean)


def _run(ctx: moderngl.Context, values: np.ndarray, cells: np.ndarray, mean: float) -> np.ndarray:
    program = compile_program(ctx, "test_kernel.glsl", kind="compute", read=_read)
    inputs = np.column_stack([values.astype(np.uint32), cells.astype(np.int32).view(np.uint32)])
    source = ctx.buffer(np.ascontiguousarray(inputs).tobytes())
    target = ctx.buffer(reserve=len(values) * 40)
    table = ctx.buffer(poisson_block(_FakeParams(mean)))  # type: ignore[arg-type]
    try:
        source.bind_to_storage_buffer(0)
        target.bind_to_storage_buffer(1)
        table.bind_to_uniform_block(0)
        program["u_count"].value = len(values)
        program.run(group_x=-(-len(values) // 64))
        ctx.memory_barrier()
        return np.frombuffer(target.read(), dtype=np.uint32).reshape(len(values), 10)
    finally:
        for item in (source, target, table, program):
            item.release()


def test_hash_stream_and_tables_match_numpy(gl_context: moderngl.Context) -> None:
    rng = np.random.default_rng(7)
    count = 4096
    values = rng.integers(0, 2**32, count, dtype=np.uint64).astype(np.uint32)
    values[:4] = [0, 1, 2**31, 2**32 - 1]
    cells = rng.integers(-(2**31) + 8, 2**31 - 8, (count, 3), dtype=np.int64)
    cells[:4] = [[0, 0, 0], [-1, -1, -1], [-(2**31) + 8, 2**31 - 9, 5], [100000, -3, 0]]
    mean = 64 / (4 * math.pi)
    out = _run(gl_context, values, cells, mean)

    np.testing.assert_array_equal(out[:, 0], pcg(values))
    seeds2 = np.array(
        [cell_seed(int(v), c[None, :2])[0] for v, c in zip(values, cells, strict=True)]
    )
    seeds3 = np.array(
        [cell_seed(int(v), c[None, :])[0] for v, c in zip(values, cells, strict=True)]
    )
    np.testing.assert_array_equal(out[:, 1], seeds2)
    np.testing.assert_array_equal(out[:, 2], seeds3)
    np.testing.assert_array_equal(out[:, 3], pcg(values))  # draw 0 of a stream is pcg(h)
    np.testing.assert_array_equal(out[:, 4], pcg(lcg_jump(values, 1)))
    np.testing.assert_array_equal(out[:, 5], lcg_jump(values, 5))
    np.testing.assert_array_equal(out[:, 6], to_unit_float(values).view(np.uint32))
    table = poisson_cdf_table(mean)
    expected_counts = np.searchsorted(table, to_unit_float(values), side="right")
    np.testing.assert_array_equal(out[:, 7], expected_counts)
    # the 3rd next draw after state v is pcg(LCG^2(v)) (draw k of a stream is pcg(LCG^k(h)))
    np.testing.assert_array_equal(
        out[:, 8], to_unit_float(pcg(lcg_jump(values, 2))).view(np.uint32)
    )
    turns = to_unit_float(values).astype(np.float64) * 8.0 - 4.0
    cosines = out[:, 9].view(np.float32).astype(np.float64)
    assert np.max(np.abs(cosines - np.cos(2 * np.pi * turns))) < 3e-7


@pytest.mark.parametrize("mean", [1e-3, 0.3, 5.09, 20.4, 40.0])
def test_poisson_count_over_the_whole_table(gl_context: moderngl.Context, mean: float) -> None:
    table = poisson_cdf_table(mean)
    # draws exactly at, just below and just above every table entry
    edges = (table[:-1].astype(np.float64) * 2**24).astype(np.int64)
    candidates = np.concatenate([edges, edges + 1, edges - 1, [0, 2**24 - 1]])
    draws = np.unique(np.clip(candidates, 0, 2**24 - 1))
    values = (draws * 256).astype(np.uint32)
    out = _run(gl_context, values, np.zeros((len(values), 3), dtype=np.int64), mean)
    expected = np.searchsorted(table, to_unit_float(values), side="right")
    np.testing.assert_array_equal(out[:, 7], expected)
