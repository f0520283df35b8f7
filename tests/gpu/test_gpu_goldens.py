"""Same spec, same pixels on the GPU: the shaders against the committed CPU goldens.

``tests/test_goldens.py`` pins the numpy reference to ``tests/data/goldens/`` bit for bit; here
the GLSL side is held to the same files, so a change shared by both (the hash, the stream,
the Poisson table) cannot pass by keeping them equal to each other.

Tolerances (units of sigma; the contract asks for CPU/GPU parity within 1e-3):

- hash values (``_gn_pcg``, ``_gn_cell_seed2/3``): exact, 32-bit integer arithmetic.
- ``"direct"`` renders (each pixel evaluates ``_gn_gabor2d_cell``/``_gn_gabor3d_cell``, float32
  kernel arithmetic against the reference's float64): 1e-5; measured at most 6.5e-6 over the
  25 shipped presets of mode "gabor" (28 presets, 3 of them phasor) at 32 x 32 on Mesa
  llvmpipe, and 6e-7 for the fixed non-square periodic spec of ``vectors.json``.
- ``"binned"`` renders (what "auto" picks for these presets): 1e-4. Its impulse record keeps
  the weight to 2^-17 (``shaders/lib/impulse_record.glsl``), so each impulse's term is off by
  up to 2^-18 of its kernel value before the division by sigma, and the errors of the tens of
  impulses reaching a pixel add up: measured at most 4.5e-5 over the same renders, 2.6e-5
  for the non-square periodic spec (documented as ~5e-5 in ``designer/gpu/renderer.py``).
  1e-5 does not hold for it; 1e-4 leaves a factor 2 of margin and is still ten times tighter
  than the contract.
- phasor presets (``output.mode == "phasor"``): the value is a profile of ``arg Z``, whose
  error grows where ``|Z|`` is small and which jumps (square, sawtooth); it is held to the
  phasor parity rule of ``tests/phasor_helpers.py`` with the same bounds on ``Z / sigma``,
  against the golden value and the reference's phase and intensity.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import moderngl
import numpy as np
import pytest
from goldens import (
    CELL_SEED_INPUTS,
    PCG_INPUTS,
    PRESET_SIZE,
    REGENERATE,
    RENDER_SIZE,
    RENDER_SPECS,
    cell_seed_key,
    load_preset_golden,
    load_vectors,
    preset_paths,
    render_spec,
)
from phasor_helpers import check_value_parity

import designer
from designer.gpu import GpuRenderer
from designer.gpu.shaderlib import compile_program, read_shader

pytestmark = pytest.mark.gl

PRESETS = preset_paths()
TOLERANCE = {"direct": 1e-5, "binned": 1e-4}
VARIED_TOLERANCE = {"direct": 1e-4, "binned": 1e-4}
"""A varied preset (version 4 fields) on either path: its rotation and frequency scale are read
from maps in float32 on the GPU and every kernel's phase carries their rounding (measured
1.6e-5 and 1.9e-5 direct on wood-around-a-knot and fabric-following-a-fold); the contract
allows 1e-3 for variation, this holds them ten times tighter than that."""

_HASH_KERNEL = """
#if defined COMPUTE_SHADER
#include "lib/hash.glsl"
layout(local_size_x = 16) in;
layout(std430, binding = 0) readonly buffer Inputs { uint b_in[]; };
layout(std430, binding = 1) writeonly buffer Outputs { uint b_out[]; };
uniform uint u_count;
void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= u_count) {
        return;
    }
    uint dims = b_in[5u * i + 4u];
    ivec3 cell = ivec3(int(b_in[5u * i + 1u]), int(b_in[5u * i + 2u]), int(b_in[5u * i + 3u]));
    uint v = b_in[5u * i];
    b_out[i] = dims == 0u ? _gn_pcg(v)
             : dims == 2u ? _gn_cell_seed2(v, cell.xy)
             : _gn_cell_seed3(v, cell);
}
#endif
"""


def _hash_on_gpu(ctx: moderngl.Context, rows: list[tuple[int, int, int, int, int]]) -> list[int]:
    """Run ``_gn_pcg`` (dims 0) or ``_gn_cell_seed2/3`` on (value, x, y, z, dims) rows."""
    program = compile_program(
        ctx,
        "golden_hash.glsl",
        kind="compute",
        read=lambda name: _HASH_KERNEL if name == "golden_hash.glsl" else read_shader(name),
    )
    inputs = np.array(rows, dtype=np.int64) & 0xFFFFFFFF
    source = ctx.buffer(inputs.astype(np.uint32).tobytes())
    target = ctx.buffer(reserve=4 * len(rows))
    try:
        source.bind_to_storage_buffer(0)
        target.bind_to_storage_buffer(1)
        program["u_count"].value = len(rows)
        program.run(group_x=-(-len(rows) // 16))
        ctx.memory_barrier()
        return [int(v) for v in np.frombuffer(target.read(), dtype=np.uint32)]
    finally:
        for item in (source, target, program):
            item.release()


def test_gpu_hash_matches_golden_vectors(gl_context: moderngl.Context) -> None:
    vectors = load_vectors()
    assert vectors is not None, f"no goldens: run `{REGENERATE}`"
    rows: list[tuple[int, int, int, int, int]] = [(v, 0, 0, 0, 0) for v in PCG_INPUTS]
    expected = [vectors["pcg"][str(v)] for v in PCG_INPUTS]
    for seed, cell in CELL_SEED_INPUTS:
        padded = (*cell, 0) if len(cell) == 2 else cell
        rows.append((seed, padded[0], padded[1], padded[2], len(cell)))
        expected.append(vectors["cell_seed"][cell_seed_key(seed, cell)])
    assert _hash_on_gpu(gl_context, rows) == expected


@pytest.fixture(scope="module", params=["binned", "direct"])
def method_renderer(
    request: pytest.FixtureRequest, gl_context: moderngl.Context
) -> Iterator[GpuRenderer]:
    instance = GpuRenderer(gl_context, method=request.param)
    yield instance
    instance.release()


@pytest.mark.parametrize("path", PRESETS, ids=[path.stem for path in PRESETS])
def test_gpu_preset_render_matches_golden(method_renderer: GpuRenderer, path: Path) -> None:
    golden = load_preset_golden(path.stem)
    assert golden is not None, f"no golden render for presets/{path.name}: run `{REGENERATE}`"
    spec = designer.load_spec(path)
    image = method_renderer.render(spec, PRESET_SIZE, PRESET_SIZE)
    assert method_renderer.last_method == method_renderer.method
    if spec.output.phasor:
        channels = ("value", "phase", "intensity")
        cpu = designer.render(spec, PRESET_SIZE, PRESET_SIZE, backend="cpu", channels=channels)
        assert np.array_equal(cpu[..., 0], golden)  # the reference is the golden, bit for bit
        eps = TOLERANCE[method_renderer.method]
        compared = check_value_parity(
            image, golden, cpu[..., 1], cpu[..., 2], spec.output.profile, eps
        )
        assert compared > 0.99, f"{path.name}: {1 - compared:.2%} of the pixels near a jump"
        return
    worst = float(np.max(np.abs(image.astype(np.float64) - golden)))
    print(f"{method_renderer.method} {path.stem}: max |gpu - golden| = {worst:.3g}")
    allowed = (VARIED_TOLERANCE if spec.has_variation else TOLERANCE)[method_renderer.method]
    assert worst <= allowed, (
        f"{path.name}: the {method_renderer.method} GPU render is {worst:.3g} from the CPU "
        f"golden (allowed {allowed:g})"
    )


@pytest.mark.parametrize("name", list(RENDER_SPECS))
def test_gpu_fixed_spec_render_matches_golden(method_renderer: GpuRenderer, name: str) -> None:
    """The fixed specs of ``vectors.json`` (a periodic window of non-square period and
    non-square cells), held to the same tolerances as the presets."""
    vectors = load_vectors()
    assert vectors is not None, f"no goldens: run `{REGENERATE}`"
    golden = np.asarray(vectors["renders"][name], dtype=np.float64)
    width, height = RENDER_SIZE
    image = method_renderer.render(render_spec(name), width, height)
    assert method_renderer.last_method == method_renderer.method
    worst = float(np.max(np.abs(image.astype(np.float64) - golden)))
    print(f"{method_renderer.method} {name}: max |gpu - golden| = {worst:.3g}")
    assert worst <= TOLERANCE[method_renderer.method], (name, worst)
